//! The environment the system flies in: the field acceleration acting on every
//! mass (gravity, and in a rotating frame its fictitious terms) and the air.
//!
//! Two frames: flat Earth (z up, ground at z = 0, non-rotating, inertial) and
//! an orbital Hill / Clohessy–Wiltshire frame moving with a station on a
//! circular orbit. The model reads the environment only through
//! [`EnvironmentModel::field_acceleration`] and [`EnvironmentModel::air`], so
//! the force models do not know which frame they are in.

use nalgebra::Vector3;

use crate::atmosphere::{us1976_table, Atmosphere, Us1976Table};
use crate::config::{Environment, Frame};
use crate::forces::field::Field;
use crate::turbulence::Turbulence;
use crate::wind::{GustTable, WindProfile};

/// Air at a point: density, speed of sound and wind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Air {
    /// Density, kg/m³.
    pub density_kg_m3: f64,
    /// Speed of sound, m/s.
    pub speed_of_sound_m_s: f64,
}

/// The environment models the engine knows.
#[derive(Debug, Clone)]
pub enum EnvironmentModel {
    /// Flat, non-rotating Earth with uniform gravity −g ẑ and an atmosphere
    /// that depends on altitude z.
    FlatEarth {
        /// Gravitational acceleration, m/s².
        gravity_m_s2: f64,
        /// Atmosphere model.
        atmosphere: Atmosphere,
        /// Wind W₀, m/s (see [`crate::wind`]).
        wind_m_s: Vector3<f64>,
        /// How the wind varies with altitude.
        wind_profile: WindProfile,
        /// Gust added to the wind, against time.
        gust: Option<GustTable>,
        /// Turbulence added to the wind ([`crate::turbulence`]), shared.
        turbulence: Option<std::sync::Arc<Turbulence>>,
        /// The shared US 1976 table when the atmosphere is US 1976 (looked up
        /// once here rather than at every evaluation).
        us1976: Option<&'static Us1976Table>,
    },
    /// Hill / Clohessy–Wiltshire frame of a circular orbit with mean motion
    /// n: x along-track, y cross-track, z radial; field acceleration
    /// `(−2n ż, −n² y, 3n² z + 2n ẋ)` (gravity gradient, centrifugal and
    /// Coriolis terms, linearised about the station).
    Hill {
        /// Mean motion n, rad/s.
        mean_motion_rad_s: f64,
        /// Residual atmosphere (vacuum or constant density).
        atmosphere: Atmosphere,
        /// Air velocity relative to the frame, m/s.
        wind_m_s: Vector3<f64>,
        /// Gust added to it, against time.
        gust: Option<GustTable>,
    },
}

impl EnvironmentModel {
    /// The model for a configuration's environment section, with the
    /// turbulence's path direction (when it has none of its own) the
    /// horizontal part of `lead_velocity_m_s` relative to the wind W₀.
    pub fn from_config_with_lead(e: &Environment, lead_velocity_m_s: [f64; 3]) -> Self {
        let mut m = Self::from_config(e);
        if let (EnvironmentModel::FlatEarth { turbulence, .. }, Some(t)) = (&mut m, &e.turbulence) {
            let w = e.wind_m_s;
            let dir = t
                .direction
                .unwrap_or(std::array::from_fn(|i| lead_velocity_m_s[i] - w[i]));
            *turbulence = Some(std::sync::Arc::new(Turbulence::new(t, dir, w)));
        }
        m
    }

    /// The model for a configuration's environment section (turbulence,
    /// if any, along its own direction or x: see
    /// [`EnvironmentModel::from_config_with_lead`]).
    pub fn from_config(e: &Environment) -> Self {
        if let Frame::Orbital { mean_motion_rad_s } = e.frame {
            return EnvironmentModel::Hill {
                mean_motion_rad_s,
                atmosphere: e.atmosphere.clone(),
                wind_m_s: Vector3::from(e.wind_m_s),
                gust: e.gust.clone(),
            };
        }
        EnvironmentModel::FlatEarth {
            gravity_m_s2: e.gravity_m_s2,
            atmosphere: e.atmosphere.clone(),
            wind_m_s: Vector3::from(e.wind_m_s),
            wind_profile: e.wind_profile.clone(),
            gust: e.gust.clone(),
            turbulence: e.turbulence.as_ref().map(|t| {
                std::sync::Arc::new(Turbulence::new(
                    t,
                    t.direction.unwrap_or([1.0, 0.0, 0.0]),
                    e.wind_m_s,
                ))
            }),
            us1976: matches!(e.atmosphere, Atmosphere::Us1976).then(us1976_table),
        }
    }

