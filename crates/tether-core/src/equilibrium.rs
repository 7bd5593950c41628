//! The static-equilibrium start (`deployment.initial_shape = "equilibrium"`):
//! the shape of a fully deployed line at rest relative to its held end,
//! found by Newton's method on the node positions.
//!
//! # The problem
//! At least one end is *held*: fixed (velocity 0) or moving at a prescribed
//! constant velocity V (a towing aircraft); when both are held they move
//! with the same velocity. In the frame of the held end the steady state
//! has every node moving with V, so the element rates vanish (no axial
//! damping) and every free node (the beads and a free end body) is in
//! equilibrium under the forces of the dynamics at t = 0: tension under
//! the line's axial law, bending, gravity (or the Hill-frame field), the
//! line's and the bodies' drag in the air moving relative to them (wind
//! included), ground contact, applied and electrodynamic forces. The
//! residual is the model's own right-hand side: `R_i = m_i a_i(x)` (N) at
//! positions `x` with every velocity V, so the start is an equilibrium of
//! exactly the equations the run integrates.
//!
//! # The solve
//! Newton's method from the straight start (`deployment.direction`,
//! `deployment.span`) with the stiffness `S = −∂R/∂x`:
//!
//! - **Jacobian.** The tension's part is analytic, the 3×3 blocks of every
//!   taut element under its law
//!   ([`Tension::jacobian`](crate::forces::tension::Tension::jacobian));
//!   everything else (drag, bending, gravity, contact) is central
//!   differences of `R − R_tension`, nodes coloured so that one pair of
//!   evaluations per colour and axis gives all blocks: 3 colours without
//!   bending (a node's force depends on its neighbours only), 5 with it
//!   (second neighbours). The matrix is banded (block bandwidth 1, or 2 with
//!   bending) and is factored by banded Gaussian elimination with partial
//!   pivoting, in O(n).
//! - **Regularisation** (a pseudo-transient continuation). The step solves
//!   `(S + μ M) Δx = R` with M the node masses: with μ large it is a step of
//!   overdamped motion along the accelerations, which moves a slack or
//!   unstretched line (zero stiffness) towards its shape; μ starts at
//!   `a_max / (0.01 L)` (so the first step moves the node of largest
//!   acceleration a_max by 1 % of the tether length L), is divided by 10
//!   after every full step and is 0 (pure Newton, quadratic convergence)
//!   once below 10⁻⁶ of its start; it grows again when a step has to be cut,
//!   is not downhill or cannot be factored.
//! - **Line search** on the work `s(α) = Δx · R(x + α Δx)` (Crisfield's:
//!   for a conservative system `−s` is the slope of the potential energy
//!   along the step): the full step is kept unless it overshoots
//!   (`s(1) < −0.5 s(0)`); then α is the root of `s` in (0, 1) by the
//!   Illinois method, to `|s(α)| <= 0.5 s(0)`.
//! - **Convergence.** When the full Newton correction (μ = 0) is below
//!   `tolerance × L` at every node (`deployment.equilibrium_tolerance`,
//!   default 10⁻⁹), it is applied and the solve ends; with quadratic
//!   convergence the positions are then far closer than that to the
//!   equilibrium. [`EquilibriumReport`] gives the iterations, the last
//!   correction and the largest residual force left.
//!
//! # Errors
//! A [`ConfigError`] naming the key and why: no held end (a free system has
//! no static equilibrium: it falls), two held ends moving differently, an
//! initial velocity that is not the steady one, rigid ends, a separation
//! time, a skip rope, structure quads or retrieval (not supported), no
//! convergence within `deployment.equilibrium_max_iterations` (default
//! 500), a slack element in the result (nothing straightens the line: the
//! equilibrium is not unique), a node below the ground, or a strain beyond
//! the model's limit.

use nalgebra::Vector3;

use crate::config::{EndMotion, Frame, InitialShape};
use crate::error::ConfigError;
use crate::integrator::OdeSystem;
use crate::model::{Method, Params, TetherOde};

