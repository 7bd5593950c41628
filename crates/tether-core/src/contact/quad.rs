//! A flat panel of the structure (a quad or a triangle): its corners,
//! edges, normal and the tests the contact model asks of it (Note, Fig. 1
//! and eqs. 20–21).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Default friction coefficient μ of a quad's edges
/// (`structure.quad[i].friction`).
pub const DEFAULT_QUAD_FRICTION: f64 = 0.3;

/// Default coefficient of restitution RC of a quad's face
/// (`structure.quad[i].restitution`).
pub const DEFAULT_QUAD_RESTITUTION: f64 = 0.5;

/// One flat panel of the structure (a solar panel, a truss face): a convex
/// planar polygon of 3 or 4 corners, fixed in the frame of the simulation
/// (the station frame in orbit). Scenario files: one `[[structure.quad]]`
/// each.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QuadConfig {
    /// Name used in events and outputs (default `quad <index>`).
    pub name: String,
    /// The 3 or 4 corners in order around the panel, m. They must be
    /// coplanar (within 1e-6 of the largest edge) and form a convex polygon
    /// (a triangle or a convex quadrilateral).
    pub corners_m: Vec<[f64; 3]>,
    /// Thickness, m (> 0): a node closer to the quad's plane than this, over
    /// the quad, has hit its face (Note eq. 21).
    pub thickness_m: f64,
    /// Friction coefficient μ between the tether and the quad's edges (>= 0;
    /// default [`DEFAULT_QUAD_FRICTION`], 0.3). It sets the capstan ratio e^(μθ) and the sliding limit.
    pub friction: f64,
    /// Coefficient of restitution RC of a node hitting the face (0..=1;
    /// default [`DEFAULT_QUAD_RESTITUTION`], 0.5), eq. 22.
    pub restitution: f64,
}

/// One edge `Edge(p) = E0 + Ê p`, `0 <= p <= L_E` (Note eq. 1, with the
/// direction normalised so that p is a distance in metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// Start corner E0, m.
    pub start_m: Vector3<f64>,
    /// Unit direction Ê from the start corner to the end corner.
    pub unit: Vector3<f64>,
    /// Length L_E, m.
    pub length_m: f64,
}

impl Edge {
    /// The point at distance `p_m` along the edge from its start, m.
    #[inline]
    pub fn point(&self, p_m: f64) -> Vector3<f64> {
        self.start_m + self.unit * p_m
    }

    /// The end corner `Edge(L_E)`, m.
    #[inline]
    pub fn end_m(&self) -> Vector3<f64> {
        self.point(self.length_m)
    }
}

/// The fewest corners of a panel (a triangle).
pub const MIN_CORNERS: usize = 3;

/// The most corners of a panel (a quadrilateral).
pub const MAX_CORNERS: usize = 4;

/// A validated panel: 3 or 4 coplanar corners of a convex polygon (the
/// name `Quad` is kept for the common case).
#[derive(Debug, Clone, PartialEq)]
pub struct Quad {
    /// Corners, m, in order around the panel (3 or 4).
    pub corners_m: Vec<Vector3<f64>>,
    /// The edges, as many as corners, edge i from corner i to corner i + 1
    /// (mod the corner count).
    pub edges: Vec<Edge>,
    /// Unit normal M̂, with the corners counter-clockwise about it.
    pub normal: Vector3<f64>,
    /// Plane offset d with `M̂ · Q = d` for every point Q of the quad, m.
    pub offset_m: f64,
    /// Thickness, m.
    pub thickness_m: f64,
    /// Friction coefficient μ of its edges.
    pub friction: f64,
    /// Coefficient of restitution RC of its face.
    pub restitution: f64,
}

