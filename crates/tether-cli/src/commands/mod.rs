//! The subcommands of `tether`, one module each, and what they share:
//! scenario loading and the aligned tables of quantities in SI (and US)
//! units.

pub mod atmosphere;
pub mod check;
pub mod converge;
pub mod envelope;
pub mod optimize;
pub mod plot;
pub mod run;

use std::ffi::OsString;
use std::fmt::Write as _;
use std::process::ExitCode;

use clap::Parser;
use tether_core::units::{FOOT_M, POUND_FORCE_N, SLUG_KG};
use tether_core::Simulation;

use crate::cli::{Cli, Command, ScenarioArgs};
use crate::exit::CliError;
use crate::scenario::{apply_sets, Scenario, Units};

/// Parses `args` (program name first), runs the command, prints any error
/// as `error: <message>` on standard error and returns the exit status
/// (see [`crate::exit`]).
pub fn main<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout with status 0; usage errors to
            // stderr with status 2.
            let _ = e.print();
            return ExitCode::from(e.exit_code().clamp(0, 255) as u8);
        }
    };
    match dispatch(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// Runs the parsed command.
pub fn dispatch(cli: &Cli) -> Result<(), CliError> {
    match &cli.command {
        Command::Run(a) => run::run(a),
        Command::Check(a) => check::check(a),
        Command::Atmosphere(a) => atmosphere::atmosphere(a),
        Command::Envelope(a) => envelope::envelope(a),
        Command::Optimize(a) => optimize::optimize(a),
        Command::Converge(a) => converge::converge(a),
        Command::Plot(a) => plot::plot(a),
    }
}

/// Loads the scenario file, applies the `--set` overrides and prints the
/// scenario's warnings (keys without effect) as `warning: …` on standard
/// error.
pub fn load_scenario(args: &ScenarioArgs) -> Result<Scenario, CliError> {
    let mut s = Scenario::from_path(&args.scenario)?;
    apply_sets(&mut s, &args.set)?;
    for w in s.warnings() {
        eprintln!("warning: {w}");
    }
    Ok(s)
}

/// Builds the simulation of a scenario; an engine configuration error is
/// reported at the scenario key it concerns (file:line:column).
pub fn simulation_of(s: &Scenario) -> Result<Simulation, CliError> {
    Simulation::new(s.config()).map_err(|e| CliError::Scenario(s.config_error(&e)))
}

/// Whether tables should show US customary units next to SI.
pub fn shows_us(units: Units) -> bool {
    units == Units::Us
}

/// What a table value measures: decides its SI and US units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dim {
    /// A pure number (no unit).
    None,
    /// An integer count (no unit).
    Count,
    /// s.
    Time,
    /// m / ft.
    Length,
    /// m/s / ft/s.
    Speed,
    /// kg / slug.
    Mass,
    /// N / lbf.
    Force,
    /// N/m / lbf/ft.
    Stiffness,
    /// kg/m / slug/ft.
    LinearDensity,
    /// Multiples of standard gravity.
    Gravities,
    /// rad/s.
    AngularRate,
    /// kg/m³ / slug/ft³.
    Density,
    /// Pa / lbf/ft².
    Pressure,
    /// K / °R.
    Temperature,
}

impl Dim {
    /// SI unit symbol.
    pub fn si_unit(self) -> &'static str {
        match self {
            Dim::None | Dim::Count => "",
            Dim::Time => "s",
            Dim::Length => "m",
            Dim::Speed => "m/s",
            Dim::Mass => "kg",
            Dim::Force => "N",
            Dim::Stiffness => "N/m",
            Dim::LinearDensity => "kg/m",
            Dim::Gravities => "g",
            Dim::AngularRate => "rad/s",
            Dim::Density => "kg/m^3",
            Dim::Pressure => "Pa",
            Dim::Temperature => "K",
        }
    }

    /// US customary unit symbol.
    pub fn us_unit(self) -> &'static str {
        match self {
            Dim::Length => "ft",
            Dim::Speed => "ft/s",
            Dim::Mass => "slug",
            Dim::Force => "lbf",
            Dim::Stiffness => "lbf/ft",
            Dim::LinearDensity => "slug/ft",
            Dim::Density => "slug/ft^3",
            Dim::Pressure => "lbf/ft^2",
            Dim::Temperature => "degR",
            other => other.si_unit(),
        }
    }

    /// Converts an SI value to US customary units.
    pub fn to_us(self, si: f64) -> f64 {
        match self {
            Dim::Length | Dim::Speed => si / FOOT_M,
            Dim::Mass => si / SLUG_KG,
            Dim::Force => si / POUND_FORCE_N,
            Dim::Stiffness => si * FOOT_M / POUND_FORCE_N,
            Dim::LinearDensity => si * FOOT_M / SLUG_KG,
            Dim::Density => si * FOOT_M.powi(3) / SLUG_KG,
            Dim::Pressure => si * FOOT_M.powi(2) / POUND_FORCE_N,
            Dim::Temperature => si * 1.8,
            _ => si,
        }
    }
}

