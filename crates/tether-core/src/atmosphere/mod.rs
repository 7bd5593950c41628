//! Atmosphere models: the U.S. Standard Atmosphere 1976 (exact and
//! tabulated), a constant atmosphere and vacuum.
//!
//! Altitudes are geometric, in metres above mean sea level.

mod table;
mod us1976;

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

pub use table::{us1976_table, Us1976Table, US1976_TABLE_SPACING_M};
pub use us1976::{us1976, MAX_ALTITUDE_M, MIN_ALTITUDE_M};

/// Sea-level speed of sound of the 1976 standard, m/s: used as the nominal
/// speed of sound of [`Atmosphere::Vacuum`] so that Mach numbers stay finite.
pub const SEA_LEVEL_SPEED_OF_SOUND_M_S: f64 = 340.294;

/// Sea-level temperature of the 1976 standard, K: the temperature reported
/// for [`Atmosphere::Constant`] and [`Atmosphere::Vacuum`].
pub const SEA_LEVEL_TEMPERATURE_K: f64 = us1976::T0_K;

/// The state of the air at one altitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AtmosphereState {
    /// Density, kg/m³.
    pub density_kg_m3: f64,
    /// Pressure, Pa.
    pub pressure_pa: f64,
    /// Kinetic temperature, K.
    pub temperature_k: f64,
    /// Speed of sound, m/s.
    pub speed_of_sound_m_s: f64,
}

/// The atmosphere a scenario flies through.
///
/// In a scenario it is a table tagged by `model`:
/// `{ model = "us1976" }`, `{ model = "constant", density_kg_m3 = 1.225,
/// speed_of_sound_m_s = 340.294 }` or `{ model = "vacuum" }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case")]
pub enum Atmosphere {
    /// The U.S. Standard Atmosphere 1976, geometric altitude from -5 km to
    /// 86 km. A run must be released within that range (validation refuses
    /// `release.altitude` outside it, as `tether atmosphere` refuses such
    /// altitudes); a node that leaves it during the run (climbing above
    /// 86 km, or below -5 km with `ground = false`) gets the values at the
    /// nearer end (the simulator's fast path clamps: above 86 km the 86 km
    /// air, below -5 km the -5 km air).
    Us1976,
    /// The same air at every altitude.
    Constant {
        /// Density, kg/m³ (finite, >= 0).
        density_kg_m3: f64,
        /// Speed of sound, m/s (finite, > 0).
        speed_of_sound_m_s: f64,
    },
    /// No air: zero density (no drag). The speed of sound is the sea-level
    /// standard value, [`SEA_LEVEL_SPEED_OF_SOUND_M_S`], so that Mach
    /// numbers are still defined.
    Vacuum,
}

impl Default for Atmosphere {
    /// The U.S. Standard Atmosphere 1976.
    fn default() -> Self {
        Self::Us1976
    }
}

