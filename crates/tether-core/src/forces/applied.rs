//! Applied forces: constant forces on named nodes over time windows (the
//! scenario's `[[applied_force]]` tables), in the simulation frame.
//!
//! A force acts on its node for `start ≤ t < end`; the switching times are
//! integrator events (`EventKind::Mark`), so no step straddles one.

use nalgebra::Vector3;

use super::ForceModel;
use crate::config::{AppliedForceConfig, ForceTarget};

/// One applied force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AppliedForce {
    /// Node it acts on (0 = lead, n = follower).
    pub node: usize,
    /// Force, N.
    pub force_n: Vector3<f64>,
    /// Start of the window, s.
    pub start_s: f64,
    /// End of the window, s.
    pub end_s: f64,
}

impl AppliedForce {
    /// Whether it acts at time `t`, s.
    #[inline]
    pub fn acts_at(&self, t: f64) -> bool {
        t >= self.start_s && t < self.end_s
    }
}

/// The applied-force model: every applied force of the scenario.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AppliedForces {
    /// The forces, in the order of the scenario.
    pub forces: Vec<AppliedForce>,
}

impl AppliedForces {
    /// The forces of a configuration on a chain of `elements` elements.
    pub fn new(config: &[AppliedForceConfig], elements: usize) -> Self {
        AppliedForces {
            forces: config
                .iter()
                .map(|f| AppliedForce {
                    node: match f.target {
                        ForceTarget::Lead => 0,
                        ForceTarget::Follower => elements,
                        ForceTarget::Bead(i) => i,
                    },
                    force_n: Vector3::from(f.force_n),
                    start_s: f.start_s,
                    end_s: f.end_s,
                })
                .collect(),
        }
    }

    /// Whether there are none.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.forces.is_empty()
    }

    /// Whether any force acts at time `t`, s.
    #[inline]
    pub fn any_at(&self, t: f64) -> bool {
        self.forces.iter().any(|f| f.acts_at(t))
    }

    /// The sum of the forces on node `i` at time `t`, N.
    #[inline]
    pub fn on_node(&self, t: f64, i: usize) -> Vector3<f64> {
        let mut f = Vector3::zeros();
        for a in &self.forces {
            if a.node == i && a.acts_at(t) {
                f += a.force_n;
            }
        }
        f
    }

    /// The times at which a force switches on or off, s (sorted, unique).
    pub fn switching_times(&self) -> Vec<f64> {
        let mut marks: Vec<f64> = self
            .forces
            .iter()
            .flat_map(|a| [a.start_s, a.end_s])
            .collect();
        marks.sort_by(f64::total_cmp);
        marks.dedup();
        marks
    }
}

impl ForceModel for AppliedForces {
    fn name(&self) -> &'static str {
        "applied forces"
    }
}
