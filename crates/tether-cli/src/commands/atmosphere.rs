//! `tether atmosphere --altitude H[,H...] [--units si|us] [--json]`
//!
//! The U.S. Standard Atmosphere 1976 at each geometric altitude (m, or ft
//! with `--units us`; from -5 km to 86 km). The table is in the chosen
//! units; `--json` prints a list of objects in SI whatever `--units` says:
//! `altitude_m`, `density_kg_m3`, `pressure_pa`, `temperature_k`,
//! `speed_of_sound_m_s`. An altitude out of range is a usage error
//! (exit 2).

use clap::Args;
use serde::Serialize;
use tether_core::atmosphere::us1976;
use tether_core::units::FOOT_M;

use super::UnitSystem;
use crate::exit::CliError;
use tether_app::format::{format_number, Dim};

/// Arguments of `tether atmosphere`.
#[derive(Debug, Clone, Args)]
pub struct AtmosphereArgs {
    /// Geometric altitude(s), comma-separated, in m (or ft with `--units us`),
    /// from -5 km to 86 km.
    #[arg(
        long,
        required = true,
        value_name = "H[,H...]",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub altitude: Vec<f64>,
    /// Units of the altitude input and of the table.
    #[arg(long, value_enum, default_value_t = UnitSystem::Si)]
    pub units: UnitSystem,
    /// Print a JSON list of objects (always SI: altitude_m, density_kg_m3,
    /// pressure_pa, temperature_k, speed_of_sound_m_s).
    #[arg(long)]
    pub json: bool,
}

/// One row of the output (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AtmosphereRow {
    /// Geometric altitude, m.
    pub altitude_m: f64,
    /// Density, kg/m³.
    pub density_kg_m3: f64,
    /// Pressure, Pa.
    pub pressure_pa: f64,
    /// Temperature, K.
    pub temperature_k: f64,
    /// Speed of sound, m/s.
    pub speed_of_sound_m_s: f64,
}

/// The atmosphere at each altitude (m).
pub fn rows(altitudes_m: &[f64]) -> Result<Vec<AtmosphereRow>, CliError> {
    altitudes_m
        .iter()
        .map(|&h| {
            let s = us1976(h).map_err(|e| CliError::Settings(e.to_string()))?;
            Ok(AtmosphereRow {
                altitude_m: h,
                density_kg_m3: s.density_kg_m3,
                pressure_pa: s.pressure_pa,
                temperature_k: s.temperature_k,
                speed_of_sound_m_s: s.speed_of_sound_m_s,
            })
        })
        .collect()
}

/// Renders the table in `units`.
pub fn table(rows: &[AtmosphereRow], units: UnitSystem) -> String {
    let cols = [
        ("altitude", Dim::Length),
        ("density", Dim::Density),
        ("pressure", Dim::Pressure),
        ("temperature", Dim::Temperature),
        ("speed of sound", Dim::Speed),
    ];
    let conv = |d: Dim, v: f64| match units {
        UnitSystem::Si => v,
        UnitSystem::Us => d.to_us(v),
    };
    let unit = |d: Dim| match units {
        UnitSystem::Si => d.si_unit(),
        UnitSystem::Us => d.us_unit(),
    };
    let header: Vec<String> = cols
        .iter()
        .map(|(n, d)| format!("{n} ({})", unit(*d)))
        .collect();
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let v = [
                r.altitude_m,
                r.density_kg_m3,
                r.pressure_pa,
                r.temperature_k,
                r.speed_of_sound_m_s,
            ];
            cols.iter()
                .zip(v)
                .map(|((_, d), x)| format_number(Some(conv(*d, x)), *d))
                .collect()
        })
        .collect();
    let widths: Vec<usize> = (0..cols.len())
        .map(|i| {
            body.iter()
                .map(|r| r[i].chars().count())
                .chain([header[i].chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: &[String]| {
        let parts: Vec<String> = cells
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!("{c:>w$}"))
            .collect();
        parts.join("  ")
    };
    let mut out = line(&header);
    out.push('\n');
    out.push_str(&"-".repeat(widths.iter().sum::<usize>() + 2 * (widths.len() - 1)));
    out.push('\n');
    for r in &body {
        out.push_str(&line(r));
        out.push('\n');
    }
    out
}

/// Runs `tether atmosphere`.
pub fn atmosphere(args: &AtmosphereArgs) -> Result<(), CliError> {
    let to_m = match args.units {
        UnitSystem::Si => 1.0,
        UnitSystem::Us => FOOT_M,
    };
    let altitudes: Vec<f64> = args.altitude.iter().map(|h| h * to_m).collect();
    let rows = rows(&altitudes)?;
    if args.json {
        let text = serde_json::to_string_pretty(&rows)
            .map_err(|e| CliError::output("standard output", e.into()))?;
        super::print_out(format!("{text}\n"))?;
    } else {
        super::print_out(table(&rows, args.units))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sea_level() {
        let r = rows(&[0.0]).unwrap();
        assert!((r[0].density_kg_m3 - 1.225).abs() < 1e-3);
        assert!((r[0].pressure_pa - 101_325.0).abs() < 1.0);
        let t = table(&r, UnitSystem::Us);
        assert!(t.contains("518.67"), "{t}");
        assert!(t.contains("slug/ft^3"), "{t}");
    }

    #[test]
    fn out_of_range_is_a_usage_error() {
        let e = rows(&[0.0, 90_000.0]).unwrap_err();
        assert_eq!(crate::exit::exit_code(&e), crate::exit::EXIT_USAGE);
        assert!(e.to_string().contains("altitude"), "{e}");
    }
}
