//! Linear stability of DOPRI5 and the highest damped mode of the bead chain:
//! the two halves of the explicit stability bound, and from them an
//! estimate of the number of steps a run takes ([`estimate_steps`], what
//! `tether check` prints and `tether converge` warns with). The benchmark
//! `step_counts` integrates the same bound over a run's actual states.
//!
//! # DOPRI5's stability function
//! An explicit Runge–Kutta method applied to `y' = λ y` gives
//! `y_{n+1} = R(hλ) y_n` with the polynomial
//! `R(z) = 1 + Σ_j z^j bᵀ A^{j−1} 1` (Hairer & Wanner, *Solving ODEs II*,
//! §IV.2). For DOPRI5's 5th-order weights (the ones that advance the
//! solution) this is
//! `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 + z⁵/120 + z⁶/600`; the engine
//! computes it exactly from the published tableau
//! ([`crate::integrator::tableau::DOPRI5`]`.stability_polynomial()`,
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

use nalgebra::{Complex, DMatrix, Vector3};

use crate::config::{Damping, Deployment, EndMotion, SystemConfig};
use crate::deployment::initial_direction;
use crate::error::ConfigError;
use crate::integrator::tableau::{StabilityPolynomial, DOPRI5};
use crate::integrator::OdeSystem;
use crate::model::{Method, Params, ALL_OUT_LINE_FLOOR_FRACTION};
use crate::reference::FreeBody;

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

/// The estimated cost of a run under DOPRI5: its linear stability bound
/// integrated over a model of the run ([`estimate_steps`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StepEstimate {
    /// Estimated accepted steps, `∫ |λ(t)| / r(θ(t)) dt` over the run.
    pub steps: f64,
    /// Modulus of the chain's stiffest eigenvalue λ at full deployment
    /// (pop-out: with the exit element at its shortest), rad/s.
    pub full_lambda_rad_s: f64,
    /// Damping ratio of that mode, `−Re λ / |λ|`.
    pub full_damping_ratio: f64,
    /// DOPRI5's stability radius r(θ) along that eigenvalue's direction.
    pub full_stability_radius: f64,
    /// Steps per second the stability region demands there, `|λ| / r`, 1/s.
    pub full_rate_per_s: f64,
    /// All-out: |λ| at the start (line out s0, at least the model's floor
    /// [`ALL_OUT_LINE_FLOOR_FRACTION`] × L), rad/s.
    pub start_lambda_rad_s: Option<f64>,
    /// All-out: when the two bodies, flying free from separation, are a
    /// tether length apart (the modelled end of the stiff start), s;
    /// `None` if not within the run.
    pub line_out_time_s: Option<f64>,
}

/// Steps per second DOPRI5's stability region demands for a mode `lambda`
/// (1/s): `|λ| / r(arg λ)`.
fn rate_of(stab: &StabilityPolynomial, lambda: C64) -> f64 {
    if lambda.norm() == 0.0 {
        0.0
    } else {
        lambda.norm() / radius_at(stab, lambda.arg().abs())
    }
}

/// The axial chain of a run's line with `line_out_m` out, every element
/// taut and every node free: for all-out, element lengths and bead masses
/// scale with the line out (at least the model's floor) and the line still
/// on the reel rides with the lead; for pop-out, the whole line out with
/// the exit element (next to the lead) at its shortest; else the whole
/// line. Bodies that do not move freely (fixed, prescribed) are infinitely
/// heavy.
pub fn axial_chain_at(p: &Params, line_out_m: f64) -> AxialChain {
    let c = &p.config;
    let n = p.chain.elements;
    let l = c.tether.length_m;
    let ea = c.tether.axial_stiffness_n;
    let all_out = p.method == Method::AllOut;
    let s = line_out_m.clamp(ALL_OUT_LINE_FLOOR_FRACTION * l, l);
    let scale = if all_out { s / l } else { 1.0 };
    let bead_mass = p.chain.bead_mass_kg * scale;
    let body = |m: f64, motion: &EndMotion| {
        if matches!(motion, EndMotion::Free) {
            m
        } else {
            f64::INFINITY
        }
    };
    let on_reel = if all_out {
        c.tether.linear_density_kg_m * (l - s)
    } else {
        0.0
    };
    let mut ch = AxialChain::default();
    ch.mass.push(body(c.lead.mass_kg + on_reel, &c.lead.motion));
    ch.mass.extend(std::iter::repeat_n(bead_mass, n - 1));
    ch.mass.push(body(c.follower.mass_kg, &c.follower.motion));
    for e in 0..n {
        let len = if p.method == Method::PopOut && e == 0 {
            p.exit_min_length_m
        } else {
            p.chain.rest_length_m[e] * scale
        };
        let k = ea / len;
        ch.k.push(k);
        ch.c.push(match c.tether.damping {
            Damping::Ratio { ratio } => 2.0 * ratio * (k * bead_mass).sqrt(),
            Damping::Viscous { coefficient_n_s } => coefficient_n_s / len,
        });
    }
    ch
}