impl Quad {
    /// Builds and checks a panel; the error says what is wrong with the
    /// corners (too few or many, degenerate, not coplanar, not convex).
    ///
    /// ```
    /// use tether_core::config::QuadConfig;
    /// use tether_core::contact::Quad;
    /// let q = Quad::new(&QuadConfig {
    ///     name: "panel".into(),
    ///     corners_m: vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
    ///     thickness_m: 0.05, friction: 0.3, restitution: 0.5,
    /// }).unwrap();
    /// assert_eq!(q.normal.z, 1.0);
    /// assert!(q.contains_projection(&nalgebra::Vector3::new(1.0, 0.5, 3.0)));
    /// // A triangle.
    /// let t = Quad::new(&QuadConfig {
    ///     name: "gusset".into(),
    ///     corners_m: vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
    ///     thickness_m: 0.05, friction: 0.3, restitution: 0.5,
    /// }).unwrap();
    /// assert_eq!((t.edges.len(), t.normal.z), (3, 1.0));
    /// assert!(t.contains_projection(&nalgebra::Vector3::new(0.5, 0.4, 3.0)));
    /// assert!(!t.contains_projection(&nalgebra::Vector3::new(1.5, 0.5, 3.0)));
    /// ```
    pub fn new(c: &QuadConfig) -> Result<Quad, String> {
        let k = c.corners_m.len();
        if !(MIN_CORNERS..=MAX_CORNERS).contains(&k) {
            return Err(format!(
                "{MIN_CORNERS} or {MAX_CORNERS} corners (a triangle or a quadrilateral; found {k})"
            ));
        }
        let corners_m: Vec<Vector3<f64>> = c.corners_m.iter().map(|&p| Vector3::from(p)).collect();
        let edges: Vec<Edge> = (0..k)
            .map(|i| {
                let a = corners_m[i];
                let b = corners_m[(i + 1) % k];
                let d = b - a;
                let l = d.norm();
                Edge {
                    start_m: a,
                    unit: if l > 0.0 { d / l } else { Vector3::zeros() },
                    length_m: l,
                }
            })
            .collect();
        let longest = edges.iter().map(|e| e.length_m).fold(0.0, f64::max);
        if edges
            .iter()
            .any(|e| e.length_m.is_nan() || e.length_m <= 1e-9 * longest.max(1e-300))
        {
            return Err(format!("{k} distinct corners (two corners coincide)"));
        }
        // Twice the area times the normal: the cross product of the
        // diagonals for a quadrilateral, of two edges for a triangle.
        let n = if k == 4 {
            (corners_m[2] - corners_m[0]).cross(&(corners_m[3] - corners_m[1]))
        } else {
            (corners_m[1] - corners_m[0]).cross(&(corners_m[2] - corners_m[0]))
        };
        let area = n.norm();
        if area.is_nan() || area <= 1e-12 * longest * longest {
            return Err("corners spanning a non-zero area".into());
        }
        let normal = n.normalize();
        for (i, c) in corners_m.iter().enumerate() {
            let off = normal.dot(&(c - corners_m[0]));
            if off.abs() > 1e-6 * longest {
                return Err(format!(
                    "{k} coplanar corners (corner {i} is {off:e} m off the plane of the others)"
                ));
            }
        }
        for i in 0..k {
            let turn = edges[i].unit.cross(&edges[(i + 1) % k].unit).dot(&normal);
            if turn <= 0.0 {
                return Err(format!(
                    "a convex {} with its corners in order around it (the turn at corner {} goes the wrong way)",
                    if k == 4 { "quadrilateral" } else { "triangle" },
                    (i + 1) % k
                ));
            }
        }
        Ok(Quad {
            offset_m: normal.dot(&corners_m[0]),
            corners_m,
            edges,
            normal,
            thickness_m: c.thickness_m,
            friction: c.friction,
            restitution: c.restitution,
        })
    }

    /// Signed distance of a point from the quad's plane along M̂, m
    /// (`M̂ · x − d`; eqs. 20–21 with the foot point P = x − M̂ D).
    #[inline]
    pub fn signed_distance_m(&self, x: &Vector3<f64>) -> f64 {
        self.normal.dot(x) - self.offset_m
    }

