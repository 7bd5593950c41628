//! Applied forces: constant forces on named nodes over time windows (the
//! scenario's `[[applied_force]]` tables), in the simulation frame, and
//! forces against time (`[[force_history]]`, [`crate::history`]), in the
//! simulation frame or a rigid end's body axes.
//!
//! A force acts on its node for `start ≤ t < end`; the switching times are
//! integrator events (`EventKind::Mark`), so no step straddles one.

use nalgebra::Vector3;

use super::ForceModel;
use crate::config::{AppliedForceConfig, ForceAxes, ForceHistoryConfig, ForceTarget};
use crate::history::VectorHistory;

fn node_of(target: ForceTarget, elements: usize) -> usize {
    match target {
        ForceTarget::Lead => 0,
        ForceTarget::Follower => elements,
        ForceTarget::Bead(i) => i,
    }
}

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

/// A force against time on one node ([`crate::history`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ForceHistory {
    /// Node it acts on (0 = lead, n = follower).
    pub node: usize,
    /// Given in the body axes of a rigid end (else the simulation frame).
    pub body_axes: bool,
    /// The force, N, against time, s.
    pub force: VectorHistory,
}

/// The applied-force model: every applied force of the scenario and every
/// force history.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AppliedForces {
    /// The forces, in the order of the scenario.
    pub forces: Vec<AppliedForce>,
    /// The force histories (`[[force_history]]`), in the order of the
    /// scenario.
    pub histories: Vec<ForceHistory>,
}

impl AppliedForces {
    /// The forces of a configuration on a chain of `elements` elements.
    pub fn new(config: &[AppliedForceConfig], elements: usize) -> Self {
        AppliedForces {
            forces: config
                .iter()
                .map(|f| AppliedForce {
                    node: node_of(f.target, elements),
                    force_n: Vector3::from(f.force_n),
                    start_s: f.start_s,
                    end_s: f.end_s,
                })
                .collect(),
            histories: Vec::new(),
        }
    }

    /// Adds the force histories of a configuration.
    pub fn with_histories(mut self, config: &[ForceHistoryConfig], elements: usize) -> Self {
        self.histories = config
            .iter()
            .map(|h| ForceHistory {
                node: node_of(h.target, elements),
                body_axes: h.axes == ForceAxes::Body,
                force: h.force.clone(),
            })
            .collect();
        self
    }

    /// The sum of the world-axis force histories on node `i` at `t`, N
    /// (added to [`AppliedForces::on_node`]).
    #[inline]
    pub fn histories_on_node(&self, t: f64, i: usize) -> Vector3<f64> {
        let mut f = Vector3::zeros();
        for h in self
            .histories
            .iter()
            .filter(|h| h.node == i && !h.body_axes)
        {
            f += Vector3::from(h.force.at(t));
        }
        f
    }

    /// The sum of the body-axis force histories on node `i` at `t`, N, in
    /// the body axes (`None` when there are none).
    #[inline]
    pub fn body_axes_on_node(&self, t: f64, i: usize) -> Option<Vector3<f64>> {
        let mut any = None;
        for h in self.histories.iter().filter(|h| h.node == i && h.body_axes) {
            *any.get_or_insert(Vector3::zeros()) += Vector3::from(h.force.at(t));
        }
        any
    }

    /// Whether there are none.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.forces.is_empty() && self.histories.is_empty()
    }

    /// Whether any force acts at time `t`, s.
    #[inline]
    pub fn any_at(&self, t: f64) -> bool {
        !self.histories.is_empty() || self.forces.iter().any(|f| f.acts_at(t))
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
        if !self.histories.is_empty() {
            f += self.histories_on_node(t, i);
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