const KEY: &str = "deployment.initial_shape";

/// What the equilibrium solve did.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EquilibriumReport {
    /// Newton iterations (each one factorisation at least).
    pub iterations: u32,
    /// Right-hand-side evaluations, finite differences and line searches
    /// included.
    pub rhs_evaluations: u64,
    /// The last (applied) Newton correction, largest over the nodes and
    /// axes, m.
    pub correction_m: f64,
    /// The largest residual force on a free node at the solution, N.
    pub residual_n: f64,
    /// The largest residual force relative to the sum of the magnitudes of
    /// the forces on its node (tensions and the rest), dimensionless.
    pub relative_residual: f64,
    /// The largest element tension at the solution, N.
    pub max_tension_n: f64,
    /// The velocity every node starts with (the held end's), m/s.
    pub velocity_m_s: [f64; 3],
}

/// The equilibrium start: the initial state vector and the solve's report.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The state vector (as [`crate::deployment::initial_state`]).
    pub state: Vec<f64>,
    /// How it was found.
    pub report: EquilibriumReport,
}

/// The steady velocity of the system (the held ends'), m/s, after the
/// checks that an equilibrium can exist and is supported.
fn steady_velocity(p: &Params) -> Result<Vector3<f64>, ConfigError> {
    let c = &p.config;
    let err = |key: &str, value: &str, expected: &str| {
        Err(ConfigError::new(
            key,
            value,
            format!("{expected} with deployment.initial_shape = \"equilibrium\""),
        ))
    };
    if p.method != Method::FullyDeployed {
        return err(
            "retrieval",
            "a retrieval",
            "no [retrieval] (the equilibrium start is for a line of fixed length)",
        );
    }
    for (key, body) in [("lead.rigid", &c.lead), ("follower.rigid", &c.follower)] {
        if body.rigid.is_some() {
            return err(
                key,
                "a rigid body",
                "point-mass end bodies (the equilibrium of a rigid end's attitude is not solved)",
            );
        }
    }
    if c.initial.separation_time_s > 0.0 {
        return err(
            "release.separation_time",
            &format!("{} s", c.initial.separation_time_s),
            "0 (joined bodies move as one rigid body, not in the line's equilibrium)",
        );
    }
    if c.space.skip_rope.is_some() {
        return err(
            "deployment.skip_rope_speed",
            "a skip rope",
            "no skip-rope motion (the equilibrium start is at rest relative to the held end)",
        );
    }
    if !c.space.quads.is_empty() {
        return err(
            "structure.quad",
            "structure quads",
            "no [[structure.quad]] (contacts with a structure are not solved statically)",
        );
    }
    for (key, body) in [("lead.motion", &c.lead), ("follower.motion", &c.follower)] {
        if matches!(body.motion, EndMotion::Path { .. }) {
            return err(
                key,
                "\"path\"",
                "\"free\", \"fixed\" or \"prescribed\" (an end on a path has no steady state to \
                 start from)",
            );
        }
    }
    let held = |m: &EndMotion| match m {
        EndMotion::Free | EndMotion::Path { .. } => None,
        EndMotion::Fixed => Some(Vector3::zeros()),
        EndMotion::PrescribedVelocity { velocity_m_s } => Some(Vector3::from(*velocity_m_s)),
    };
    let v = match (held(&c.lead.motion), held(&c.follower.motion)) {
        (None, None) => return Err(ConfigError::new(
            KEY,
            "\"equilibrium\" with both ends free",
            "a held end (lead.motion or follower.motion = \"fixed\" or \"prescribed\"): a free \
                 system has no static equilibrium, it falls",
        )),
        (Some(a), Some(b)) if a != b => {
            return Err(ConfigError::new(
                KEY,
                format!(
                    "\"equilibrium\" with the lead at {:?} m/s and the follower at {:?} m/s",
                    a.as_slice(),
                    b.as_slice()
                ),
                "held ends that move with the same velocity (else the distance between them \
                 changes and there is no steady state)",
            ))
        }
        (Some(a), _) | (None, Some(a)) => a,
    };
    if matches!(c.lead.motion, EndMotion::Free) && Vector3::from(c.initial.lead_velocity_m_s) != v {
        return err(
            "release.velocity",
            &format!("{:?} m/s", c.initial.lead_velocity_m_s),
            &format!(
                "the held follower's velocity {:?} m/s for a free lead",
                v.as_slice()
            ),
        );
    }
    if let Some(vf) = c.initial.follower_velocity_m_s {
        if matches!(c.follower.motion, EndMotion::Free) && Vector3::from(vf) != v {
            return err(
                "follower.velocity",
                &format!("{vf:?} m/s"),
                &format!(
                    "none, or the held end's velocity {:?} m/s (every node starts with it)",
                    v.as_slice()
                ),
            );
        }
    }
    if v != Vector3::zeros() && c.environment.frame != Frame::FlatEarth {
        return err(
            "environment.frame",
            "\"orbital\" with a moving held end",
            "a held end at rest in the orbital frame (a moving end sees a changing field: no \
             steady state)",
        );
    }
    Ok(v)
}

