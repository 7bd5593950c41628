//! Discretisation of the line into beads and elements (Frost 1999, eqs. 11–12).
//!
//! Node 0 is the lead, node n the follower, nodes 1..n−1 the beads. Element i
//! joins nodes i and i+1. Interior elements are `L/(n−1)` long; the two end
//! elements are half that, `L/(2(n−1))`, so the lengths add up to L. Beads
//! carry equal shares of the line's mass, `m_l L/(n−1)`.

/// The chain's fixed geometry at full deployment.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Number of elements n (= beads + 1).
    pub elements: usize,
    /// Unstretched length of each element at full deployment, m.
    pub rest_length_m: Vec<f64>,
    /// `suffix_length_m[i]` = sum of `rest_length_m[i..]`, m (length n + 1).
    pub suffix_length_m: Vec<f64>,
    /// Interior element length `L/(n−1)`, m.
    pub interior_length_m: f64,
    /// Bead mass at full deployment, `m_l L/(n−1)`, kg.
    pub bead_mass_kg: f64,
}

impl Chain {
    /// The chain of `beads` beads (>= 1) on a line of `length_m` m and
    /// `density_kg_m` kg/m.
    ///
    /// ```
    /// let c = tether_core::chain::Chain::new(1000.0, 0.01, 4);
    /// assert_eq!(c.elements, 5);
    /// assert_eq!(c.rest_length_m, vec![125.0, 250.0, 250.0, 250.0, 125.0]);
    /// assert!((c.bead_mass_kg - 2.5).abs() < 1e-12);
    /// ```
    pub fn new(length_m: f64, density_kg_m: f64, beads: usize) -> Self {
        let beads = beads.max(1);
        let n = beads + 1;
        let interior = length_m / beads as f64;
        let mut rest = vec![interior; n];
        rest[0] = 0.5 * interior;
        rest[n - 1] = 0.5 * interior;
        let mut suffix = vec![0.0; n + 1];
        for i in (0..n).rev() {
            suffix[i] = suffix[i + 1] + rest[i];
        }
        Chain {
            elements: n,
            rest_length_m: rest,
            suffix_length_m: suffix,
            interior_length_m: interior,
            bead_mass_kg: density_kg_m * interior,
        }
    }

    /// Number of nodes, n + 1.
    pub fn nodes(&self) -> usize {
        self.elements + 1
    }

    /// Distance along the unstretched line from the lead to node `i`, m.
    pub fn arc_length_to_node_m(&self, i: usize) -> f64 {
        self.suffix_length_m[0] - self.suffix_length_m[i]
    }
}
