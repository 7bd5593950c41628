//! Wind that varies with altitude and time: a profile that scales or
//! tabulates the wind against altitude z, plus a gust table against time.
//!
//! The wind at altitude z (m above the ground) and time t (s) is
//!
//! ```text
//! W(z, t) = P(z) + G(t)
//! ```
//!
//! with the profile P ([`WindProfile`]) and the gust G ([`GustTable`], zero
//! when there is none):
//!
//! | profile | P(z) |
//! |---|---|
//! | uniform (default) | W₀ (`environment.wind`) everywhere |
//! | power law | W₀ (z / z_ref)^α for z > 0, 0 at and below the ground |
//! | log law | W₀ ln(z / z₀) / ln(z_ref / z₀) for z > z₀, 0 below z₀ |
//! | table | the tabulated wind vectors, linear in z between the points, the first / last value below / above the table |
//!
//! The gust G(t) is linear in t between its points and holds its first /
//! last value before / after them (so a table that starts and ends at zero
//! is a gust that comes and goes). Both are continuous (C⁰) in z and t;
//! their slopes jump at the table points, which the adaptive step meets as
//! it meets any kink. The wind is the same at every node at one altitude
//! and time; it acts through the relative velocity of the line drag and
//! the body drag (and the untethered reference lead).

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

/// How the wind varies with altitude.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum WindProfile {
    /// The constant wind W₀ everywhere (the default).
    #[default]
    Uniform,
    /// W₀ (z / z_ref)^α above the ground, 0 at and below it.
    PowerLaw {
        /// Reference altitude z_ref at which the wind is W₀, m (> 0).
        reference_altitude_m: f64,
        /// Exponent α (>= 0; 1/7 is the classic neutral-atmosphere value).
        exponent: f64,
    },
    /// W₀ ln(z / z₀) / ln(z_ref / z₀) above the roughness length z₀, 0 below.
    Log {
        /// Reference altitude z_ref at which the wind is W₀, m (> z₀).
        reference_altitude_m: f64,
        /// Roughness length z₀, m (> 0; about 0.03 m over open flat land).
        roughness_length_m: f64,
    },
    /// Tabulated wind vectors against altitude (W₀ is not used).
    Table {
        /// Altitudes, m, strictly increasing (at least one).
        altitude_m: Vec<f64>,
        /// Wind vector at each altitude, m/s.
        wind_m_s: Vec<[f64; 3]>,
    },
}

/// A gust: wind vectors against time, added to the profile's wind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GustTable {
    /// Times, s, strictly increasing (at least one).
    pub time_s: Vec<f64>,
    /// Wind added at each time, m/s.
    pub wind_m_s: Vec<[f64; 3]>,
}

/// Linear interpolation of the vectors `v` at `x` in the increasing `xs`,
/// holding the end values outside.
#[inline]
fn interpolate(xs: &[f64], v: &[[f64; 3]], x: f64) -> [f64; 3] {
    let last = xs.len() - 1;
    if x <= xs[0] {
        return v[0];
    }
    if x >= xs[last] {
        return v[last];
    }
    // The interval [xs[i], xs[i + 1]] holding x.
    let i = xs.partition_point(|&p| p <= x) - 1;
    let f = (x - xs[i]) / (xs[i + 1] - xs[i]);
    std::array::from_fn(|j| v[i][j] + f * (v[i + 1][j] - v[i][j]))
}

fn check_table(key: &str, xs: &[f64], v: &[[f64; 3]], unit: &str) -> Result<(), ConfigError> {
    if xs.is_empty() || xs.len() != v.len() {
        return Err(ConfigError::new(
            key,
            format!("{} points and {} wind vectors", xs.len(), v.len()),
            "at least one point and one wind vector [x, y, z] per point",
        ));
    }
    if let Some(x) = xs.iter().find(|x| !x.is_finite()) {
        return Err(ConfigError::new(
            key,
            format!("{x} {unit}"),
            "finite values",
        ));
    }
    if let Some(w) = xs.windows(2).find(|w| w[1] <= w[0]) {
        return Err(ConfigError::new(
            key,
            format!("{} {unit} after {} {unit}", w[1], w[0]),
            "strictly increasing values",
        ));
    }
    if let Some(w) = v.iter().find(|w| w.iter().any(|c| !c.is_finite())) {
        return Err(ConfigError::new(
            key,
            format!("{w:?} m/s"),
            "finite wind vectors",
        ));
    }
    Ok(())
}

impl WindProfile {
    /// Whether this is the uniform profile.
    pub fn is_uniform(&self) -> bool {
        matches!(self, WindProfile::Uniform)
    }