/// Distance between the lead and the follower flying free (no tether: each
/// under the field and its own drag, stopped by the ground) from the
/// separation time, sampled on `k + 1` equally spaced times up to the end
/// time; the follower starts `s0` along the line's initial direction.
fn free_separation(p: &Params, s0: f64, k: usize) -> Vec<f64> {
    let c = &p.config;
    let t0 = c.initial.separation_time_s.min(c.solver.end_time_s);
    let dt = (c.solver.end_time_s - t0) / k as f64;
    let mut lead = FreeBody {
        env: &p.env,
        drag: &p.lead_drag,
        area_m2: c.lead.reference_area_m2,
        mass_kg: c.lead.mass_kg,
        ground: c.environment.ground,
    };
    let mut follower = FreeBody {
        env: &p.env,
        drag: &p.follower_drag,
        area_m2: c.follower.reference_area_m2,
        mass_kg: c.follower.mass_kg,
        ground: c.environment.ground,
    };
    let p0 = Vector3::from(c.initial.lead_position_m);
    let v0 = Vector3::from(c.initial.lead_velocity_m_s);
    let vf = c.initial.follower_velocity_m_s.map_or(v0, Vector3::from);
    let pf = p0 + s0 * initial_direction(p);
    let state = |q: Vector3<f64>, v: Vector3<f64>| [q.x, q.y, q.z, v.x, v.y, v.z];
    let mut yl = state(p0, v0);
    let mut yf = state(pf, vf);
    // One classical Runge–Kutta step; a body that does not move freely
    // keeps its velocity, one on the ground stays there.
    let step = |b: &mut FreeBody<'_>, motion: &EndMotion, y: &mut [f64; 6], t: f64| {
        let landed = b.ground && y[2] <= 0.0;
        match motion {
            _ if landed => return,
            EndMotion::Fixed => return,
            EndMotion::PrescribedVelocity { velocity_m_s } => {
                for i in 0..3 {
                    y[i] += dt * velocity_m_s[i];
                }
                return;
            }
            EndMotion::Path { path } => {
                let (v, _) = path.velocity_acceleration(t + 0.5 * dt);
                for i in 0..3 {
                    y[i] += dt * v[i];
                }
                return;
            }
            EndMotion::Free => {}
        }
        let mut k1 = [0.0; 6];
        let (mut k2, mut k3, mut k4) = ([0.0; 6], [0.0; 6], [0.0; 6]);
        let add = |y: &[f64; 6], k: &[f64; 6], h: f64| {
            let mut out = *y;
            for i in 0..6 {
                out[i] += h * k[i];
            }
            out
        };
        b.rhs(t, y, &mut k1);
        b.rhs(t + 0.5 * dt, &add(y, &k1, 0.5 * dt), &mut k2);
        b.rhs(t + 0.5 * dt, &add(y, &k2, 0.5 * dt), &mut k3);
        b.rhs(t + dt, &add(y, &k3, dt), &mut k4);
        for i in 0..6 {
            y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if b.ground && y[2] < 0.0 {
            y[2] = 0.0;
        }
    };
    let dist = |a: &[f64; 6], b: &[f64; 6]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let mut out = Vec::with_capacity(k + 1);
    out.push(dist(&yl, &yf));
    for i in 0..k {
        let t = t0 + i as f64 * dt;
        step(&mut lead, &c.lead.motion, &mut yl, t);
        step(&mut follower, &c.follower.motion, &mut yf, t);
        out.push(dist(&yl, &yf));
    }
    out
}

/// Time steps of the free-flight model of an all-out start.
const FLIGHT_STEPS: usize = 20_000;
/// Line-out values at which the all-out chain's stiffest mode is computed
/// (log-spaced from the floor to the tether length; interpolated between).
const LINE_OUT_POINTS: usize = 64;

