//! The external force: a per-run input a host simulator (or a controller)
//! sets between steps, one force per node, in the simulation frame, held
//! constant until it is changed. It is added to the node's force like an
//! applied force; while every entry is zero it costs nothing.
//!
//! [`RunInputs`] also carries the reel-resistance override (the reel law's
//! resistance replaced by a given force, for a closed-loop winch).

use serde::{Deserialize, Serialize};

/// Inputs of one run that a host changes between steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct RunInputs {
    /// External force on each node (0 = lead, n = follower), N: empty (the
    /// default: no external force, checked at no cost) or one entry per
    /// node.
    pub external_force_n: Vec<[f64; 3]>,
    /// Reel resistance, N, used instead of the reel law's resistance plus
    /// friction while the reel pays out (`None`: the law).
    pub reel_resistance_override_n: Option<f64>,
}

impl RunInputs {
    /// Sets the external force on node `node` of a chain of `nodes` nodes
    /// to `force_n`, N (the list grows to one entry per node, zeros, at the
    /// first call).
    pub fn set_external_force(&mut self, nodes: usize, node: usize, force_n: [f64; 3]) {
        if self.external_force_n.len() != nodes {
            self.external_force_n.resize(nodes, [0.0; 3]);
        }
        self.external_force_n[node] = force_n;
    }

    /// Whether any external force is non-zero.
    #[inline]
    pub fn any_external_force(&self) -> bool {
        !self.external_force_n.is_empty()
            && self
                .external_force_n
                .iter()
                .any(|f| f[0] != 0.0 || f[1] != 0.0 || f[2] != 0.0)
    }
}