    /// Checks the parameters (keys as in the scenario file).
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            WindProfile::Uniform => Ok(()),
            WindProfile::PowerLaw {
                reference_altitude_m,
                exponent,
            } => {
                if !(reference_altitude_m.is_finite() && *reference_altitude_m > 0.0) {
                    return Err(ConfigError::new(
                        "environment.wind_reference_altitude",
                        format!("{reference_altitude_m} m"),
                        "a finite altitude > 0 m",
                    ));
                }
                if !(exponent.is_finite() && *exponent >= 0.0) {
                    return Err(ConfigError::new(
                        "environment.wind_exponent",
                        exponent.to_string(),
                        "a finite exponent >= 0",
                    ));
                }
                Ok(())
            }
            WindProfile::Log {
                reference_altitude_m,
                roughness_length_m,
            } => {
                if !(roughness_length_m.is_finite() && *roughness_length_m > 0.0) {
                    return Err(ConfigError::new(
                        "environment.wind_roughness_length",
                        format!("{roughness_length_m} m"),
                        "a finite length > 0 m",
                    ));
                }
                if !(reference_altitude_m.is_finite() && reference_altitude_m > roughness_length_m)
                {
                    return Err(ConfigError::new(
                        "environment.wind_reference_altitude",
                        format!("{reference_altitude_m} m"),
                        format!(
                            "a finite altitude above the roughness length ({roughness_length_m} m)"
                        ),
                    ));
                }
                Ok(())
            }
            WindProfile::Table {
                altitude_m,
                wind_m_s,
            } => check_table("environment.wind_table", altitude_m, wind_m_s, "m"),
        }
    }

    /// The profile's wind P(z), m/s, at altitude `z_m`, with `base_m_s` the
    /// scenario's wind W₀.
    #[inline]
    pub fn at(&self, base_m_s: &[f64; 3], z_m: f64) -> [f64; 3] {
        let scale = |f: f64| base_m_s.map(|c| c * f);
        match self {
            WindProfile::Uniform => *base_m_s,
            WindProfile::PowerLaw {
                reference_altitude_m,
                exponent,
            } => {
                if z_m > 0.0 {
                    scale((z_m / reference_altitude_m).powf(*exponent))
                } else {
                    [0.0; 3]
                }
            }
            WindProfile::Log {
                reference_altitude_m,
                roughness_length_m,
            } => {
                if z_m > *roughness_length_m {
                    scale(
                        (z_m / roughness_length_m).ln()
                            / (reference_altitude_m / roughness_length_m).ln(),
                    )
                } else {
                    [0.0; 3]
                }
            }
            WindProfile::Table {
                altitude_m,
                wind_m_s,
            } => interpolate(altitude_m, wind_m_s, z_m),
        }
    }
}

impl GustTable {
    /// Checks the table (key `environment.gust`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_table("environment.gust", &self.time_s, &self.wind_m_s, "s")
    }

    /// The gust G(t), m/s, at time `t_s`.
    #[inline]
    pub fn at(&self, t_s: f64) -> [f64; 3] {
        interpolate(&self.time_s, &self.wind_m_s, t_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_interpolate_and_hold_their_ends() {
        let g = GustTable {
            time_s: vec![1.0, 2.0, 4.0],
            wind_m_s: vec![[0.0; 3], [10.0, 0.0, -2.0], [0.0; 3]],
        };
        g.validate().unwrap();
        assert_eq!(g.at(0.0), [0.0; 3]);
        assert_eq!(g.at(1.5), [5.0, 0.0, -1.0]);
        assert_eq!(g.at(2.0), [10.0, 0.0, -2.0]);
        assert_eq!(g.at(3.0), [5.0, 0.0, -1.0]);
        assert_eq!(g.at(9.0), [0.0; 3]);
        let bad = GustTable {
            time_s: vec![1.0, 1.0],
            wind_m_s: vec![[0.0; 3]; 2],
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(
            e.contains("environment.gust") && e.contains("increasing"),
            "{e}"
        );
    }

    #[test]
    fn laws_meet_the_reference_wind_at_the_reference_altitude() {
        let w = [10.0, -2.0, 0.0];
        let p = WindProfile::PowerLaw {
            reference_altitude_m: 10.0,
            exponent: 1.0 / 7.0,
        };
        let l = WindProfile::Log {
            reference_altitude_m: 10.0,
            roughness_length_m: 0.03,
        };
        for prof in [&p, &l] {
            let at = prof.at(&w, 10.0);
            assert!((at[0] - 10.0).abs() < 1e-12 && (at[1] + 2.0).abs() < 1e-12);
            assert_eq!(prof.at(&w, -1.0), [0.0; 3]);
        }
        // (80/10)^(1/7) = 2^(3/7)
        assert!((p.at(&w, 80.0)[0] - 10.0 * 2f64.powf(3.0 / 7.0)).abs() < 1e-12);
        // ln(100/0.03)/ln(10/0.03)
        let f = (100.0f64 / 0.03).ln() / (10.0f64 / 0.03).ln();
        assert!((l.at(&w, 100.0)[0] - 10.0 * f).abs() < 1e-12);
    }
}
