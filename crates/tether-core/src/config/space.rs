//! The space-tether features of the collision Note (System 2): the
//! structure's panels, extra forces on the line, severance, retrieval and an
//! initial skip-rope motion. All are off by default, so a configuration
//! without a `space` section behaves exactly as before.

use serde::{Deserialize, Serialize};

use super::{check, finite_vec, non_negative, positive, Vec3};
pub use crate::contact::QuadConfig;
use crate::error::ConfigError;
pub use crate::reel::RetrievalLaw;

/// Current along the tether in a constant magnetic field: each element
/// carries the Lorentz force `I ℓ × B`, half on each end node, with ℓ the
/// element's vector from the lead-side node to the follower-side node.
/// Scenario files: `[electrodynamic]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ElectrodynamicConfig {
    /// Current I, A, flowing from the lead towards the follower (any sign).
    pub current_a: f64,
    /// Magnetic field B in the simulation frame, T.
    pub magnetic_field_t: Vec3,
}

/// Which node an applied force acts on (scenario files: `target = "lead"`,
/// `"follower"` or `"bead N"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", content = "index", rename_all = "kebab-case")]
pub enum ForceTarget {
    /// The lead body (node 0: the station in orbit).
    Lead,
    /// The follower body (the sub-satellite).
    Follower,
    /// Bead `i`, 1 ..= beads, counted from the lead.
    Bead(usize),
}

/// A constant force on one node over a time window. Scenario files: one
/// `[[applied_force]]` each.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AppliedForceConfig {
    /// The node it acts on.
    pub target: ForceTarget,
    /// Force, N, in the simulation frame.
    pub force_n: Vec3,
    /// Start of the window, s (>= 0).
    pub start_s: f64,
    /// End of the window, s (> start).
    pub end_s: f64,
}

/// Cutting the tether. Scenario files: `[severance]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SeveranceConfig {
    /// The element cut, 1 ..= elements counted from the lead (1 is the
    /// element leaving the reel). `None`: whichever element first exceeds the
    /// breaking load (then `breaking_load_n` is required).
    pub element: Option<usize>,
    /// Cut at this time, s (>= 0).
    pub time_s: Option<f64>,
    /// Cut when the element's tension exceeds this, N (> 0).
    pub breaking_load_n: Option<f64>,
}

/// Retrieval: the reel hauls line in and absorbs beads as they arrive (the
/// reverse of pop-out deployment). Scenario files: `[retrieval]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RetrievalConfig {
    /// When hauling starts, s (>= 0). Before it the reel is locked.
    pub start_time_s: f64,
    /// The haul-in law.
    pub law: RetrievalLaw,
    /// Hauling stops (the reel locks) when line out falls to this, m
    /// (>= 0, < tether length; default 0), or to the shortest exit element
    /// length if that is longer.
    pub stop_line_out_m: f64,
}

/// An initial out-of-plane "skip-rope" motion of the line: every node gets
/// the extra velocity `speed · sin(π x/L) · direction`, x its distance along
/// the line from the lead. Scenario files: `skip_rope_speed` and
/// `skip_rope_direction` in `[deployment]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SkipRopeConfig {
    /// Peak speed at mid-line, m/s.
    pub speed_m_s: f64,
    /// Direction of the motion (unit vector; normalised).
    pub direction: Vec3,
}

/// All space-tether features (default: none).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct SpaceConfig {
    /// The structure's quads (default none: no contact detection at all).
    pub quads: Vec<QuadConfig>,
    /// Electrodynamic force on the line (default none).
    pub electrodynamic: Option<ElectrodynamicConfig>,
    /// Applied forces (default none).
    pub applied_forces: Vec<AppliedForceConfig>,
    /// Severance (default none).
    pub severance: Option<SeveranceConfig>,
    /// Retrieval (default none).
    pub retrieval: Option<RetrievalConfig>,
    /// Initial skip-rope motion (default none).
    pub skip_rope: Option<SkipRopeConfig>,
}

impl SpaceConfig {
    /// Whether any feature is on.
    pub fn is_active(&self) -> bool {
        *self != SpaceConfig::default()
    }

