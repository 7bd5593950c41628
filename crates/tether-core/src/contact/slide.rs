//! The tether's load on an edge and sliding along it (Note eqs. 16–19).

use nalgebra::Vector3;

/// The force of a wrapped tether on the edge at a contact point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeLoad {
    /// Resultant R of the two pieces' tensions on the edge, N (eq. 16).
    pub resultant_n: Vector3<f64>,
    /// Side force along the edge, `G = R · Ê`, N (eq. 17; signed).
    pub side_n: f64,
    /// Normal force magnitude `|N| = |R − G Ê|`, N (eq. 18).
    pub normal_n: f64,
}

fn unit(v: Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    if n > 0.0 {
        v / n
    } else {
        Vector3::zeros()
    }
}

/// Eqs. 16–18: the load at contact point `x_m` of the pieces towards
/// `prev_m` (tension `t_prev_n`) and `next_m` (tension `t_next_n`), split
/// along and normal to the edge direction `edge_unit`.
///
/// (Eq. 16 of the scan writes the second term as `(Seg(L) − IP)/|Seg(0) − IP|`;
/// each piece's direction is of course its own: towards `Seg(0)` for T2.)
///
/// ```
/// use nalgebra::Vector3;
/// use tether_core::contact::edge_load;
/// // A line over an edge along x, both legs hanging down in the y-z plane.
/// let l = edge_load(&Vector3::zeros(), &Vector3::new(0.0, -1.0, -1.0),
///                   &Vector3::new(0.0, 1.0, -1.0), 10.0, 10.0, &Vector3::x());
/// assert!(l.side_n.abs() < 1e-12);
/// assert!((l.normal_n - 20.0 * 0.5f64.sqrt()).abs() < 1e-12);
/// ```
pub fn edge_load(
    x_m: &Vector3<f64>,
    prev_m: &Vector3<f64>,
    next_m: &Vector3<f64>,
    t_prev_n: f64,
    t_next_n: f64,
    edge_unit: &Vector3<f64>,
) -> EdgeLoad {
    let r = unit(prev_m - x_m) * t_prev_n + unit(next_m - x_m) * t_next_n;
    let g = r.dot(edge_unit);
    EdgeLoad {
        resultant_n: r,
        side_n: g,
        normal_n: (r - edge_unit * g).norm(),
    }
}

/// Whether the side force exceeds friction, `|G| > μ |N|` (eq. 19), so the
/// contact slides.
#[inline]
pub fn slides(load: &EdgeLoad, friction: f64) -> bool {
    load.side_n.abs() > friction * load.normal_n * (1.0 + 1e-9) + 1e-12 * load.normal_n.max(1e-300)
}
