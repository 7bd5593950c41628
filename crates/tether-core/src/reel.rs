//! The reel: one degree of freedom (line out s, m, and its rate s', m/s),
//! driven by the tension of the element leaving it against a resistance force
//! (Frost 1999, eqs. 21–24).
//!
//! ```text
//! (I_r / r²) s'' = T_exit − F_r(s, s'),    I_r = (m_reel + m_l (L − s)) r² / 2
//! ```
//!
//! `I_r` is a solid spool that loses the line it pays out (the scan's
//! "(m − m_l s) r²/2" read with the line still on the spool). The resistance
//! is a brake: it opposes pay-out and never winds line back in. When the reel
//! would turn backwards it stalls (s' = 0) until the tension exceeds the
//! resistance again; when s reaches L it locks for good.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::table::Table1D;

/// How the reel hauls line in during retrieval (scenario files:
/// `retrieval.law = "rate"` with `rate`, or `"torque"` with `torque`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "kebab-case")]
pub enum RetrievalLaw {
    /// Line comes in at a prescribed speed, m/s (> 0), from the start time
    /// on, whatever the tension (a speed-controlled winch).
    Rate {
        /// Haul-in speed, m/s.
        rate_m_s: f64,
    },
    /// The reel is driven with a constant torque, N·m (> 0), against the
    /// tension at the exit: `(I_r/r²) s'' = T_exit − torque/r`.
    Torque {
        /// Drive torque, N·m.
        torque_n_m: f64,
    },
}

/// Reel resistance F_r, N, as a function of line out s (m) and rate s' (m/s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "kebab-case")]
pub enum ResistanceLaw {
    /// No resistance.
    None,
    /// Proportional to line out (a threaded shaft and spring):
    /// `F_r = R1 (s − R2)` for `s >= R2`, else 0.
    LineOut {
        /// R1, N/m (>= 0).
        gain_n_per_m: f64,
        /// R2, m (>= 0).
        threshold_m: f64,
    },
    /// Proportional to line-out rate (a centrifugal clutch):
    /// `F_r = R1 (s' − R2)²` for `s' >= R2`, else 0.
    LineOutRate {
        /// R1, N/(m/s)² (>= 0).
        gain_n_s2_per_m2: f64,
        /// R2, m/s (>= 0).
        threshold_m_s: f64,
    },
    /// Tabulated against line out: x in m, resistance in N (linear
    /// interpolation, constant beyond the ends).
    TableLineOut {
        /// The table F_r(s).
        table: Table1D,
    },
    /// Tabulated against line-out rate: x in m/s, resistance in N.
    TableRate {
        /// The table F_r(s').
        table: Table1D,
    },
    /// Tabulated against time: x in s, resistance in N (linear
    /// interpolation, constant beyond the ends; a brake schedule).
    TableTime {
        /// The table F_r(t).
        table: Table1D,
    },
}

impl ResistanceLaw {
    /// Checks the law's parameters (keys under `reel.`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let nonneg = |key: &str, v: f64, unit: &str| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(ConfigError::new(
                    key,
                    format!("{v} {unit}"),
                    "a finite value >= 0",
                ))
            }
        };
        match self {
            ResistanceLaw::None => Ok(()),
            ResistanceLaw::LineOut {
                gain_n_per_m,
                threshold_m,
            } => {
                nonneg("reel.r1", *gain_n_per_m, "N/m")?;
                nonneg("reel.r2", *threshold_m, "m")
            }
            ResistanceLaw::LineOutRate {
                gain_n_s2_per_m2,
                threshold_m_s,
            } => {
                nonneg("reel.r1", *gain_n_s2_per_m2, "N s^2/m^2")?;
                nonneg("reel.r2", *threshold_m_s, "m/s")
            }
            ResistanceLaw::TableLineOut { table }
            | ResistanceLaw::TableRate { table }
            | ResistanceLaw::TableTime { table } => {
                for (i, f) in table.y().iter().enumerate() {
                    if !(f.is_finite() && *f >= 0.0) {
                        return Err(ConfigError::new(
                            format!("reel.table.resistance[{i}]"),
                            format!("{f} N"),
                            "a finite resistance >= 0",
                        ));
                    }
                }
                Ok(())
            }
        }
    }

    /// The law's force F_r, N, at line out `s_m` and rate `rate_m_s`
    /// (without the constant friction term); a table against time is taken
    /// at t = 0 (see [`ResistanceLaw::force_at_n`]).
    ///
    /// ```
    /// use tether_core::reel::ResistanceLaw;
    /// let law = ResistanceLaw::LineOutRate { gain_n_s2_per_m2: 2.0, threshold_m_s: 10.0 };
    /// assert_eq!(law.force_n(0.0, 13.0), 18.0);
    /// assert_eq!(law.force_n(0.0, 9.0), 0.0);
    /// ```
    #[inline]
    pub fn force_n(&self, s_m: f64, rate_m_s: f64) -> f64 {
        self.force_at_n(0.0, s_m, rate_m_s)
    }

    /// The law's force F_r, N, at time `t_s`, line out `s_m` and rate
    /// `rate_m_s` (without the constant friction term).
    #[inline]
    pub fn force_at_n(&self, t_s: f64, s_m: f64, rate_m_s: f64) -> f64 {
        match self {
            ResistanceLaw::None => 0.0,
            ResistanceLaw::LineOut {
                gain_n_per_m,
                threshold_m,
            } => {
                if s_m >= *threshold_m {
                    gain_n_per_m * (s_m - threshold_m)
                } else {
                    0.0
                }
            }
            ResistanceLaw::LineOutRate {
                gain_n_s2_per_m2,
                threshold_m_s,
            } => {
                if rate_m_s >= *threshold_m_s {
                    let x = rate_m_s - threshold_m_s;
                    gain_n_s2_per_m2 * x * x
                } else {
                    0.0
                }
            }
            ResistanceLaw::TableLineOut { table } => table.eval(s_m),
            ResistanceLaw::TableRate { table } => table.eval(rate_m_s),
            ResistanceLaw::TableTime { table } => table.eval(t_s),
        }
    }
}

