//! The subcommands of `tether`, one module each (its clap arguments and
//! its implementation), and what they share: the scenario arguments, the
//! unit-system option, scenario loading with its warnings, and the aligned
//! tables of quantities in SI (and US) units.

pub mod atmosphere;
pub mod check;
pub mod converge;
pub mod dispersion;
pub mod envelope;
pub mod optimize;
pub mod plot;
pub mod progress;
pub mod run;
pub mod shell;

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::{Args, ValueEnum};
pub use tether_app::format::{format_number, Dim};
use tether_app::scenario::{apply_sets, Scenario, Units};
pub use tether_app::simulation_of;

use crate::exit::CliError;

/// The scenario file and its command-line overrides, shared by the commands
/// that load a scenario.
#[derive(Debug, Clone, Args)]
pub struct ScenarioArgs {
    /// Scenario file (TOML).
    #[arg(value_name = "SCENARIO")]
    pub scenario: PathBuf,
    /// Override a scenario value, e.g. `--set tether.beads=50` (repeatable;
    /// values in the scenario's units, TOML syntax).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Unit system of a command's input, tables and figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum UnitSystem {
    /// SI: m, kg, N, s, m/s (the atmosphere: kg/m³, Pa, K).
    Si,
    /// US customary: ft, slug, lbf, s, ft/s (the atmosphere: slug/ft³,
    /// lbf/ft², °R).
    Us,
}

/// Writes `text` to standard output and flushes it. A failure (standard
/// output closed, or a full disk) is an output error for "standard
/// output"; the command's caller ends quietly with status 0 for a closed
/// pipe ([`crate::exit::is_broken_pipe`]) and with status 1 and a message
/// otherwise.
pub fn print_out(text: impl AsRef<[u8]>) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_ref())
        .and_then(|_| out.flush())
        .map_err(|e| CliError::output(crate::exit::STDOUT, e))
}

/// Writes a line to standard error, ignoring a failure (a warning must not
/// end a command that otherwise works).
pub fn print_err(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{text}");
}

/// Loads the scenario file, applies the `--set` overrides and prints the
/// scenario's warnings (keys without effect) as `warning: …` on standard
/// error.
pub fn load_scenario(args: &ScenarioArgs) -> Result<Scenario, CliError> {
    let mut s = Scenario::from_path(&args.scenario)?;
    apply_sets(&mut s, &args.set)?;
    for w in s.warnings() {
        print_err(&format!("warning: {w}"));
    }
    Ok(s)
}

/// Whether tables should show US customary units next to SI.
pub fn shows_us(units: Units) -> bool {
    units == Units::Us
}

/// A table of named quantities with a column of SI values and, optionally,
/// one of US customary values; columns are aligned (numbers right, units
/// left).
#[derive(Debug, Clone)]
pub struct QuantityTable {
    us: bool,
    rows: Vec<(String, Option<f64>, Dim, String)>,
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
        self.row_note(label, value_si, dim, "")
    }

    /// Adds a row with a note after the values (e.g. "airborne at the end").
    pub fn row_note(
        &mut self,
        label: impl Into<String>,
        value_si: Option<f64>,
        dim: Dim,
        note: impl Into<String>,
    ) -> &mut Self {
        self.rows.push((label.into(), value_si, dim, note.into()));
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
            note: String,
        }
        let lines: Vec<Line> = self
            .rows
            .iter()
            .map(|(label, v, dim, note)| {
                // A missing value is a bare `—`, without a unit.
                let shown = v.is_some_and(f64::is_finite);
                let unit = |u: &'static str| if shown { u } else { "" };
                Line {
                    label: label.clone(),
                    si: format_number(*v, *dim),
                    si_unit: unit(dim.si_unit()),
                    us: format_number(v.map(|x| dim.to_us(x)), *dim),
                    us_unit: unit(dim.us_unit()),
                    note: note.clone(),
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
                let _ = write!(
                    line,
                    "  {}{} {}{}",
                    pad(&l.us, wus),
                    l.us,
                    l.us_unit,
                    pad(l.us_unit, wuu)
                );
            }
            if !l.note.is_empty() {
                let _ = write!(line, "  {}", l.note);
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
