//! The state of an edge contact as the engine keeps it: the committed
//! contact ([`ActiveContact`], changed only between accepted steps) and what
//! one right-hand-side evaluation solved for it ([`ContactTrial`]); shared
//! by the contact force model (`forces::edge_contact`) and the contact
//! events (`model::features::edge_contacts`).

use nalgebra::Vector3;

/// One edge contact (committed state).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ActiveContact {
    /// Contact number, 1-based (kept when sliding past a bead).
    pub id: usize,
    /// Quad index.
    pub quad: usize,
    /// Edge index in the quad.
    pub edge: usize,
    /// Element carrying it (global index, 0 = the element at the lead).
    pub element: usize,
    /// The free-side sign of the triple product of its chord (the sign on
    /// the side clear of the edge), from the geometry
    /// ([`Quad::free_side`](crate::contact::Quad::free_side): which side of
    /// the quad's plane the chord's lead end is on); the triple product's
    /// sign before the crossing only where the chord lies in the plane.
    pub side: f64,
    /// Position along the edge, m.
    pub p_m: f64,
    /// Unstretched line between the contact and the element's
    /// follower-side node, m (for all-out deployment, in full-length units).
    pub w_m: f64,
    /// Time it was made, s.
    pub made_s: f64,
    /// A neighbour element took it over (it slid past a bead); its release
    /// is not reported again.
    pub superseded: bool,
}

/// What a right-hand-side evaluation solved for one contact.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ContactTrial {
    /// Solved position along the edge, m.
    pub p_m: f64,
    /// Solved unstretched line to the follower-side node, m.
    pub w_m: f64,
    /// Load of the tether on the edge, N.
    pub load_n: Vector3<f64>,
    /// Sliding along the edge.
    pub sliding: bool,
    /// Pulled off the end of its edge.
    pub off_edge: bool,
}

/// `v / sqrt(|v|² + ε²)`: the unit vector of `v`, fading to zero within ε.
#[inline]
pub(crate) fn soft_unit(v: Vector3<f64>, eps: f64) -> Vector3<f64> {
    v / (v.norm_squared() + eps * eps).sqrt()
}

/// The unit vector of `v`, or zero for a zero vector.
#[inline]
pub(crate) fn unit(v: Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    if n > 0.0 {
        v / n
    } else {
        Vector3::zeros()
    }
}
