//! Linear stability of DOPRI5 and the highest damped mode of the bead chain:
//! the two halves of the explicit stability bound of `step_counts`.
//!
//! # DOPRI5's stability function
//! An explicit Runge–Kutta method applied to `y' = λ y` gives
//! `y_{n+1} = R(hλ) y_n` with the polynomial
//! `R(z) = 1 + Σ_j z^j bᵀ A^{j−1} 1` (Hairer & Wanner, *Solving ODEs II*,
//! §IV.2). For DOPRI5's 5th-order weights (the ones that advance the
//! solution) this is
//! `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 + z⁵/120 + z⁶/600`; the engine
//! computes it exactly from the published tableau
//! (`tether_core::integrator::tableau::DOPRI5.stability_polynomial()`,
//! checked against these values by `tests/val_tableau.rs`). The step is
//! stable for a mode λ when `|R(hλ)| <= 1`. Along a ray `z = r e^{iθ}` the
//! *stability radius* `r(θ)` ([`radius_at`]) is the first r > 0 at which
//! `|R| = 1`; on the negative real axis r(π) ≈ 3.307, along the ray of
//! a mode with damping ratio 0.6 (θ = π − acos 0.6 ≈ 126.9°) r ≈ 3.365, and
//! it collapses towards the imaginary axis (r(90°) ≈ 1).
//!
//! # The chain's highest mode
//! The axial (along-the-line) vibration of a taut chain is the stiffest
//! motion of the system: masses `m_i` on a line joined by springs `k_e` and
//! dashpots `c_e` (the Voigt elements), `M x'' + C x' + K x = 0` with `K`
//! and `C` tridiagonal. Its eigenvalues solve the quadratic eigenproblem
//! `Q(λ) φ = (λ² M + λ C + K) φ = 0`. [`AxialChain::highest_mode`] finds the
//! one of largest modulus: the highest undamped eigenvalue of
//! `M^{-1/2} K M^{-1/2}` by Sturm bisection, its mode by inverse
//! iteration, then the damped eigenvalue by the nonlinear Rayleigh
//! functional iteration (Lancaster): `x ← Q(λ)^{-1} Q'(λ) x`, λ the root
//! of `xᵀ Q(λ) x = 0` nearest the last one. All O(n) per iteration.
//! [`AxialChain::dense_eigenvalues`] is the O(n³) check (the companion
//! matrix's eigenvalues by nalgebra's Schur decomposition).
//!
//! The axial model is exact for a straight taut line; for a curved line
//! the elastic part of its highest eigenvalue is an upper bound (the
//! Rayleigh quotient of `Σ k (u_e·Δx)²` never exceeds that of `Σ k |Δx|²`),
//! and the geometric stiffness `T/d` (at most ≈ 3 % of `k` at the nominal
//! snatch peak) and the drag's damping (≈ 1.5 % of `c`) are left out.

use nalgebra::{Complex, DMatrix};
use tether_core::integrator::tableau::StabilityPolynomial;

type C64 = Complex<f64>;

/// Stability radius of `p` along the ray at angle `theta` (rad) from the
/// positive real axis, `theta` in [π/2, π]
/// ([`StabilityPolynomial::radius_along`] the unit direction `e^{iθ}`).
pub fn radius_at(p: &StabilityPolynomial, theta: f64) -> f64 {
    p.radius_along(C64::new(theta.cos(), theta.sin()))
}

/// The axial vibration model of a chain: node masses (∞ for a node that
/// cannot move: a body or bead on the ground), and the stiffness and
/// damping of the element between node i and node i + 1 (0 for a slack
/// element).
#[derive(Debug, Clone, Default)]
pub struct AxialChain {
    /// Node masses, kg.
    pub mass: Vec<f64>,
    /// Element stiffness, N/m (`mass.len() − 1` of them).
    pub k: Vec<f64>,
    /// Element damping, N·s/m.
    pub c: Vec<f64>,
}

/// Free nodes only: diagonal and off-diagonal of M, K, C (tridiagonal).
struct Tri {
    m: Vec<f64>,
    kd: Vec<f64>,
    ko: Vec<f64>,
    cd: Vec<f64>,
    co: Vec<f64>,
}

