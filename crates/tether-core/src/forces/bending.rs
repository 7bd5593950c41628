//! Bending stiffness EI (`tether.bending_stiffness`): a rotational spring
//! at every node between its two elements, and optionally at a fixed end
//! against a given tangent (a clamped end).
//!
//! At node i between element a (from node i − 1, unit vector `t_a`,
//! length `d_a`) and element b (to node i + 1, `t_b`, `d_b`), with rest
//! lengths `l_a`, `l_b` and `l̄ = (l_a + l_b)/2`, the bending energy is
//!
//! ```text
//! E_i = (EI / l̄) (1 − t_a·t_b)          ≈ ½ EI κ² l̄ for small angles,  κ = θ / l̄
//! ```
//!
//! (θ the angle between the elements; `2 (1 − cos θ) ≈ θ²`): the discrete
//! curvature of MoorDyn v2 (the turning angle over the mean segment length),
//! as a potential. Its forces `−∂E/∂x`, with `P_a = I − t_a t_aᵀ`:
//!
//! ```text
//! F_{i+1} =  (EI/l̄) P_b t_a / d_b,   F_{i−1} = −(EI/l̄) P_a t_b / d_a,   F_i = −F_{i+1} − F_{i−1}
//! ```
//!
//! — conservative, with no net force or moment on the line. A **clamped end**
//! (a fixed end with a tangent `c`, unit, pointing from the end into the
//! line) adds a hinge between `c` and the end element, with `l̄` half the
//! end element's rest length: the part inside the line of the end node's
//! cell (mirror the line about the clamp: the hinge there turns by twice
//! the angle to `c` over a cell of the end element's length, and half of
//! that energy is the line's).
//!
//! The forces couple each node to its second neighbours, which the stiff
//! integrator's block-tridiagonal `W` cannot hold: the Rosenbrock-W method
//! treats bending explicitly (the W-method keeps its order with any `W`),
//! and the spectral-radius bound reported to the automatic switching
//! includes bending's ([`Bending::spectral_radius_bound`]) so that "auto"
//! keeps DOPRI5 within its stability limit.

use nalgebra::Vector3;

use super::ForceModel;

/// The bending model of the line.
#[derive(Debug, Clone, PartialEq)]
pub struct Bending {
    /// Bending stiffness EI, N·m² (> 0).
    pub stiffness_n_m2: f64,
    /// Clamp tangents (unit, from the end into the line) at the lead
    /// (node 0) and the follower (node n); `None` = a free hinge (no moment).
    pub clamp: [Option<[f64; 3]>; 2],
}

impl ForceModel for Bending {
    fn name(&self) -> &'static str {
        "bending"
    }
}

#[inline(always)]
fn unit_and_length(a: &[f64], b: &[f64]) -> ([f64; 3], f64) {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    if len > 0.0 {
        ([d[0] / len, d[1] / len, d[2] / len], len)
    } else {
        ([0.0; 3], 0.0)
    }
}

/// `P_b t_a / d_b = (t_a − (t_a·t_b) t_b) / d_b`.
#[inline(always)]
fn normal_part(ta: &[f64; 3], tb: &[f64; 3], db: f64) -> [f64; 3] {
    if db <= 0.0 {
        return [0.0; 3];
    }
    let c = ta[0] * tb[0] + ta[1] * tb[1] + ta[2] * tb[2];
    std::array::from_fn(|j| (ta[j] - c * tb[j]) / db)
}

impl Bending {
    /// Adds the bending forces, N, on the nodes of a chain of `rest_m.len()`
    /// elements (rest lengths, m) at the positions in the state `y` (node i
    /// at `y[6 i..6 i + 3]`, m) to `force` (one entry per node).
    pub fn add_forces(&self, y: &[f64], rest_m: &[f64], force: &mut [Vector3<f64>]) {
        let n = rest_m.len();
        let ei = self.stiffness_n_m2;
        let x = |i: usize| &y[6 * i..6 * i + 3];
        let mut add = |i: usize, f: [f64; 3], s: f64| {
            for j in 0..3 {
                force[i][j] += s * f[j];
            }
        };
        let (mut ta, mut da) = unit_and_length(x(0), x(1));
        if let Some(c) = self.clamp[0] {
            // Hinge at node 0 between the clamp and element 0.
            let s = ei / (0.5 * rest_m[0]);
            let f1 = normal_part(&c, &ta, da);
            add(1, f1, s);
            add(0, f1, -s);
        }
        for i in 1..n {
            let (tb, db) = unit_and_length(x(i), x(i + 1));
            let s = ei / (0.5 * (rest_m[i - 1] + rest_m[i]));
            let f_next = normal_part(&ta, &tb, db);
            let f_prev = normal_part(&tb, &ta, da);
            add(i + 1, f_next, s);
            add(i - 1, f_prev, -s);
            add(i, f_next, -s);
            add(i, f_prev, s);
            (ta, da) = (tb, db);
        }
        if let Some(c) = self.clamp[1] {
            // Hinge at node n between element n − 1 and the clamp (the
            // line leaves the follower along c, so arrives along −c).
            let s = ei / (0.5 * rest_m[n - 1]);
            let tb = [-c[0], -c[1], -c[2]];
            let f_prev = normal_part(&tb, &ta, da);
            add(n - 1, f_prev, -s);
            add(n, f_prev, s);
        }
    }

