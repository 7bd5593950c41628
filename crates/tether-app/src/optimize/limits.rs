//! Allowable values of the deployment characteristics (Frost 1999,
//! Table 1), named or read from a TOML file. Stored in SI.

use std::path::Path;

use tether_core::units::{FOOT_M, POUND_FORCE_N};

use super::Law;

/// Upper limits of the four constrained quantities, SI.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Limits {
    /// Largest follower acceleration, g.
    pub max_accel_g: f64,
    /// Latest time to steady state, s.
    pub max_tss_s: f64,
    /// Largest line tension, N.
    pub max_tension_n: f64,
    /// Largest |lead impact-point deviation|, m.
    pub max_abs_deviation_m: f64,
}

/// Why limits could not be had.
#[derive(Debug, thiserror::Error)]
pub enum LimitsError {
    /// Not a known set and not a readable file.
    #[error("unknown limit set '{0}': expected maximum, conservative, or a TOML file")]
    Unknown(String),
    /// The file could not be read.
    #[error("cannot read limits file '{path}': {message}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// The file's content is wrong.
    #[error("limits file '{path}': {message}")]
    Invalid {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// The names of the built-in sets.
pub const LIMIT_SETS: [&str; 2] = ["maximum", "conservative"];

impl Limits {
    /// Table 1, "maximum": 80 g, 30 s, ±1000 ft, and 800 lbf for the
    /// line-out law or 1000 lbf for the line-out-rate law.
    pub fn maximum(law: Law) -> Limits {
        let lbf = match law {
            Law::LineOut => 800.0,
            Law::LineOutRate => 1000.0,
        };
        Limits {
            max_accel_g: 80.0,
            max_tss_s: 30.0,
            max_tension_n: lbf * POUND_FORCE_N,
            max_abs_deviation_m: 1000.0 * FOOT_M,
        }
    }

    /// Table 1, "conservative" (both laws): 40 g, 28 s, 600 lbf, ±750 ft.
    pub fn conservative() -> Limits {
        Limits {
            max_accel_g: 40.0,
            max_tss_s: 28.0,
            max_tension_n: 600.0 * POUND_FORCE_N,
            max_abs_deviation_m: 750.0 * FOOT_M,
        }
    }
}

/// A built-in set by name (`maximum` or `conservative`).
///
/// ```
/// use tether_app::optimize::{limits_named, Law};
/// let l = limits_named("maximum", Law::LineOutRate).unwrap();
/// assert!((l.max_tension_n / 4.4482216152605 - 1000.0).abs() < 1e-9);
/// assert!(limits_named("lenient", Law::LineOut).is_err());
/// ```
pub fn limits_named(name: &str, law: Law) -> Result<Limits, LimitsError> {
    match name {
        "maximum" => Ok(Limits::maximum(law)),
        "conservative" => Ok(Limits::conservative()),
        other => Err(LimitsError::Unknown(other.to_string())),
    }
}

/// Reads limits from a TOML file with four keys, each in one of two units:
///
/// ```toml
/// max_accel_g = 80
/// max_tss_s = 30
/// max_tension_lbf = 800        # or max_tension_n
/// max_abs_deviation_ft = 1000  # or max_abs_deviation_m
/// ```
pub fn limits_from_file(path: &Path) -> Result<Limits, LimitsError> {
    let shown = path.display().to_string();
    let bytes = crate::input::read_capped(path, crate::input::TEXT_LIMIT_BYTES).map_err(|e| {
        LimitsError::Io {
            path: shown.clone(),
            message: e.to_string(),
        }
    })?;
    let text = crate::input::utf8_text(bytes).map_err(|f| LimitsError::Invalid {
        path: shown.clone(),
        message: format!("line {}, column {}: {}", f.line, f.column, f.message()),
    })?;
    limits_from_toml(&text).map_err(|message| LimitsError::Invalid {
        path: shown,
        message,
    })
}

/// Parses the text of a limits file (see [`limits_from_file`]).
pub fn limits_from_toml(text: &str) -> Result<Limits, String> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| e.message().to_string())?;
    const KEYS: [(&str, f64); 6] = [
        ("max_accel_g", 1.0),
        ("max_tss_s", 1.0),
        ("max_tension_n", 1.0),
        ("max_tension_lbf", POUND_FORCE_N),
        ("max_abs_deviation_m", 1.0),
        ("max_abs_deviation_ft", FOOT_M),
    ];
    for k in table.keys() {
        if !KEYS.iter().any(|(n, _)| n == k) {
            let names: Vec<&str> = KEYS.iter().map(|(n, _)| *n).collect();
            return Err(format!(
                "unknown key `{k}`; allowed keys: {}",
                names.join(", ")
            ));
        }
    }
    let get = |names: &[&str]| -> Result<f64, String> {
        let given: Vec<&&str> = names.iter().filter(|n| table.contains_key(**n)).collect();
        match given.as_slice() {
            [] => Err(format!("missing key `{}`", names.join("` or `"))),
            [one] => {
                let v = &table[**one];
                let x = v
                    .as_float()
                    .or_else(|| v.as_integer().map(|i| i as f64))
                    .ok_or_else(|| format!("`{one}`: expected a number, found {v}"))?;
                if !(x.is_finite() && x > 0.0) {
                    return Err(format!("`{one}`: expected a finite number > 0, found {x}"));
                }
                let f = KEYS
                    .iter()
                    .find(|(n, _)| n == *one)
                    .map_or(1.0, |(_, f)| *f);
                Ok(x * f)
            }
            _ => Err(format!("give only one of `{}`", names.join("` and `"))),
        }
    };
    Ok(Limits {
        max_accel_g: get(&["max_accel_g"])?,
        max_tss_s: get(&["max_tss_s"])?,
        max_tension_n: get(&["max_tension_n", "max_tension_lbf"])?,
        max_abs_deviation_m: get(&["max_abs_deviation_m", "max_abs_deviation_ft"])?,
    })
}