    /// Whether the segment `a → b` passes through the quad: its ends lie on
    /// opposite sides of the plane and it meets the plane on the quad, at
    /// least `inset_m` inside every edge.
    ///
    /// ```
    /// use tether_core::config::QuadConfig;
    /// use tether_core::contact::Quad;
    /// use nalgebra::Vector3;
    /// let q = Quad::new(&QuadConfig {
    ///     name: "panel".into(),
    ///     corners_m: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
    ///     thickness_m: 0.01,
    ///     friction: 0.3,
    ///     restitution: 0.5,
    /// }).unwrap();
    /// let v = |x: f64, y: f64, z: f64| Vector3::new(x, y, z);
    /// assert!(q.segment_passes_through(&v(0.5, 0.5, 1.0), &v(0.2, 0.7, -1.0), 0.0));
    /// assert!(!q.segment_passes_through(&v(0.5, 0.5, 1.0), &v(0.2, 0.7, -1.0), 0.4));
    /// assert!(!q.segment_passes_through(&v(1.5, 0.5, 1.0), &v(1.2, 0.5, -1.0), 0.0));
    /// assert!(!q.segment_passes_through(&v(0.5, 0.5, 1.0), &v(0.5, 0.5, 0.5), 0.0));
    /// ```
    pub fn segment_passes_through(&self, a: &Vector3<f64>, b: &Vector3<f64>, inset_m: f64) -> bool {
        self.segment_inset_m(a, b).is_some_and(|d| d >= inset_m)
    }

    /// Where the segment `a → b` meets the quad's plane, how far inside the
    /// quad that point is, m: its distance from the nearest edge's line,
    /// positive inside every edge, negative outside one. `None` unless the
    /// ends lie strictly on opposite sides of the plane.
    ///
    /// ```
    /// use tether_core::config::QuadConfig;
    /// use tether_core::contact::Quad;
    /// use nalgebra::Vector3;
    /// let q = Quad::new(&QuadConfig {
    ///     name: "panel".into(),
    ///     corners_m: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
    ///     thickness_m: 0.01,
    ///     friction: 0.3,
    ///     restitution: 0.5,
    /// }).unwrap();
    /// let v = |x: f64, y: f64, z: f64| Vector3::new(x, y, z);
    /// // Meets the plane at (0.3, 0.6): 0.3 m from the nearest edge (x = 0).
    /// let d = q.segment_inset_m(&v(0.3, 0.6, 1.0), &v(0.3, 0.6, -1.0)).unwrap();
    /// assert!((d - 0.3).abs() < 1e-12);
    /// // Meets it 0.2 m beyond the edge x = 1.
    /// let d = q.segment_inset_m(&v(1.2, 0.5, 1.0), &v(1.2, 0.5, -1.0)).unwrap();
    /// assert!((d + 0.2).abs() < 1e-12);
    /// assert_eq!(q.segment_inset_m(&v(0.5, 0.5, 1.0), &v(0.5, 0.5, 0.5)), None);
    /// ```
    pub fn segment_inset_m(&self, a: &Vector3<f64>, b: &Vector3<f64>) -> Option<f64> {
        let (da, db) = (self.signed_distance_m(a), self.signed_distance_m(b));
        // Strictly opposite sides (NaN is neither).
        if da * db >= 0.0 || (da * db).is_nan() {
            return None;
        }
        Some(self.inset_m(&(a + (b - a) * (da / (da - db)))))
    }

    /// How far inside the quad's outline the point's projection on the
    /// plane lies, m: its distance from the nearest edge's line, negative
    /// outside.
    pub fn inset_m(&self, x: &Vector3<f64>) -> f64 {
        self.edges
            .iter()
            .map(|e| e.unit.cross(&(x - e.start_m)).dot(&self.normal))
            .fold(f64::INFINITY, f64::min)
    }

    /// The edge whose line the point's projection is nearest inside (the
    /// one that sets [`Quad::inset_m`]).
    pub fn nearest_edge(&self, x: &Vector3<f64>) -> usize {
        let d = |i: usize| {
            let e = &self.edges[i];
            e.unit.cross(&(x - e.start_m)).dot(&self.normal)
        };
        (1..self.edges.len()).fold(0, |best, i| if d(i) < d(best) { i } else { best })
    }

    /// How far inside the quad's slab the point is, m: the smaller of its
    /// inset in the outline and its depth below the face
    /// (`thickness − |distance from the plane|`). Positive inside the
    /// plate's material, which no node may enter: it strikes the face, or
    /// the rim along an edge.
    pub fn slab_depth_m(&self, x: &Vector3<f64>) -> f64 {
        self.inset_m(x)
            .min(self.thickness_m - self.signed_distance_m(x).abs())
    }