    /// A bound of the bending part of the chain's spectral radius, 1/s:
    /// `4 √(EI / (m l³))` with the smallest node mass `m` (kg) and the
    /// shortest element `l` (m): the highest mode of a discrete beam of
    /// hinge springs EI/l and point masses m at spacing l has
    /// `ω² = 16 EI / (m l³)`; the mean length `l̄` of the shorter end
    /// elements is bounded below by `l`.
    pub fn spectral_radius_bound(&self, min_mass_kg: f64, min_rest_m: f64) -> f64 {
        4.0 * (self.stiffness_n_m2 / (min_mass_kg * min_rest_m.powi(3))).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn energy(b: &Bending, y: &[f64], rest: &[f64]) -> f64 {
        let n = rest.len();
        let x = |i: usize| &y[6 * i..6 * i + 3];
        let mut e = 0.0;
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        for i in 1..n {
            let ta = unit_and_length(x(i - 1), x(i)).0;
            let tb = unit_and_length(x(i), x(i + 1)).0;
            e += b.stiffness_n_m2 / (0.5 * (rest[i - 1] + rest[i])) * (1.0 - dot(ta, tb));
        }
        if let Some(c) = b.clamp[0] {
            e += b.stiffness_n_m2 / (0.5 * rest[0]) * (1.0 - dot(c, unit_and_length(x(0), x(1)).0));
        }
        if let Some(c) = b.clamp[1] {
            let t = unit_and_length(x(n - 1), x(n)).0;
            e += b.stiffness_n_m2 / (0.5 * rest[n - 1]) * (1.0 + dot(c, t));
        }
        e
    }

    /// The forces are minus the gradient of the energy written out above
    /// (central differences), with both ends clamped; they sum to zero
    /// without clamps.
    #[test]
    fn val_forces_are_the_energy_gradient() {
        let rest = [0.5, 1.0, 1.0, 0.5];
        let pts = [
            [0.0, 0.0, 0.0],
            [0.5, 0.1, -0.05],
            [1.4, 0.3, 0.1],
            [2.3, 0.2, 0.4],
            [2.9, -0.1, 0.5],
        ];
        let mut y = vec![0.0; 30];
        for (i, p) in pts.iter().enumerate() {
            y[6 * i..6 * i + 3].copy_from_slice(p);
        }
        let c0 = [0.8, 0.6, 0.0];
        let c1 = [-0.6, 0.0, -0.8];
        for clamp in [[None, None], [Some(c0), Some(c1)]] {
            let b = Bending {
                stiffness_n_m2: 3.0,
                clamp,
            };
            let mut f = vec![Vector3::zeros(); 5];
            b.add_forces(&y, &rest, &mut f);
            let h = 1e-6;
            for i in 0..5 {
                for j in 0..3 {
                    let (mut yp, mut ym) = (y.clone(), y.clone());
                    yp[6 * i + j] += h;
                    ym[6 * i + j] -= h;
                    let g = -(energy(&b, &yp, &rest) - energy(&b, &ym, &rest)) / (2.0 * h);
                    assert!(
                        (f[i][j] - g).abs() < 1e-6 * (1.0 + g.abs()),
                        "{clamp:?}: F[{i}][{j}] = {}, −∂E/∂x = {g}",
                        f[i][j]
                    );
                }
            }
            if clamp[0].is_none() {
                let total: Vector3<f64> = f.iter().sum();
                assert!(total.norm() < 1e-12, "{total}");
            }
        }
    }
}
