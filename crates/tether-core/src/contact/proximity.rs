//! How close a straight piece of the line comes to a quad: the distance
//! between a segment and the quad's outline (its mid-plane polygon, convex),
//! less the quad's thickness (the faces lie a thickness either side of the
//! plane, as for the face impacts). Used by the proximity-triggered
//! severance (`[severance] proximity`).

use nalgebra::Vector3;

use super::quad::Quad;

/// The shortest distance between the segments `a0 → a1` and `b0 → b1`, m.
pub fn segment_segment_distance_m(
    a0: &Vector3<f64>,
    a1: &Vector3<f64>,
    b0: &Vector3<f64>,
    b1: &Vector3<f64>,
) -> f64 {
    let (d1, d2, r) = (a1 - a0, b1 - b0, a0 - b0);
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&r));
    let (s, t);
    if a <= f64::EPSILON && e <= f64::EPSILON {
        return r.norm();
    }
    if a <= f64::EPSILON {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= f64::EPSILON {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let den = a * e - b * b;
            let s0 = if den > 1e-14 * a * e {
                ((b * f - c * e) / den).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            } else {
                t = t0;
                s = s0;
            }
        }
    }
    ((a0 + d1 * s) - (b0 + d2 * t)).norm()
}

/// The distance of the point `x` from the quad's outline (the polygon in
/// its plane), m.
fn point_polygon_distance_m(q: &Quad, x: &Vector3<f64>) -> f64 {
    if q.contains_projection(x) {
        return q.signed_distance_m(x).abs();
    }
    q.edges
        .iter()
        .map(|e| {
            let p = e.unit.dot(&(x - e.start_m)).clamp(0.0, e.length_m);
            (x - e.point(p)).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The gap between the segment `a → b` and the quad, m: the distance from
/// the quad's outline less its thickness, at least 0 (0 also when the
/// segment passes through the quad).
///
/// ```
/// use tether_core::config::QuadConfig;
/// use tether_core::contact::{segment_quad_gap_m, Quad};
/// use nalgebra::Vector3;
/// let q = Quad::new(&QuadConfig {
///     name: "panel".into(),
///     corners_m: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
///     thickness_m: 0.01,
///     friction: 0.3,
///     restitution: 0.5,
/// }).unwrap();
/// let v = |x: f64, y: f64, z: f64| Vector3::new(x, y, z);
/// // Above the face, 0.5 m from the plane.
/// assert!((segment_quad_gap_m(&q, &v(0.2, 0.2, 0.5), &v(0.8, 0.7, 0.5)) - 0.49).abs() < 1e-12);
/// // Beside the edge x = 1, 2 m beyond it in the plane.
/// assert!((segment_quad_gap_m(&q, &v(3.0, 0.0, 0.0), &v(3.0, 1.0, 0.0)) - 1.99).abs() < 1e-12);
/// // Through it.
/// assert_eq!(segment_quad_gap_m(&q, &v(0.5, 0.5, 1.0), &v(0.5, 0.5, -1.0)), 0.0);
/// ```
pub fn segment_quad_gap_m(q: &Quad, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    if q.segment_inset_m(a, b).is_some_and(|d| d >= 0.0) {
        return 0.0;
    }
    let mut d = point_polygon_distance_m(q, a).min(point_polygon_distance_m(q, b));
    for e in &q.edges {
        d = d.min(segment_segment_distance_m(a, b, &e.start_m, &e.end_m()));
    }
    (d - q.thickness_m).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distance_against_brute_force() {
        // Sampled minimum over both segments, fine grid.
        let cases = [
            (
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.5, 1.0, -1.0],
                [0.5, 1.0, 1.0],
            ),
            (
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [2.0, 1.0, 0.0],
                [3.0, 2.0, 0.5],
            ),
            (
                [0.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 0.1, 0.0],
                [1.0, 1.1, 0.0],
            ),
        ];
        for (a0, a1, b0, b1) in cases {
            let v = |x: [f64; 3]| Vector3::from(x);
            let (a0, a1, b0, b1) = (v(a0), v(a1), v(b0), v(b1));
            let exact = segment_segment_distance_m(&a0, &a1, &b0, &b1);
            let mut best = f64::INFINITY;
            let n = 400;
            for i in 0..=n {
                for j in 0..=n {
                    let (s, t) = (i as f64 / n as f64, j as f64 / n as f64);
                    best = best.min(((a0 + (a1 - a0) * s) - (b0 + (b1 - b0) * t)).norm());
                }
            }
            assert!(
                exact <= best + 1e-12 && best - exact < 5e-3,
                "{exact} {best}"
            );
        }
    }
}
