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
    /// External force on each node (0 = lead, n = follower), N; zero by
    /// default.
    pub external_force_n: Vec<[f64; 3]>,
    /// Reel resistance, N, used instead of the reel law's resistance plus
    /// friction while the reel pays out (`None`: the law).
    pub reel_resistance_override_n: Option<f64>,
}

impl RunInputs {
    /// Zero inputs for a chain of `nodes` nodes.
    pub fn new(nodes: usize) -> Self {
        RunInputs {
            external_force_n: vec![[0.0; 3]; nodes],
            reel_resistance_override_n: None,
        }
    }

    /// Whether any external force is non-zero.
    #[inline]
    pub fn any_external_force(&self) -> bool {
        self.external_force_n
            .iter()
            .any(|f| f[0] != 0.0 || f[1] != 0.0 || f[2] != 0.0)
    }

    /// Adds the external forces to `per_node`, N.
    #[inline]
    pub fn add_to(&self, per_node: &mut [[f64; 3]]) {
        for (acc, f) in per_node.iter_mut().zip(&self.external_force_n) {
            for j in 0..3 {
                acc[j] += f[j];
            }
        }
    }
}