/// A square banded matrix of dimension `n` with `kl` sub- and `ku`
/// super-diagonals, factored in place by Gaussian elimination with partial
/// pivoting (LINPACK's `dgbfa`/`dgbsl` order: each row keeps the columns
/// `[i − kl, i + kl + ku]`, room for the fill-in of the row exchanges).
#[derive(Debug, Clone)]
struct Banded {
    n: usize,
    kl: usize,
    ku: usize,
    width: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
}

impl Banded {
    fn new(n: usize, kl: usize, ku: usize) -> Self {
        let width = 2 * kl + ku + 1;
        Banded {
            n,
            kl,
            ku,
            width,
            a: vec![0.0; n * width],
            piv: vec![0; n],
        }
    }

    fn clear(&mut self) {
        self.a.fill(0.0);
    }

    #[inline]
    fn idx(&self, i: usize, j: usize) -> usize {
        debug_assert!(j + self.kl >= i && j <= i + self.kl + self.ku);
        i * self.width + (j + self.kl - i)
    }

    #[inline]
    fn add(&mut self, i: usize, j: usize, v: f64) {
        let k = self.idx(i, j);
        self.a[k] += v;
    }

    #[inline]
    fn get(&self, i: usize, j: usize) -> f64 {
        self.a[self.idx(i, j)]
    }

    /// Factors in place; `false` when a pivot is zero or not finite.
    fn factor(&mut self) -> bool {
        let n = self.n;
        for k in 0..n {
            let last_row = (k + self.kl).min(n - 1);
            let last_col = (k + self.kl + self.ku).min(n - 1);
            let mut p = k;
            let mut best = self.get(k, k).abs();
            for i in k + 1..=last_row {
                let v = self.get(i, k).abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return false;
            }
            self.piv[k] = p;
            if p != k {
                for j in k..=last_col {
                    let (a, b) = (self.idx(k, j), self.idx(p, j));
                    self.a.swap(a, b);
                }
            }
            let pivot = self.get(k, k);
            for i in k + 1..=last_row {
                let ik = self.idx(i, k);
                let m = self.a[ik] / pivot;
                self.a[ik] = m;
                if m != 0.0 {
                    for j in k + 1..=last_col {
                        let kj = self.get(k, j);
                        let ij = self.idx(i, j);
                        self.a[ij] -= m * kj;
                    }
                }
            }
        }
        true
    }

    /// Solves `A x = b` in place after [`Banded::factor`].
    #[allow(clippy::needless_range_loop)]
    fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        for k in 0..n {
            let p = self.piv[k];
            b.swap(k, p);
            let bk = b[k];
            for i in k + 1..=(k + self.kl).min(n - 1) {
                b[i] -= self.get(i, k) * bk;
            }
        }
        for k in (0..n).rev() {
            let mut s = b[k];
            for j in k + 1..=(k + self.kl + self.ku).min(n - 1) {
                s -= self.get(k, j) * b[j];
            }
            b[k] = s / self.get(k, k);
        }
    }
}