/// The reel's fixed parameters, derived once from the configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Reel {
    /// Resistance law.
    pub law: ResistanceLaw,
    /// Haul-in law during retrieval (`None`: no retrieval).
    pub retrieval: Option<RetrievalLaw>,
    /// Spool radius r, m.
    pub radius_m: f64,
    /// Constant friction while turning, N.
    pub friction_n: f64,
    /// Spool mass without line, kg.
    pub spool_mass_kg: f64,
    /// Line mass per unit length, kg/m.
    pub line_density_kg_m: f64,
    /// Full line length L, m.
    pub length_m: f64,
}

/// Whether the reel turns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReelMode {
    /// Paying out under tension against the resistance.
    Running,
    /// Stopped because the tension does not overcome the resistance.
    Stalled,
    /// Locked: all line out (or before separation, or before retrieval).
    Locked,
    /// Hauling line in (retrieval): at a prescribed rate (s'' = 0) or
    /// driven by a torque, `(I_r/r²) s'' = T_exit − torque/r − friction·sgn(s')`.
    Retrieving,
}

impl Reel {
    /// Total resistance F_r + friction, N, while turning, at time `t_s`.
    #[inline]
    pub fn resistance_n(&self, t_s: f64, s_m: f64, rate_m_s: f64) -> f64 {
        self.law.force_at_n(t_s, s_m, rate_m_s) + self.friction_n
    }

    /// Effective translational mass of the spool, `I_r / r²`, kg, with line
    /// out `s_m`: `(m_reel + m_l (L − s)) / 2`.
    #[inline]
    pub fn effective_mass_kg(&self, s_m: f64) -> f64 {
        0.5 * (self.spool_mass_kg + self.line_density_kg_m * (self.length_m - s_m).max(0.0))
    }

    /// Line-out acceleration s'', m/s², at time `t_s` given the exit
    /// tension `tension_n`.
    /// Zero when locked or stalled, and when at rest with the tension not
    /// above the resistance (the brake holds). If the effective mass is zero (massless
    /// spool with all line out) the reel is treated as quasi-static with a
    /// tiny inertia floor of 1e-9 kg.
    #[inline]
    pub fn acceleration_m_s2(
        &self,
        mode: ReelMode,
        t_s: f64,
        s_m: f64,
        rate_m_s: f64,
        tension_n: f64,
    ) -> f64 {
        self.acceleration_against_m_s2(mode, t_s, s_m, rate_m_s, tension_n, None)
    }

    /// As [`Reel::acceleration_m_s2`], with the resistance while paying out
    /// replaced by `resistance_override_n`, N, when given (a host's or a
    /// controller's input instead of the law plus friction).
    #[inline]
    pub fn acceleration_against_m_s2(
        &self,
        mode: ReelMode,
        t_s: f64,
        s_m: f64,
        rate_m_s: f64,
        tension_n: f64,
        resistance_override_n: Option<f64>,
    ) -> f64 {
        match mode {
            ReelMode::Locked | ReelMode::Stalled => 0.0,
            ReelMode::Retrieving => match self.retrieval {
                Some(RetrievalLaw::Torque { torque_n_m }) => {
                    let m = self.effective_mass_kg(s_m).max(1e-9);
                    let friction =
                        self.friction_n * rate_m_s.signum() * (rate_m_s != 0.0) as u8 as f64;
                    (tension_n - torque_n_m / self.radius_m - friction) / m
                }
                _ => 0.0,
            },
            ReelMode::Running => {
                let resistance =
                    resistance_override_n.unwrap_or_else(|| self.resistance_n(t_s, s_m, rate_m_s));
                if rate_m_s <= 0.0 && tension_n <= resistance {
                    // At rest, a brake holds; it never winds line back in.
                    return 0.0;
                }
                let m = self.effective_mass_kg(s_m).max(1e-9);
                (tension_n - resistance) / m
            }
        }
    }
}