impl Atmosphere {
    /// Checks the model's parameters.
    ///
    /// For [`Atmosphere::Constant`] the density must be finite and >= 0
    /// (key `atmosphere.density`) and the speed of sound finite and > 0
    /// (key `atmosphere.speed_of_sound`); the other models have none.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if let Self::Constant {
            density_kg_m3,
            speed_of_sound_m_s,
        } = *self
        {
            if !(density_kg_m3.is_finite() && density_kg_m3 >= 0.0) {
                return Err(ConfigError::new(
                    "atmosphere.density",
                    format!("{density_kg_m3} kg/m^3"),
                    "a finite density >= 0 kg/m^3",
                ));
            }
            if !(speed_of_sound_m_s.is_finite() && speed_of_sound_m_s > 0.0) {
                return Err(ConfigError::new(
                    "atmosphere.speed_of_sound",
                    format!("{speed_of_sound_m_s} m/s"),
                    "a finite speed of sound > 0 m/s",
                ));
            }
        }
        Ok(())
    }

    /// Density (kg/m³) and speed of sound (m/s) at a geometric altitude (m):
    /// the fast path of the simulator's inner loop.
    ///
    /// [`Atmosphere::Us1976`] uses the shared [`Us1976Table`] (relative
    /// error < 1e-5, altitude clamped to [-5 km, 86 km]);
    /// [`Atmosphere::Constant`] returns its two values;
    /// [`Atmosphere::Vacuum`] returns `(0, 340.294)`. Assumes the model has
    /// been [validated](Self::validate).
    #[inline]
    pub fn density_and_sound_speed(&self, altitude_m: f64) -> (f64, f64) {
        match *self {
            Self::Us1976 => us1976_table().density_and_sound_speed(altitude_m),
            Self::Constant {
                density_kg_m3,
                speed_of_sound_m_s,
            } => (density_kg_m3, speed_of_sound_m_s),
            Self::Vacuum => (0.0, SEA_LEVEL_SPEED_OF_SOUND_M_S),
        }
    }

    /// The full state of the air at a geometric altitude (m), computed
    /// exactly (for output and checks, not for the inner loop).
    ///
    /// - [`Atmosphere::Us1976`]: [`us1976`] (error outside [-5 km, 86 km] or
    ///   for NaN, key `altitude`).
    /// - [`Atmosphere::Constant`]: the given density and speed of sound; the
    ///   temperature is the sea-level standard 288.15 K and the pressure
    ///   follows from the ideal-gas law `p = ρ R* T / M0` with the 1976
    ///   standard's `R*` and `M0`. (The temperature is *not* derived from the
    ///   given speed of sound.)
    /// - [`Atmosphere::Vacuum`]: density and pressure 0, temperature 288.15 K
    ///   and speed of sound 340.294 m/s: the sea-level standard gas at zero
    ///   density, consistent with [`density_and_sound_speed`](Self::density_and_sound_speed)
    ///   and the ideal-gas law.
    ///
    /// For the last two any altitude but NaN is accepted; invalid
    /// parameters give the [`validate`](Self::validate) error.
    pub fn state(&self, altitude_m: f64) -> Result<AtmosphereState, ConfigError> {
        if let Self::Us1976 = self {
            return us1976(altitude_m);
        }
        if altitude_m.is_nan() {
            return Err(ConfigError::new(
                "altitude",
                format!("{altitude_m} m"),
                "a geometric altitude (a number, m)",
            ));
        }
        self.validate()?;
        let (density_kg_m3, speed_of_sound_m_s) = self.density_and_sound_speed(altitude_m);
        let temperature_k = SEA_LEVEL_TEMPERATURE_K;
        Ok(AtmosphereState {
            density_kg_m3,
            pressure_pa: density_kg_m3 * us1976::R_STAR * temperature_k / us1976::M0_KG_MOL,
            temperature_k,
            speed_of_sound_m_s,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_validation_errors_name_the_key() {
        let bad_rho = Atmosphere::Constant {
            density_kg_m3: -1.0,
            speed_of_sound_m_s: 340.0,
        };
        assert_eq!(bad_rho.validate().unwrap_err().key, "atmosphere.density");
        let nan_rho = Atmosphere::Constant {
            density_kg_m3: f64::NAN,
            speed_of_sound_m_s: 340.0,
        };
        assert_eq!(nan_rho.validate().unwrap_err().key, "atmosphere.density");
        for a in [0.0, -3.0, f64::INFINITY, f64::NAN] {
            let bad_a = Atmosphere::Constant {
                density_kg_m3: 1.0,
                speed_of_sound_m_s: a,
            };
            let e = bad_a.validate().unwrap_err();
            assert_eq!(e.key, "atmosphere.speed_of_sound", "{a}");
            assert!(bad_a.state(0.0).is_err());
        }
        let zero = Atmosphere::Constant {
            density_kg_m3: 0.0,
            speed_of_sound_m_s: 300.0,
        };
        assert!(zero.validate().is_ok());
        assert!(Atmosphere::Us1976.validate().is_ok());
        assert!(Atmosphere::Vacuum.validate().is_ok());
    }

    #[test]
    fn fast_path_values() {
        let c = Atmosphere::Constant {
            density_kg_m3: 1.1,
            speed_of_sound_m_s: 330.0,
        };
        assert_eq!(c.density_and_sound_speed(1e9), (1.1, 330.0));
        assert_eq!(
            Atmosphere::Vacuum.density_and_sound_speed(5.0),
            (0.0, 340.294)
        );
        let (rho, a) = Atmosphere::Us1976.density_and_sound_speed(0.0);
        assert!((rho - 1.225).abs() < 1e-4 && (a - 340.294).abs() < 1e-3);
    }

    #[test]
    fn states_of_constant_and_vacuum() {
        let c = Atmosphere::Constant {
            density_kg_m3: 1.225,
            speed_of_sound_m_s: 340.294,
        };
        let s = c.state(12_345.0).unwrap();
        assert_eq!(s.temperature_k, 288.15);
        // Sea-level density at sea-level temperature gives sea-level pressure.
        assert!(
            (s.pressure_pa - 101_325.0).abs() < 10.0,
            "{}",
            s.pressure_pa
        );
        let v = Atmosphere::Vacuum.state(0.0).unwrap();
        assert_eq!(
            v,
            AtmosphereState {
                density_kg_m3: 0.0,
                pressure_pa: 0.0,
                temperature_k: 288.15,
                speed_of_sound_m_s: 340.294
            }
        );
        assert_eq!(
            Atmosphere::Vacuum.state(f64::NAN).unwrap_err().key,
            "altitude"
        );
        assert_eq!(
            Atmosphere::Us1976.state(-6_000.0).unwrap_err().key,
            "altitude"
        );
        assert_eq!(
            Atmosphere::Us1976.state(1_000.0).unwrap(),
            us1976(1_000.0).unwrap()
        );
    }

    #[test]
    fn serde_tagged_kebab_case() {
        let json = serde_json::to_string(&Atmosphere::Us1976).unwrap();
        assert_eq!(json, r#"{"model":"us1976"}"#);
        let v: Atmosphere = serde_json::from_str(r#"{"model":"vacuum"}"#).unwrap();
        assert_eq!(v, Atmosphere::Vacuum);
        let c: Atmosphere = serde_json::from_str(
            r#"{"model":"constant","density_kg_m3":1.0,"speed_of_sound_m_s":300.0}"#,
        )
        .unwrap();
        assert_eq!(
            c,
            Atmosphere::Constant {
                density_kg_m3: 1.0,
                speed_of_sound_m_s: 300.0
            }
        );
        assert_eq!(Atmosphere::default(), Atmosphere::Us1976);
    }
}