/// The forces of one evaluation.
struct Forces {
    /// Residual force on each node (zero at held ends), N.
    total: Vec<Vector3<f64>>,
    /// Its tension part, N.
    tension: Vec<Vector3<f64>>,
    /// Element tensions, N.
    element_t: Vec<f64>,
}

struct Solver<'a> {
    p: &'a Params,
    ode: TetherOde<'a>,
    /// The state the positions are written into (velocities V).
    y: Vec<f64>,
    dy: Vec<f64>,
    free: Vec<bool>,
    mass: Vec<f64>,
    evals: u64,
}

impl<'a> Solver<'a> {
    fn nodes(&self) -> usize {
        self.p.nodes()
    }

    /// The forces at positions `x`.
    fn forces(&mut self, x: &[Vector3<f64>]) -> Forces {
        let nodes = self.nodes();
        for (i, xi) in x.iter().enumerate() {
            crate::model::set_pos(&mut self.y, i, xi);
        }
        self.ode.rhs(0.0, &self.y, &mut self.dy);
        self.evals += 1;
        let p = self.p;
        let (l, rate) = (p.config.tether.length_m, 0.0);
        let mut tension = vec![Vector3::zeros(); nodes];
        let mut element_t = vec![0.0; p.chain.elements];
        for (k, te) in element_t.iter_mut().enumerate() {
            let spec = crate::model::element_spec(p, &self.ode.mode, k, l, rate)
                .expect("a fully deployed line has every element");
            let (kk, cc) = crate::model::stiffness_and_damping(p, &spec, p.chain.bead_mass_kg);
            let d = x[spec.b] - x[spec.a];
            let len = d.norm();
            let (t, _, _) = p
                .forces
                .tension
                .law
                .evaluate(kk, cc, len - spec.rest_m, 0.0);
            *te = t;
            if len > 0.0 && t > 0.0 {
                let f = d * (t / len);
                tension[spec.a] += f;
                tension[spec.b] -= f;
            }
        }
        let mut total = vec![Vector3::zeros(); nodes];
        for i in 0..nodes {
            if self.free[i] {
                let a = Vector3::new(self.dy[6 * i + 3], self.dy[6 * i + 4], self.dy[6 * i + 5]);
                total[i] = a * self.mass[i];
            } else {
                tension[i] = Vector3::zeros();
            }
        }
        Forces {
            total,
            tension,
            element_t,
        }
    }

    /// `Σ Δx · R(x + α Δx)` (J) and the forces there.
    fn work(&mut self, x: &[Vector3<f64>], dx: &[Vector3<f64>], alpha: f64) -> (f64, Forces) {
        let xt: Vec<Vector3<f64>> = x.iter().zip(dx).map(|(a, d)| a + d * alpha).collect();
        let f = self.forces(&xt);
        let s = f.total.iter().zip(dx).map(|(r, d)| r.dot(d)).sum();
        (s, f)
    }
}