impl AxialChain {
    fn tri(&self) -> Tri {
        let n = self.mass.len();
        let mut t = Tri {
            m: vec![],
            kd: vec![],
            ko: vec![],
            cd: vec![],
            co: vec![],
        };
        let mut last_free: Option<usize> = None;
        for i in 0..n {
            if !self.mass[i].is_finite() {
                continue;
            }
            let (kl, cl) = if i > 0 {
                (self.k[i - 1], self.c[i - 1])
            } else {
                (0.0, 0.0)
            };
            let (kr, cr) = if i + 1 < n {
                (self.k[i], self.c[i])
            } else {
                (0.0, 0.0)
            };
            if !t.m.is_empty() {
                // Coupled to the previous free node only through element i-1.
                let adjacent = last_free == Some(i - 1);
                t.ko.push(if adjacent { -kl } else { 0.0 });
                t.co.push(if adjacent { -cl } else { 0.0 });
            }
            t.m.push(self.mass[i]);
            t.kd.push(kl + kr);
            t.cd.push(cl + cr);
            last_free = Some(i);
        }
        t
    }

    /// The damped eigenvalue of largest modulus (upper half-plane), 1/s.
    pub fn highest_mode(&self) -> C64 {
        let t = self.tri();
        let n = t.m.len();
        if n == 0 {
            return C64::new(0.0, 0.0);
        }
        // Undamped: S = M^-1/2 K M^-1/2, largest eigenvalue by bisection.
        let a: Vec<f64> = (0..n).map(|i| t.kd[i] / t.m[i]).collect();
        let b: Vec<f64> = (0..n - 1)
            .map(|i| t.ko[i] / (t.m[i] * t.m[i + 1]).sqrt())
            .collect();
        let below = |x: f64| -> usize {
            // Number of eigenvalues of S below x (Sturm sequence).
            let mut count = 0;
            let mut q = 1.0;
            for i in 0..n {
                let bb = if i > 0 { b[i - 1] * b[i - 1] } else { 0.0 };
                q = a[i] - x - if i > 0 { bb / q } else { 0.0 };
                if q == 0.0 {
                    q = -1e-300;
                }
                if q < 0.0 {
                    count += 1;
                }
            }
            count
        };
        let mut hi = (0..n)
            .map(|i| {
                a[i] + if i > 0 { b[i - 1].abs() } else { 0.0 }
                    + if i + 1 < n { b[i].abs() } else { 0.0 }
            })
            .fold(0.0, f64::max)
            * 1.000001;
        let mut lo = 0.0;
        if hi <= 0.0 {
            return C64::new(0.0, 0.0);
        }
        while hi - lo > 1e-14 * hi {
            let mid = 0.5 * (lo + hi);
            if below(mid) == n {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let w2 = hi;
        // Mode by inverse iteration on S − σ I (σ just above the top).
        let sigma = w2 * (1.0 + 1e-10);
        let mut x = vec![1.0; n];
        for _ in 0..4 {
            x = solve_tri_real(&b, &a.iter().map(|ai| ai - sigma).collect::<Vec<_>>(), &x);
            let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            x.iter_mut().for_each(|v| *v /= norm);
        }
        let phi: Vec<f64> = x.iter().zip(&t.m).map(|(v, m)| v / m.sqrt()).collect();
        // Damped: nonlinear Rayleigh functional iteration.
        let mut xc: Vec<C64> = phi.iter().map(|&v| C64::new(v, 0.0)).collect();
        // Start from the undamped frequency with moderate damping: picks the
        // upper half-plane root (or, overdamped, the larger one).
        let w = w2.sqrt();
        let mut lam = rayleigh_root(&t, &xc, C64::new(-0.5 * w, w));
        for _ in 0..30 {
            let q_diag: Vec<C64> = (0..n)
                .map(|i| lam * lam * t.m[i] + lam * t.cd[i] + t.kd[i])
                .collect();
            let q_off: Vec<C64> = (0..n - 1).map(|i| lam * t.co[i] + t.ko[i]).collect();
            let rhs: Vec<C64> = (0..n)
                .map(|i| {
                    let mut v = (lam * 2.0 * t.m[i] + t.cd[i]) * xc[i];
                    if i > 0 {
                        v += xc[i - 1] * t.co[i - 1];
                    }
                    if i + 1 < n {
                        v += xc[i + 1] * t.co[i];
                    }
                    v
                })
                .collect();
            let y = solve_tri_complex(&q_off, &q_diag, &rhs);
            let norm = y.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
            if !(norm.is_finite() && norm > 0.0) {
                break;
            }
            xc = y.iter().map(|v| v / norm).collect();
            let next = rayleigh_root(&t, &xc, lam);
            let done = (next - lam).norm() <= 1e-13 * next.norm();
            lam = next;
            if done {
                break;
            }
        }
        if lam.im < 0.0 {
            lam.conj()
        } else {
            lam
        }
    }

    /// Every eigenvalue of the first-order form `[0 I; −M⁻¹K −M⁻¹C]`
    /// (dense, O(n³): for checks).
    pub fn dense_eigenvalues(&self) -> Vec<C64> {
        let t = self.tri();
        let n = t.m.len();
        let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            a[(n + i, i)] = -t.kd[i] / t.m[i];
            a[(n + i, n + i)] = -t.cd[i] / t.m[i];
            if i > 0 {
                a[(n + i, i - 1)] = -t.ko[i - 1] / t.m[i];
                a[(n + i, n + i - 1)] = -t.co[i - 1] / t.m[i];
            }
            if i + 1 < n {
                a[(n + i, i + 1)] = -t.ko[i] / t.m[i];
                a[(n + i, n + i + 1)] = -t.co[i] / t.m[i];
            }
        }
        a.complex_eigenvalues().iter().copied().collect()
    }
}

/// The root of `xᵀ Q(λ) x = (xᵀMx) λ² + (xᵀCx) λ + xᵀKx = 0` nearest `near`.
fn rayleigh_root(t: &Tri, x: &[C64], near: C64) -> C64 {
    let n = x.len();
    let (mut qa, mut qb, mut qc) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0), C64::new(0.0, 0.0));
    for i in 0..n {
        let xx = x[i] * x[i];
        qa += xx * t.m[i];
        qb += xx * t.cd[i];
        qc += xx * t.kd[i];
        if i + 1 < n {
            let xy = x[i] * x[i + 1] * 2.0;
            qb += xy * t.co[i];
            qc += xy * t.ko[i];
        }
    }
    let disc = (qb * qb - qa * qc * 4.0).sqrt();
    let r1 = (-qb + disc) / (qa * 2.0);
    let r2 = (-qb - disc) / (qa * 2.0);
    if (r1 - near).norm() <= (r2 - near).norm() {
        r1
    } else {
        r2
    }
}