    /// The free-side sign of a line wrapped on one of this quad's edges
    /// whose chord (the straight line past the contact point) runs `a → b`:
    /// the sign `σ` with `σ · side(edge, a, b)` positive when the chord
    /// meets the plane outside the edge (the line is clear of it) and
    /// negative when it meets it on the quad's side (the line wraps the
    /// edge). It is the sign of `M̂ · (b − a)`, whichever the edge: with the
    /// corners counter-clockwise about M̂, `M̂ × Ê` points into the quad, and
    /// `side(edge, a, b) = L_E s M̂ · (a − b)` where `s` is how far inside the
    /// edge's line the chord meets the plane. So it follows from the
    /// geometry alone: the end of a wrapped line on the lead side stays on
    /// its side of the plane. 0 when the chord is (within `1e-9` of its
    /// length) parallel to the plane: the sign is then undecided.
    ///
    /// ```
    /// use tether_core::config::QuadConfig;
    /// use tether_core::contact::{side, Quad};
    /// use nalgebra::Vector3;
    /// let q = Quad::new(&QuadConfig {
    ///     name: "panel".into(),
    ///     corners_m: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
    ///     thickness_m: 0.01,
    ///     friction: 0.3,
    ///     restitution: 0.5,
    /// }).unwrap();
    /// let v = |x: f64, y: f64, z: f64| Vector3::new(x, y, z);
    /// let edge = &q.edges[1]; // x = 1, along +y
    /// // Wrapped: the chord meets the plane at x = 0.9, on the quad.
    /// let (a, b) = (v(0.8, 0.5, 1.0), v(1.0, 0.5, -1.0));
    /// assert!(q.free_side(&a, &b) * side(edge, &a, &b) < 0.0);
    /// // Clear: it meets the plane at x = 1.1, beyond the edge.
    /// let (a, b) = (v(1.2, 0.5, 1.0), v(1.0, 0.5, -1.0));
    /// assert!(q.free_side(&a, &b) * side(edge, &a, &b) > 0.0);
    /// // The same holds with the chord run the other way.
    /// assert!(q.free_side(&b, &a) * side(edge, &b, &a) > 0.0);
    /// ```
    pub fn free_side(&self, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
        let d = self.normal.dot(&(b - a));
        if d.abs() > 1e-9 * (b - a).norm() {
            d.signum()
        } else {
            0.0
        }
    }