    /// The field model of this environment (gravity, or the Hill-frame
    /// terms).
    #[inline]
    pub fn field(&self) -> Field {
        match self {
            EnvironmentModel::FlatEarth { gravity_m_s2, .. } => Field::Uniform {
                acceleration_m_s2: [0.0, 0.0, -gravity_m_s2],
            },
            EnvironmentModel::Hill {
                mean_motion_rad_s, ..
            } => Field::Hill {
                mean_motion_rad_s: *mean_motion_rad_s,
            },
        }
    }

    /// Acceleration of the field on any mass at position `p_m` moving at
    /// `v_m_s`, m/s²: gravity, and in the orbital frame the gravity-gradient,
    /// centrifugal and Coriolis terms ([`Field::acceleration`]).
    #[inline]
    pub fn field_acceleration(&self, p_m: &Vector3<f64>, v_m_s: &Vector3<f64>) -> Vector3<f64> {
        self.field().acceleration(p_m, v_m_s)
    }

    /// Air at position `p_m`.
    #[inline]
    pub fn air(&self, p_m: &Vector3<f64>) -> Air {
        let (rho, a) = match self {
            EnvironmentModel::FlatEarth {
                atmosphere, us1976, ..
            } => match us1976 {
                Some(table) => table.density_and_sound_speed(p_m[2]),
                None => atmosphere.density_and_sound_speed(p_m[2]),
            },
            EnvironmentModel::Hill { atmosphere, .. } => atmosphere.density_and_sound_speed(0.0),
        };
        Air {
            density_kg_m3: rho,
            speed_of_sound_m_s: a,
        }
    }

    /// Air density at position `p_m`, kg/m³ (the beads need no speed of sound).
    #[inline]
    pub fn air_density(&self, p_m: &Vector3<f64>) -> f64 {
        self.air(p_m).density_kg_m3
    }

    /// Wind velocity at position `p_m` and time `t_s`, m/s: the profile's
    /// wind at the altitude `p_m[2]` plus the gust at `t_s`
    /// ([`crate::wind`]) plus the turbulence ([`crate::turbulence`]);
    /// exactly W₀ with the uniform profile, no gust and no turbulence.
    #[inline]
    pub fn wind_at(&self, p_m: &Vector3<f64>, t_s: f64) -> Vector3<f64> {
        let (w, profile, gust) = self.wind_parts();
        let mut w = if profile.is_uniform() {
            *w
        } else {
            Vector3::from(profile.at(&[w.x, w.y, w.z], p_m[2]))
        };
        if let Some(g) = gust {
            w += Vector3::from(g.at(t_s));
        }
        if let Some(tb) = self.turbulence() {
            w += Vector3::from(tb.at(&[p_m.x, p_m.y, p_m.z], t_s));
        }
        w
    }

    /// The turbulence field, if any ([`crate::turbulence`]).
    #[inline]
    pub fn turbulence(&self) -> Option<&Turbulence> {
        match self {
            EnvironmentModel::FlatEarth { turbulence, .. } => turbulence.as_deref(),
            EnvironmentModel::Hill { .. } => None,
        }
    }

    /// W₀, m/s, the profile and the gust.
    #[inline]
    pub fn wind_parts(&self) -> (&Vector3<f64>, &WindProfile, Option<&GustTable>) {
        const UNIFORM: &WindProfile = &WindProfile::Uniform;
        match self {
            EnvironmentModel::FlatEarth {
                wind_m_s,
                wind_profile,
                gust,
                ..
            } => (wind_m_s, wind_profile, gust.as_ref()),
            EnvironmentModel::Hill { wind_m_s, gust, .. } => (wind_m_s, UNIFORM, gust.as_ref()),
        }
    }

    /// Whether there is any air at all (false skips every drag computation).
    pub fn has_air(&self) -> bool {
        match self {
            EnvironmentModel::FlatEarth { atmosphere, .. }
            | EnvironmentModel::Hill { atmosphere, .. } => {
                !matches!(atmosphere, Atmosphere::Vacuum)
                    && !matches!(atmosphere, Atmosphere::Constant { density_kg_m3, .. } if *density_kg_m3 == 0.0)
            }
        }
    }
}