/// Solves the symmetric tridiagonal system (off-diagonal `off`, diagonal
/// `diag`) by Gaussian elimination without pivoting (Thomas).
fn solve_tri_real(off: &[f64], diag: &[f64], rhs: &[f64]) -> Vec<f64> {
    let n = diag.len();
    let mut d = diag.to_vec();
    let mut r = rhs.to_vec();
    for i in 1..n {
        let piv = if d[i - 1] == 0.0 { 1e-300 } else { d[i - 1] };
        let f = off[i - 1] / piv;
        d[i] -= f * off[i - 1];
        r[i] -= f * r[i - 1];
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let piv = if d[i] == 0.0 { 1e-300 } else { d[i] };
        let up = if i + 1 < n { off[i] * x[i + 1] } else { 0.0 };
        x[i] = (r[i] - up) / piv;
    }
    x
}

/// The complex symmetric tridiagonal analogue of [`solve_tri_real`].
fn solve_tri_complex(off: &[C64], diag: &[C64], rhs: &[C64]) -> Vec<C64> {
    let n = diag.len();
    let tiny = C64::new(1e-300, 0.0);
    let mut d = diag.to_vec();
    let mut r = rhs.to_vec();
    for i in 1..n {
        let piv = if d[i - 1].norm() == 0.0 {
            tiny
        } else {
            d[i - 1]
        };
        let f = off[i - 1] / piv;
        d[i] -= f * off[i - 1];
        let ri = r[i - 1];
        r[i] -= f * ri;
    }
    let mut x = vec![C64::new(0.0, 0.0); n];
    for i in (0..n).rev() {
        let piv = if d[i].norm() == 0.0 { tiny } else { d[i] };
        let up = if i + 1 < n {
            off[i] * x[i + 1]
        } else {
            C64::new(0.0, 0.0)
        };
        x[i] = (r[i] - up) / piv;
    }
    x
}