/// A built-in set when `arg` names one, else the file `arg`.
pub fn limits_from_arg(arg: &str, law: Law) -> Result<Limits, LimitsError> {
    if LIMIT_SETS.contains(&arg) {
        return limits_named(arg, law);
    }
    let p = Path::new(arg);
    if p.exists() {
        limits_from_file(p)
    } else {
        Err(LimitsError::Unknown(arg.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_one() {
        let m = Limits::maximum(Law::LineOut);
        assert_eq!(m.max_accel_g, 80.0);
        assert_eq!(m.max_tss_s, 30.0);
        assert!((m.max_tension_n - 800.0 * POUND_FORCE_N).abs() < 1e-9);
        assert!((m.max_abs_deviation_m - 304.8).abs() < 1e-9);
        let c = limits_named("conservative", Law::LineOutRate).unwrap();
        assert_eq!(c.max_accel_g, 40.0);
        assert!((c.max_abs_deviation_m - 228.6).abs() < 1e-9);
    }

    #[test]
    fn files() {
        let l = limits_from_toml(
            "max_accel_g = 50\nmax_tss_s = 20\nmax_tension_n = 4000\nmax_abs_deviation_ft = 500\n",
        )
        .unwrap();
        assert_eq!(l.max_tension_n, 4000.0);
        assert!((l.max_abs_deviation_m - 152.4).abs() < 1e-9);
        assert!(limits_from_toml("max_accel_g = 50\nmax_tss_s = 20\nmax_tension_n = 1\nmax_tension_lbf = 1\nmax_abs_deviation_m = 1\n")
            .unwrap_err()
            .contains("only one"));
        assert!(limits_from_toml("max_accel = 50")
            .unwrap_err()
            .contains("unknown key"));
        assert!(limits_from_toml(
            "max_accel_g = -5\nmax_tss_s = 20\nmax_tension_n = 1\nmax_abs_deviation_m = 1\n"
        )
        .unwrap_err()
        .contains("> 0"));
        assert!(limits_from_toml("max_accel_g = 5\n")
            .unwrap_err()
            .contains("missing key `max_tss_s`"));
    }
}
