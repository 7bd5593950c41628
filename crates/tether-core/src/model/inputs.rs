//! Inputs a host changes between steps of a [`Run`](crate::sim::Run): an
//! external force on any node and an override of the reel's resistance.

use serde::{Deserialize, Serialize};

/// Per-run inputs set from outside the model between steps (a host
/// simulator's coupling forces, a winch controller's brake force).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RunInputs {
    /// External force on each node, N (world frame), one per node
    /// (0 = lead, n = follower); zero by default.
    pub external_force_n: Vec<[f64; 3]>,
    /// Whether any external force is non-zero (the sweep skips them
    /// otherwise).
    pub any_external: bool,
    /// A reel resistance that replaces the resistance law, N (>= 0);
    /// `None`: the law of the configuration.
    pub reel_resistance_override_n: Option<f64>,
}

impl RunInputs {
    /// No external forces on `nodes` nodes, the configured reel law.
    pub fn new(nodes: usize) -> Self {
        RunInputs {
            external_force_n: vec![[0.0; 3]; nodes],
            any_external: false,
            reel_resistance_override_n: None,
        }
    }
}