    /// Checks every field against its range; keys are scenario key paths,
    /// arrays of tables indexed from 0 (`structure.quad[2].friction`,
    /// `applied_force[0].end`, `severance.element`,
    /// `deployment.skip_rope_speed`, …). `elements` is
    /// the tether's element count, `length_m` its length.
    pub fn validate(&self, elements: usize, length_m: f64) -> Result<(), ConfigError> {
        for (i, q) in self.quads.iter().enumerate() {
            let key = format!("structure.quad[{i}]");
            for (c, corner) in q.corners_m.iter().enumerate() {
                finite_vec(&format!("{key}.corners[{c}]"), corner, "m")?;
            }
            positive(&format!("{key}.thickness"), q.thickness_m, "m")?;
            non_negative(&format!("{key}.friction"), q.friction, "")?;
            check(
                q.restitution.is_finite() && (0.0..=1.0).contains(&q.restitution),
                &format!("{key}.restitution"),
                q.restitution,
                "",
                "a coefficient of restitution from 0 to 1",
            )?;
            crate::contact::Quad::new(q).map_err(|why| {
                ConfigError::new(format!("{key}.corners"), format!("{:?}", q.corners_m), why)
            })?;
        }
        if let Some(e) = &self.electrodynamic {
            check(
                e.current_a.is_finite(),
                "electrodynamic.current",
                e.current_a,
                "A",
                "a finite current",
            )?;
            finite_vec("electrodynamic.magnetic_field", &e.magnetic_field_t, "T")?;
        }
        for (i, f) in self.applied_forces.iter().enumerate() {
            let key = format!("applied_force[{i}]");
            if let ForceTarget::Bead(b) = f.target {
                if b < 1 || b >= elements {
                    return Err(ConfigError::new(
                        format!("{key}.target"),
                        format!("bead {b}"),
                        format!("a bead from 1 to {}", elements - 1),
                    ));
                }
            }
            finite_vec(&format!("{key}.force"), &f.force_n, "N")?;
            non_negative(&format!("{key}.start"), f.start_s, "s")?;
            check(
                f.end_s.is_finite() && f.end_s > f.start_s,
                &format!("{key}.end"),
                f.end_s,
                "s",
                &format!("a finite time after start ({} s)", f.start_s),
            )?;
        }
        if let Some(s) = &self.severance {
            if let Some(e) = s.element {
                if e < 1 || e > elements {
                    return Err(ConfigError::new(
                        "severance.element",
                        e,
                        format!("an element from 1 to {elements}"),
                    ));
                }
            }
            if let Some(t) = s.time_s {
                non_negative("severance.time", t, "s")?;
            }
            if let Some(b) = s.breaking_load_n {
                positive("severance.breaking_load", b, "N")?;
            }
            if s.time_s.is_none() && s.breaking_load_n.is_none() {
                return Err(ConfigError::new(
                    "severance",
                    "neither time nor breaking_load",
                    "a cut time, a breaking load, or both",
                ));
            }
            if s.element.is_none() && s.breaking_load_n.is_none() {
                return Err(ConfigError::new(
                    "severance.element",
                    "missing",
                    "an element to cut at severance.time (or a breaking_load, which lets any element break)",
                ));
            }
        }
        if let Some(r) = &self.retrieval {
            non_negative("retrieval.start_time", r.start_time_s, "s")?;
            match r.law {
                RetrievalLaw::Rate { rate_m_s } => positive("retrieval.rate", rate_m_s, "m/s")?,
                RetrievalLaw::Torque { torque_n_m } => {
                    positive("retrieval.torque", torque_n_m, "N m")?
                }
            }
            check(
                r.stop_line_out_m.is_finite()
                    && r.stop_line_out_m >= 0.0
                    && r.stop_line_out_m < length_m,
                "retrieval.stop_line_out",
                r.stop_line_out_m,
                "m",
                &format!("0 <= line out < tether.length ({length_m} m)"),
            )?;
        }
        if let Some(s) = &self.skip_rope {
            check(
                s.speed_m_s.is_finite(),
                "deployment.skip_rope_speed",
                s.speed_m_s,
                "m/s",
                "a finite speed",
            )?;
            finite_vec("deployment.skip_rope_direction", &s.direction, "")?;
            if super::unit_vector(&s.direction).is_none() {
                return Err(ConfigError::new(
                    "deployment.skip_rope_direction",
                    format!("{:?}", s.direction),
                    "a non-zero direction vector",
                ));
            }
        }
        Ok(())
    }
}
