//! Edge crossing: the Note's side test "Dir" (eq. 3) and the contact point
//! closest to the segment (eqs. 4–9).

use nalgebra::Vector3;

use super::quad::Edge;

/// The Note's triple product (eq. 3):
/// `Dir = [(Edge(L_E) − S0) × (Edge(0) − S0)] · (S1 − S0)`, m³.
///
/// Its sign tells on which side of the edge's line the segment S0→S1 lies;
/// it changes sign when the two lines pass through each other.
///
/// ```
/// use nalgebra::Vector3;
/// use tether_core::contact::{side, Edge};
/// let e = Edge { start_m: Vector3::zeros(), unit: Vector3::x(), length_m: 2.0 };
/// // A vertical segment on either side of the edge (the x axis).
/// let seg = |y: f64| (Vector3::new(1.0, y, -1.0), Vector3::new(1.0, y, 1.0));
/// let (a0, a1) = seg(0.5);
/// let (b0, b1) = seg(-0.5);
/// assert!(side(&e, &a0, &a1) * side(&e, &b0, &b1) < 0.0);
/// ```
#[inline]
pub fn side(edge: &Edge, s0: &Vector3<f64>, s1: &Vector3<f64>) -> f64 {
    (edge.end_m() - s0)
        .cross(&(edge.start_m - s0))
        .dot(&(s1 - s0))
}

/// Where the segment's line passes closest to the edge's line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closest {
    /// Distance along the edge from its start, m (eq. 6).
    pub p_m: f64,
    /// Fraction of the way along the segment from S0 to S1 (0..1 within it).
    pub q_fraction: f64,
    /// Distance between the two lines there, m.
    pub gap_m: f64,
}

/// The intersection point IP of eqs. 5–7: the point of the edge's line
/// closest to the segment's line, with the position along the segment.
/// `None` when the lines are parallel.
pub fn closest(edge: &Edge, s0: &Vector3<f64>, s1: &Vector3<f64>) -> Option<Closest> {
    let s = s1 - s0;
    let e = edge.unit;
    let w = edge.start_m - s0;
    let (a, b, c) = (e.dot(&e), e.dot(&s), s.dot(&s));
    let (d, f) = (e.dot(&w), s.dot(&w));
    let den = a * c - b * b;
    if den.is_nan() || den <= 1e-14 * a * c {
        return None;
    }
    // Minimise |E0 + e p − S0 − s q|² over p and q (eq. 5).
    let p = (b * f - c * d) / den;
    let q = (a * f - b * d) / den;
    let gap = (w + e * p - s * q).norm();
    Some(Closest {
        p_m: p,
        q_fraction: q,
        gap_m: gap,
    })
}

/// Eqs. 8–9 read as "the intersection lies within both the edge and the
/// segment" (the scan's `> 0` in eq. 9 would put it outside the segment; the
/// sense is clearly within).
#[inline]
pub fn within_bounds(edge: &Edge, c: &Closest) -> bool {
    (0.0..=edge.length_m).contains(&c.p_m) && (0.0..=1.0).contains(&c.q_fraction)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge() -> Edge {
        Edge {
            start_m: Vector3::new(0.0, 0.0, 0.0),
            unit: Vector3::x(),
            length_m: 4.0,
        }
    }

    #[test]
    fn closest_point_of_skew_lines_matches_geometry() {
        // Segment parallel to z at x = 1.5, y = 0.3: closest edge point x = 1.5.
        let s0 = Vector3::new(1.5, 0.3, -2.0);
        let s1 = Vector3::new(1.5, 0.3, 2.0);
        let c = closest(&edge(), &s0, &s1).unwrap();
        assert!((c.p_m - 1.5).abs() < 1e-14);
        assert!((c.q_fraction - 0.5).abs() < 1e-14);
        assert!((c.gap_m - 0.3).abs() < 1e-14);
        assert!(within_bounds(&edge(), &c));
    }

    #[test]
    fn eq6_agrees_with_the_minimisation() {
        // The Note's closed form (eq. 6), with S the segment vector and E the
        // unit edge direction, against our minimisation, on a skew pair.
        let e = Edge {
            start_m: Vector3::new(0.2, -0.1, 0.3),
            unit: Vector3::new(1.0, 0.2, -0.1).normalize(),
            length_m: 3.0,
        };
        let s0 = Vector3::new(0.7, 1.0, -1.0);
        let s1 = Vector3::new(1.1, -1.3, 1.2);
        let s = s1 - s0;
        let sxe = s.cross(&e.unit);
        let p6 = (sxe.dot(&e.start_m.cross(&s)) - sxe.dot(&s0.cross(&s))) / sxe.norm_squared();
        let c = closest(&e, &s0, &s1).unwrap();
        assert!((c.p_m - p6).abs() < 1e-12, "{} vs {p6}", c.p_m);
    }

    #[test]
    fn side_changes_sign_exactly_when_lines_cross() {
        let e = edge();
        let s0 = |y: f64| Vector3::new(1.0, y, -1.0);
        let s1 = |y: f64| Vector3::new(1.0, y, 1.0);
        assert!(side(&e, &s0(0.1), &s1(0.1)) * side(&e, &s0(-0.1), &s1(-0.1)) < 0.0);
        assert_eq!(side(&e, &s0(0.0), &s1(0.0)), 0.0);
    }

    #[test]
    fn outside_the_edge_is_not_within_bounds() {
        let s0 = Vector3::new(5.0, 0.0, -1.0);
        let s1 = Vector3::new(5.0, 0.0, 1.0);
        let c = closest(&edge(), &s0, &s1).unwrap();
        assert!(!within_bounds(&edge(), &c));
    }
}
