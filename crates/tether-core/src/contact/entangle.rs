//! Entanglement measures: how far the line wraps an edge, and whether two
//! edges it touches share a corner.
//!
//! The *wrap angle* of the line at a contact is the angle through which the
//! line's direction turns there, seen along the edge: with `u` the piece
//! arriving at the contact point (from the lead side) and `v` the piece
//! leaving it, both projected on the plane normal to the edge's unit vector
//! Ê, it is the signed angle from `u` to `v` about Ê (right-hand rule),
//! in (−π, π]. A straight line has 0; a line folded flat over a thin plate's
//! edge approaches ±π. The wrap of the line around an edge is the sum over
//! its contacts on that edge, and its number of turns that sum over 2π.

use nalgebra::Vector3;

use super::quad::Edge;

/// The signed angle, rad, through which the line a → `at` → b turns at the
/// point `at` of `edge`, about the edge's unit vector (see the [module
/// documentation](self)); 0 when either piece runs along the edge.
///
/// ```
/// use nalgebra::Vector3;
/// use tether_core::contact::{turn_angle_rad, Edge};
/// let e = Edge { start_m: Vector3::zeros(), unit: Vector3::x(), length_m: 2.0 };
/// // Up from below the edge (−z) and away along +y: a quarter turn about +x.
/// let a = Vector3::new(1.0, 0.0, -1.0);
/// let b = Vector3::new(1.0, 1.0, 0.0);
/// let th = turn_angle_rad(&e, &a, &Vector3::new(1.0, 0.0, 0.0), &b);
/// assert!((th + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
/// ```
pub fn turn_angle_rad(edge: &Edge, a: &Vector3<f64>, at: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let e = edge.unit;
    let flat = |d: Vector3<f64>| d - e * e.dot(&d);
    let u = flat(at - a);
    let v = flat(b - at);
    let (nu, nv) = (u.norm(), v.norm());
    if nu <= 1e-12 * (at - a).norm() || nv <= 1e-12 * (b - at).norm() || nu == 0.0 || nv == 0.0 {
        return 0.0;
    }
    e.dot(&u.cross(&v)).atan2(u.dot(&v))
}

/// Whether two edges share a corner (or are the same edge): their end
/// points coincide within 1e-6 of the longer edge's length. Edges of
/// different quads that meet at a corner (a mesh's neighbouring faces) are
/// adjacent too.
pub fn edges_adjacent(a: &Edge, b: &Edge) -> bool {
    let tol = 1e-6 * a.length_m.max(b.length_m);
    let ends_a = [a.start_m, a.end_m()];
    let ends_b = [b.start_m, b.end_m()];
    ends_a
        .iter()
        .any(|x| ends_b.iter().any(|y| (x - y).norm() <= tol))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn edge() -> Edge {
        Edge {
            start_m: Vector3::zeros(),
            unit: Vector3::x(),
            length_m: 4.0,
        }
    }

    #[test]
    fn straight_line_has_no_wrap() {
        let at = Vector3::new(1.0, 0.0, 0.0);
        let th = turn_angle_rad(
            &edge(),
            &Vector3::new(0.5, 0.0, -1.0),
            &at,
            &Vector3::new(1.5, 0.0, 1.0),
        );
        assert!(th.abs() < 1e-12, "{th}");
    }

    #[test]
    fn folded_line_approaches_a_half_turn_of_either_sign() {
        let at = Vector3::new(1.0, 0.0, 0.0);
        // In along +y below the plate's edge, back along −y just above it.
        let a = Vector3::new(1.0, -3.0, -1e-3);
        let b = Vector3::new(1.0, -3.0, 1e-3);
        let th = turn_angle_rad(&edge(), &a, &at, &b);
        assert!((th.abs() - PI).abs() < 1e-3, "{th}");
        // The mirror image turns the other way.
        let th2 = turn_angle_rad(&edge(), &b, &at, &a);
        assert!((th + th2).abs() < 1e-12, "{th} {th2}");
        // Along the edge the turn is measured in the normal plane only.
        let a3 = a + Vector3::new(-5.0, 0.0, 0.0);
        let th3 = turn_angle_rad(&edge(), &a3, &at, &b);
        assert!((th3 - th).abs() < 1e-9, "{th3}");
    }

    #[test]
    fn adjacency_is_a_shared_corner() {
        let a = edge();
        let b = Edge {
            start_m: Vector3::new(4.0, 0.0, 0.0),
            unit: Vector3::y(),
            length_m: 2.0,
        };
        let c = Edge {
            start_m: Vector3::new(4.0, 2.0, 0.0),
            unit: -Vector3::x(),
            length_m: 4.0,
        };
        assert!(edges_adjacent(&a, &a));
        assert!(edges_adjacent(&a, &b));
        assert!(edges_adjacent(&b, &c));
        assert!(!edges_adjacent(&a, &c));
    }
}