/// Estimates how many steps DOPRI5 takes for a run of `config`, from its
/// linear stability bound: at every instant the step h must keep `h λ`
/// inside the stability region for the stiffest mode λ of the line
/// ([`AxialChain::highest_mode`] of [`axial_chain_at`]), so the run takes
/// at least about `N = ∫ |λ(t)| / r(θ(t)) dt` accepted steps (`r` the
/// stability radius along λ's direction θ, [`radius_at`]), from the
/// separation to the end time.
///
/// - Pop-out and fully deployed: λ is that of the whole line out (pop-out:
///   with the exit element at its shortest, `exit_min_length_fraction` of
///   an interior element), so `N = (t_end − t_sep) |λ| / r`.
/// - All-out: everything scales with the line out s, and λ grows as L/s
///   while little line is out: the line out is modelled as the distance
///   between the two bodies flying free from separation (no tether, each
///   under gravity and its own drag), between the initial line out (at
///   least the floor) and L.
///
/// Accuracy may ask for shorter steps (the snatch, events), and slack
/// elements or beads on the ground make the line softer, so a run's step
/// count is of the order of N: within a factor of two in the cases
/// `tests/val_step_estimate.rs` checks (pop-out, all-out from zero and from
/// some line out, fully deployed; 10–20 beads), and 1.2× N for the
/// 100-bead all-out scenario (279,618 steps against 231,151). N is a lower
/// bound rather than an estimate where accuracy, not stability, limits the
/// step: all-out with many beads from little line out takes several times
/// more (200 beads from zero line out: 3.3 N over the first 0.1 s). The
/// free flight costs a few milliseconds.
pub fn estimate_steps(config: &SystemConfig) -> Result<StepEstimate, ConfigError> {
    let p = Params::new(config)?;
    let stab = DOPRI5.stability_polynomial();
    let c = &p.config;
    let l = c.tether.length_m;
    let t0 = c.initial.separation_time_s.min(c.solver.end_time_s);
    let span = c.solver.end_time_s - t0;
    let full = axial_chain_at(&p, l).highest_mode();
    let full_rate = rate_of(&stab, full);
    let mut e = StepEstimate {
        steps: span * full_rate,
        full_lambda_rad_s: full.norm(),
        full_damping_ratio: if full.norm() > 0.0 {
            -full.re / full.norm()
        } else {
            0.0
        },
        full_stability_radius: if full.norm() > 0.0 {
            radius_at(&stab, full.arg().abs())
        } else {
            0.0
        },
        full_rate_per_s: full_rate,
        start_lambda_rad_s: None,
        line_out_time_s: None,
    };
    let Deployment::AllOut {
        initial_line_out_m, ..
    } = c.deployment
    else {
        return Ok(e);
    };
    let floor = ALL_OUT_LINE_FLOOR_FRACTION * l;
    // ln(rate) against ln(s) on a log grid from the floor to L.
    let grid: Vec<(f64, f64)> = (0..LINE_OUT_POINTS)
        .map(|i| {
            let s = floor * (l / floor).powf(i as f64 / (LINE_OUT_POINTS - 1) as f64);
            let r = rate_of(&stab, axial_chain_at(&p, s).highest_mode());
            (s.ln(), r.max(f64::MIN_POSITIVE).ln())
        })
        .collect();
    let rate = |s: f64| {
        let x = s.clamp(floor, l).ln();
        let i = grid
            .partition_point(|(gx, _)| *gx <= x)
            .clamp(1, LINE_OUT_POINTS - 1);
        let ((x0, y0), (x1, y1)) = (grid[i - 1], grid[i]);
        let w = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
        (y0 + w * (y1 - y0)).exp()
    };
    let s0 = initial_line_out_m.clamp(0.0, l);
    e.start_lambda_rad_s = Some(axial_chain_at(&p, s0).highest_mode().norm());
    if span <= 0.0 {
        e.steps = 0.0;
        return Ok(e);
    }
    let d = free_separation(&p, s0, FLIGHT_STEPS);
    let dt = span / FLIGHT_STEPS as f64;
    let rates: Vec<f64> = d.iter().map(|&x| rate(x)).collect();
    e.steps = rates.windows(2).map(|w| 0.5 * (w[0] + w[1]) * dt).sum();
    e.line_out_time_s = d.iter().position(|&x| x >= l).map(|i| t0 + i as f64 * dt);
    Ok(e)
}