/// The equilibrium start of `p` from the straight start `straight` (the
/// state of [`crate::deployment::initial_state`]'s straight shape):
/// see the module docs. `Ok(None)` when the scenario asks for the straight
/// start.
#[allow(clippy::needless_range_loop)]
pub fn solve(p: &Params, straight: &[f64]) -> Result<Option<Equilibrium>, ConfigError> {
    let InitialShape::Equilibrium {
        tolerance,
        max_iterations,
    } = p.config.initial.shape
    else {
        return Ok(None);
    };
    let v = steady_velocity(p)?;
    let nodes = p.nodes();
    let n = p.chain.elements;
    let l = p.config.tether.length_m;
    let mut y = straight.to_vec();
    for i in 0..nodes {
        crate::model::set_vel(&mut y, i, &v);
    }
    let ode = TetherOde::new(p);
    let free: Vec<bool> = (0..nodes)
        .map(|i| matches!(p.motion(i), EndMotion::Free))
        .collect();
    let mass: Vec<f64> = (0..nodes).map(|i| ode.node_mass(i, l)).collect();
    let dim = y.len();
    let mut s = Solver {
        p,
        ode,
        y: y.clone(),
        dy: vec![0.0; dim],
        free,
        mass,
        evals: 0,
    };
    let mut x: Vec<Vector3<f64>> = (0..nodes).map(|i| crate::model::pos(&y, i)).collect();

    // Block bandwidth: neighbours, or second neighbours with bending.
    let bw = if p.forces.bending.is_some() { 2 } else { 1 };
    let colours = 2 * bw + 1;
    let kd = 3 * bw + 2;
    let mut a = Banded::new(3 * nodes, kd, kd);
    let l_min = p
        .chain
        .rest_length_m
        .iter()
        .fold(f64::INFINITY, |m, &v| m.min(v));
    let h = 1e-5 * l_min;

    let mut f = s.forces(&x);
    let a_max = (0..nodes)
        .filter(|&i| s.free[i])
        .map(|i| f.total[i].norm() / s.mass[i])
        .fold(0.0, f64::max);
    let mut report = EquilibriumReport {
        iterations: 0,
        rhs_evaluations: 0,
        correction_m: 0.0,
        residual_n: 0.0,
        relative_residual: 0.0,
        max_tension_n: 0.0,
        velocity_m_s: [v.x, v.y, v.z],
    };
    let mu0 = a_max / (0.01 * l);
    let mut mu = mu0;
    let mut converged = a_max == 0.0;
    let mut dx = vec![Vector3::zeros(); nodes];
    let mut rhs = vec![0.0; 3 * nodes];
    let mut iterations = 0u32;
    while !converged && iterations < max_iterations {
        iterations += 1;
        // The stiffness S = −∂R/∂x at x: tension analytic, the rest by
        // central differences (coloured).
        a.clear();
        let zero = [0.0; 3];
        for k in 0..n {
            let spec = crate::model::element_spec(p, &s.ode.mode, k, l, 0.0)
                .expect("a fully deployed line has every element");
            let (kk, cc) = crate::model::stiffness_and_damping(p, &spec, p.chain.bead_mass_kg);
            let pa: [f64; 3] = x[spec.a].into();
            let pb: [f64; 3] = x[spec.b].into();
            let jac = p
                .forces
                .tension
                .jacobian(&pa, &zero, &pb, &zero, kk, cc, spec.rest_m, 0.0);
            let kb = &jac.stiffness_n_m;
            for r in 0..3 {
                for c in 0..3 {
                    let v = kb[r][c];
                    if v == 0.0 {
                        continue;
                    }
                    let (ia, ib) = (3 * spec.a + r, 3 * spec.b + r);
                    let (ja, jb) = (3 * spec.a + c, 3 * spec.b + c);
                    if s.free[spec.a] {
                        a.add(ia, ja, v);
                        if s.free[spec.b] {
                            a.add(ia, jb, -v);
                        }
                    }
                    if s.free[spec.b] {
                        a.add(ib, jb, v);
                        if s.free[spec.a] {
                            a.add(ib, ja, -v);
                        }
                    }
                }
            }
        }
        for colour in 0..colours {
            for axis in 0..3 {
                let mut xp = x.clone();
                let mut xm = x.clone();
                let mut any = false;
                for i in (colour..nodes).step_by(colours) {
                    if s.free[i] {
                        xp[i][axis] += h;
                        xm[i][axis] -= h;
                        any = true;
                    }
                }
                if !any {
                    continue;
                }
                let fp = s.forces(&xp);
                let fm = s.forces(&xm);
                for j in 0..nodes {
                    if !s.free[j] {
                        continue;
                    }
                    // The perturbed node of this colour next to j.
                    let lo = j.saturating_sub(bw);
                    let Some(i) = (lo..=(j + bw).min(nodes - 1)).find(|i| i % colours == colour)
                    else {
                        continue;
                    };
                    if !s.free[i] {
                        continue;
                    }
                    let rest_p = fp.total[j] - fp.tension[j];
                    let rest_m = fm.total[j] - fm.tension[j];
                    let d = (rest_p - rest_m) / (2.0 * h);
                    for r in 0..3 {
                        a.add(3 * j + r, 3 * i + axis, -d[r]);
                    }
                }
            }
        }
        let base = a.clone();
        // The regularised step, its line search.
        let mut stepped = false;
        for _attempt in 0..60 {
            a = base.clone();
            for i in 0..nodes {
                for r in 0..3 {
                    if s.free[i] {
                        a.add(3 * i + r, 3 * i + r, mu * s.mass[i]);
                    } else {
                        a.add(3 * i + r, 3 * i + r, 1.0);
                    }
                }
            }
            if !a.factor() {
                mu = (mu * 10.0).max(1e-3 * mu0);
                continue;
            }
            for i in 0..nodes {
                for r in 0..3 {
                    rhs[3 * i + r] = if s.free[i] { f.total[i][r] } else { 0.0 };
                }
            }
            a.solve(&mut rhs);
            let mut big = 0.0f64;
            for i in 0..nodes {
                dx[i] = Vector3::new(rhs[3 * i], rhs[3 * i + 1], rhs[3 * i + 2]);
                big = big.max(dx[i].amax());
            }
            if !big.is_finite() {
                mu = (mu * 10.0).max(1e-3 * mu0);
                continue;
            }
            if mu == 0.0 && big <= tolerance * l {
                for (xi, d) in x.iter_mut().zip(&dx) {
                    *xi += d;
                }
                report.correction_m = big;
                converged = true;
                stepped = true;
                break;
            }
            let s0: f64 = f.total.iter().zip(&dx).map(|(r, d)| r.dot(d)).sum();
            if s0.is_nan() || s0 <= 0.0 {
                mu = (mu * 10.0).max(1e-3 * mu0);
                continue;
            }
            let (s1, f1) = s.work(&x, &dx, 1.0);
            let (alpha, fa) = if s1.is_finite() && s1 >= -0.5 * s0 {
                (1.0, f1)
            } else {
                // Illinois regula falsi for s(α) = 0 on (0, 1).
                let (mut a0, mut w0, mut a1, mut w1) = (0.0, s0, 1.0, s1);
                let mut best = None;
                if !s1.is_finite() {
                    // Halve until finite.
                    let mut t = 0.5;
                    loop {
                        let (st, ft) = s.work(&x, &dx, t);
                        if st.is_finite() || t < 1e-6 {
                            a1 = t;
                            w1 = st;
                            best = Some((t, ft));
                            break;
                        }
                        t *= 0.5;
                    }
                }
                if w1.is_finite() && w1 >= -0.5 * s0 {
                    best.expect("set above")
                } else if !w1.is_finite() {
                    mu = (mu * 10.0).max(1e-3 * mu0);
                    continue;
                } else {
                    let mut side = 0;
                    let mut found = None;
                    for _ in 0..20 {
                        let t = a0 + (a1 - a0) * w0 / (w0 - w1);
                        let (st, ft) = s.work(&x, &dx, t);
                        if st.abs() <= 0.5 * s0 {
                            found = Some((t, ft));
                            break;
                        }
                        if st > 0.0 {
                            a0 = t;
                            w0 = st;
                            if side == 1 {
                                w1 *= 0.5;
                            }
                            side = 1;
                        } else {
                            a1 = t;
                            w1 = st;
                            if side == -1 {
                                w0 *= 0.5;
                            }
                            side = -1;
                        }
                    }
                    match found {
                        Some(fd) => fd,
                        None => {
                            mu = (mu * 10.0).max(1e-3 * mu0);
                            continue;
                        }
                    }
                }
            };
            for (xi, d) in x.iter_mut().zip(&dx) {
                *xi += d * alpha;
            }
            f = fa;
            report.correction_m = big * alpha;
            if alpha == 1.0 {
                mu = if mu < 1e-6 * mu0 { 0.0 } else { mu / 10.0 };
            } else {
                mu = if mu == 0.0 { 1e-3 * mu0 } else { mu * 2.0 };
            }
            stepped = true;
            break;
        }
        if !stepped || mu > 1e12 * mu0.max(1.0) {
            break;
        }
    }
    report.iterations = iterations;
    if !converged {
        return Err(ConfigError::new(
            KEY,
            format!(
                "\"equilibrium\": no convergence in {iterations} Newton iterations (last \
                 correction {:.3e} m, tolerance {:.3e} m)",
                report.correction_m,
                tolerance * l
            ),
            "a system with a static equilibrium (a held end, a load that keeps the line taut) \
             or a larger deployment.equilibrium_max_iterations / equilibrium_tolerance",
        ));
    }
    // The result: residual, slack elements, ground, strain limit.
    let f = s.forces(&x);
    report.rhs_evaluations = s.evals;
    for i in (0..nodes).filter(|&i| s.free[i]) {
        let rest = f.total[i] - f.tension[i];
        let left = if i > 0 { f.element_t[i - 1] } else { 0.0 };
        let right = if i < n { f.element_t[i] } else { 0.0 };
        let scale = left + right + rest.norm();
        let r = f.total[i].norm();
        report.residual_n = report.residual_n.max(r);
        if scale > 0.0 {
            report.relative_residual = report.relative_residual.max(r / scale);
        }
    }
    report.max_tension_n = f.element_t.iter().fold(0.0, |m: f64, &t| m.max(t));
    for k in 0..n {
        let d = (x[k + 1] - x[k]).norm();
        let rest = p.chain.rest_length_m[k];
        if d < rest * (1.0 - 1e-6) {
            return Err(ConfigError::new(
                KEY,
                format!(
                    "\"equilibrium\" with element {k} slack ({d:.6} m long, rest length {rest:.6} m)"
                ),
                "a load that keeps the line taut (with a slack line the equilibrium is not \
                 unique); use the straight start",
            ));
        }
    }
    let env = &p.config.environment;
    if env.ground && env.ground_contact.is_none() {
        if let Some(i) = (0..nodes).find(|&i| x[i].z < 0.0) {
            return Err(ConfigError::new(
                KEY,
                format!(
                    "\"equilibrium\" with node {i} below the ground (z = {:.3} m)",
                    x[i].z
                ),
                "an equilibrium above the ground (raise release.altitude, or use \
                 environment.ground_contact = \"contact\")",
            ));
        }
    }
    if let Some((e, t)) = p.forces.tension.strain_limit(&f.element_t) {
        return Err(ConfigError::new(
            KEY,
            format!("\"equilibrium\" with element {e} at {t:.6e} N"),
            "an equilibrium within the line's strain limit (100 % strain)",
        ));
    }
    for (i, xi) in x.iter().enumerate() {
        crate::model::set_pos(&mut y, i, xi);
    }
    Ok(Some(Equilibrium { state: y, report }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The banded LU solves a random banded system as a dense solve does.
    #[test]
    fn val_banded_lu_matches_the_product() {
        let n = 40;
        let (kl, ku) = (5, 5);
        let mut b = Banded::new(n, kl, ku);
        let mut dense = vec![vec![0.0; n]; n];
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for (i, row) in dense.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                if j + kl >= i && j <= i + ku {
                    // Small diagonal: pivoting is needed.
                    *v = rnd() + if i == j { 0.01 } else { 0.0 };
                    b.add(i, j, *v);
                }
            }
        }
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
        let mut rhs: Vec<f64> = dense
            .iter()
            .map(|row| row.iter().zip(&x).map(|(a, b)| a * b).sum())
            .collect();
        assert!(b.factor());
        b.solve(&mut rhs);
        for (a, e) in rhs.iter().zip(&x) {
            assert!((a - e).abs() < 1e-9, "{a} against {e}");
        }
    }
}