    /// Whether the point's projection on the plane lies on the quad (its
    /// edges included).
    pub fn contains_projection(&self, x: &Vector3<f64>) -> bool {
        self.inset_m(x) >= 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::side;

    /// A skewed convex quad in a tilted plane.
    fn tilted() -> Quad {
        let (u, v) = (
            Vector3::new(1.0, 0.2, 0.3).normalize(),
            Vector3::new(-0.1, 1.0, 0.4),
        );
        let v = (v - u * u.dot(&v)).normalize();
        let o = Vector3::new(0.5, -1.0, 2.0);
        let p = |a: f64, b: f64| o + u * a + v * b;
        let c = [p(0.0, 0.0), p(3.0, 0.2), p(2.6, 2.1), p(0.3, 1.7)];
        Quad::new(&QuadConfig {
            name: "tilted".into(),
            corners_m: c.iter().map(|x| [x.x, x.y, x.z]).collect(),
            thickness_m: 0.05,
            friction: 0.3,
            restitution: 0.5,
        })
        .unwrap()
    }

    /// Deterministic pseudo-random numbers in [−1, 1).
    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    #[test]
    fn free_side_matches_where_the_chord_meets_the_plane() {
        // Dir = L_E s M̂·(a − b), s the crossing point's distance inside the
        // edge's line; so free_side · Dir > 0 exactly when s < 0 (clear).
        let q = tilted();
        let mut st = 7u64;
        let centre = q.corners_m.iter().sum::<Vector3<f64>>() / 4.0;
        for _ in 0..2000 {
            let r = |st: &mut u64| Vector3::new(lcg(st), lcg(st), lcg(st)) * 4.0;
            let (a, b) = (centre + r(&mut st), centre + r(&mut st));
            let (da, db) = (q.signed_distance_m(&a), q.signed_distance_m(&b));
            if da * db >= 0.0 {
                continue;
            }
            let x = a + (b - a) * (da / (da - db));
            for e in &q.edges {
                let s = q.normal.cross(&e.unit).dot(&(x - e.start_m));
                let dir = side(e, &a, &b);
                let want = e.length_m * s * q.normal.dot(&(a - b));
                assert!(
                    (dir - want).abs() <= 1e-9 * (1.0 + want.abs()),
                    "Dir {dir}, L s M·(a − b) = {want}"
                );
                if s.abs() > 1e-9 {
                    assert_eq!(
                        q.free_side(&a, &b) * dir > 0.0,
                        s < 0.0,
                        "s = {s}: free side {} Dir {dir}",
                        q.free_side(&a, &b)
                    );
                }
            }
        }
    }

    #[test]
    fn a_triangle_has_three_edges_and_the_same_tests() {
        // The triangle of corners 0, 1, 2 of the tilted quad: the same
        // plane and normal, its third edge the quad's diagonal 2 → 0.
        let q = tilted();
        let c: Vec<[f64; 3]> = q.corners_m[..3].iter().map(|x| [x.x, x.y, x.z]).collect();
        let t = Quad::new(&QuadConfig {
            name: "triangle".into(),
            corners_m: c,
            thickness_m: 0.05,
            friction: 0.3,
            restitution: 0.5,
        })
        .unwrap();
        assert_eq!(t.edges.len(), 3);
        assert!((t.normal - q.normal).norm() < 1e-12);
        assert!((t.offset_m - q.offset_m).abs() < 1e-12);
        assert!((t.edges[2].end_m() - q.corners_m[0]).norm() < 1e-12);
        // The inset is the distance inside the nearest of the quad's edges
        // 0 and 1 and of the diagonal 0 → 2 (positive on corner 1's side);
        // on the triangle exactly when on the quad and on that side.
        let mut st = 11u64;
        let centre = q.corners_m.iter().sum::<Vector3<f64>>() / 4.0;
        let diag = q.corners_m[2] - q.corners_m[0];
        let inside = |i: usize, x: &Vector3<f64>| {
            let e = &q.edges[i];
            e.unit.cross(&(x - e.start_m)).dot(&q.normal)
        };
        for _ in 0..2000 {
            let x = centre + Vector3::new(lcg(&mut st), lcg(&mut st), lcg(&mut st)) * 3.0;
            let left = -diag.cross(&(x - q.corners_m[0])).dot(&q.normal) / diag.norm();
            let want = inside(0, &x).min(inside(1, &x)).min(left);
            assert!(
                (t.inset_m(&x) - want).abs() < 1e-12,
                "{} vs {want}",
                t.inset_m(&x)
            );
            assert_eq!(
                t.contains_projection(&x),
                q.contains_projection(&x) && left >= 0.0
            );
        }
        // Too few or too many corners, and three on a line.
        let bad = |c: Vec<[f64; 3]>| {
            Quad::new(&QuadConfig {
                name: String::new(),
                corners_m: c,
                thickness_m: 0.05,
                friction: 0.3,
                restitution: 0.5,
            })
            .unwrap_err()
        };
        assert!(bad(vec![[0.0; 3], [1.0, 0.0, 0.0]]).contains("3 or 4 corners"));
        assert!(bad(vec![[0.0; 3]; 5]).contains("found 5"));
        let e = bad(vec![[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]);
        assert!(e.contains("non-zero area"), "{e}");
    }

    #[test]
    fn slab_depth_is_positive_only_inside_the_plate() {
        let q = tilted();
        let n = q.normal;
        let e = &q.edges[1];
        let inward = n.cross(&e.unit);
        let mid = e.point(0.5 * e.length_m);
        // Inside the outline by 0.2 m, within the thickness: inside.
        let x = mid + inward * 0.2 + n * 0.01;
        assert!((q.slab_depth_m(&x) - 0.04).abs() < 1e-12);
        assert_eq!(q.nearest_edge(&x), 1);
        // Beside the rim, within the thickness: outside by 1 cm.
        let x = mid - inward * 0.01 - n * 0.02;
        assert!((q.slab_depth_m(&x) + 0.01).abs() < 1e-12);
        assert!((q.inset_m(&x) + 0.01).abs() < 1e-12);
        // Over the face, beyond the thickness: outside.
        let x = mid + inward * 0.2 + n * 0.08;
        assert!((q.slab_depth_m(&x) + 0.03).abs() < 1e-12);
    }
}