/// Formats a number for a table: integers of [`Dim::Count`] as such, other
/// values with 6 significant digits (exponent form outside 1e-4..1e9),
/// trailing zeros trimmed; `—` for a missing or non-finite value.
pub fn format_number(x: Option<f64>, dim: Dim) -> String {
    let Some(x) = x.filter(|x| x.is_finite()) else {
        return "—".to_string();
    };
    if dim == Dim::Count {
        return format!("{}", x.round() as i64);
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let a = x.abs();
    if !(1e-4..1e9).contains(&a) {
        return format!("{x:.5e}");
    }
    let digits = (5 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A table of named quantities with a column of SI values and, optionally,
/// one of US customary values; columns are aligned (numbers right, units
/// left).
#[derive(Debug, Clone)]
pub struct QuantityTable {
    us: bool,
    rows: Vec<(String, Option<f64>, Dim)>,
}

impl QuantityTable {
    /// An empty table; `us`: add the US column.
    pub fn new(us: bool) -> Self {
        QuantityTable {
            us,
            rows: Vec::new(),
        }
    }

    /// Adds a row (value in SI; `None` prints as `—`).
    pub fn row(&mut self, label: impl Into<String>, value_si: Option<f64>, dim: Dim) -> &mut Self {
        self.rows.push((label.into(), value_si, dim));
        self
    }

    /// Renders the table with a header line.
    pub fn render(&self) -> String {
        struct Line {
            label: String,
            si: String,
            si_unit: &'static str,
            us: String,
            us_unit: &'static str,
        }
        let lines: Vec<Line> = self
            .rows
            .iter()
            .map(|(label, v, dim)| {
                // A missing value is a bare `—`, without a unit.
                let shown = v.is_some_and(f64::is_finite);
                let unit = |u: &'static str| if shown { u } else { "" };
                Line {
                    label: label.clone(),
                    si: format_number(*v, *dim),
                    si_unit: unit(dim.si_unit()),
                    us: format_number(v.map(|x| dim.to_us(x)), *dim),
                    us_unit: unit(dim.us_unit()),
                }
            })
            .collect();
        let w = |f: &dyn Fn(&Line) -> usize, min: usize| {
            lines.iter().map(f).max().unwrap_or(0).max(min)
        };
        let wl = w(&|l| l.label.chars().count(), "quantity".len());
        let wsi = w(&|l| l.si.chars().count(), 1);
        let wsu = w(&|l| l.si_unit.len(), 0);
        let wus = w(&|l| l.us.chars().count(), 1);
        let wuu = w(&|l| l.us_unit.len(), 0);
        let pad = |s: &str, n: usize| " ".repeat(n.saturating_sub(s.chars().count()));
        let mut out = String::new();
        let _ = write!(out, "quantity{}  {}SI", pad("quantity", wl), pad("SI", wsi));
        if self.us {
            let _ = write!(out, " {}  {}US", " ".repeat(wsu), pad("US", wus));
        }
        out.push('\n');
        let _ = writeln!(
            out,
            "{}",
            "-".repeat(wl + 2 + wsi + 1 + wsu + if self.us { 2 + wus + 1 + wuu } else { 0 })
        );
        for l in &lines {
            let mut line = format!(
                "{}{}  {}{} {}{}",
                l.label,
                pad(&l.label, wl),
                pad(&l.si, wsi),
                l.si,
                l.si_unit,
                pad(l.si_unit, wsu)
            );
            if self.us {
                let _ = write!(line, "  {}{} {}", pad(&l.us, wus), l.us, l.us_unit);
            }
            out.push_str(line.trim_end());
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers() {
        assert_eq!(format_number(None, Dim::Time), "—");
        assert_eq!(format_number(Some(f64::NAN), Dim::Time), "—");
        assert_eq!(format_number(Some(45.0), Dim::Time), "45");
        assert_eq!(format_number(Some(1234.5678), Dim::Force), "1234.57");
        assert_eq!(format_number(Some(0.0123456789), Dim::Force), "0.0123457");
        assert_eq!(format_number(Some(2.5e12), Dim::Force), "2.50000e12");
        assert_eq!(format_number(Some(1234.0), Dim::Count), "1234");
        assert_eq!(format_number(Some(0.0), Dim::Speed), "0");
    }

    #[test]
    fn us_conversions() {
        assert!((Dim::Length.to_us(0.3048) - 1.0).abs() < 1e-12);
        assert!((Dim::Force.to_us(POUND_FORCE_N) - 1.0).abs() < 1e-12);
        assert!((Dim::Mass.to_us(SLUG_KG) - 1.0).abs() < 1e-12);
        assert!((Dim::Temperature.to_us(288.15) - 518.67).abs() < 1e-9);
        assert!((Dim::Density.to_us(1.225) - 0.0023769).abs() < 1e-6);
        assert!((Dim::Pressure.to_us(101_325.0) - 2116.22).abs() < 0.01);
    }

    #[test]
    fn table_aligns() {
        let mut t = QuantityTable::new(true);
        t.row("max tension", Some(1000.0), Dim::Force)
            .row("snatch time", None, Dim::Time)
            .row("steps", Some(12.0), Dim::Count);
        let text = t.render();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 5, "{text}");
        assert!(
            lines[2].contains("1000 N") && lines[2].contains("224.809 lbf"),
            "{text}"
        );
        assert!(lines[3].contains('—'));
        // A missing value has no unit after it.
        assert!(lines[3].trim_end().ends_with('—'), "{text}");
        assert!(!lines[3].contains("— s"), "{text}");
        // The SI numbers end in the same column.
        let end = |l: &str, pat: &str| l.find(pat).unwrap() + pat.len();
        assert_eq!(end(lines[2], "1000"), end(lines[4], "12"));
    }
}
