//! The matrix `W ≈ ∂f/∂y` of the bead chain for the Rosenbrock-W methods,
//! and its O(n) factorisation (the chain's side of
//! [`OdeSystem::w_support`](crate::integrator::OdeSystem::w_support)).
//!
//! # What is in `W`
//! With generalised coordinates `q` (the airborne nodes' positions in chain
//! order, then the reel's line out `s`) and `q̇` their velocities (`ṡ = s'`),
//! the equations are `q' = q̇`, `q̇' = a(q, q̇)`, so
//! `J = [[0, I], [P, Q]]` with `P = ∂a/∂q`, `Q = ∂a/∂q̇`. In `W`:
//! - every taut straight element's spring-damper, analytic
//!   ([`element_jacobian`](crate::forces::tension::element_jacobian):
//!   `K = ∂F_a/∂x_b` including the geometric stiffness `T/d (I − u uᵀ)`,
//!   and `C = ∂F_a/∂v_b`; under a non-linear axial law with the law's local
//!   slopes `∂T/∂d`, `∂T/∂ḋ`), divided by the node masses:
//!   3×3 blocks coupling each node to its neighbours (the exit element
//!   couples the lead to the first airborne bead);
//! - the reel while it runs or retrieves (while it is locked or stalled,
//!   line out is constant, its stage increments are zero and its column is
//!   left out): the column `∂a/∂s`, `∂a/∂s'` (all
//!   nodes in all-out, where every element's rest length and stiffness
//!   scale with `s`) and `∂s''/∂s`, `∂s''/∂s'` by forward differences of the
//!   whole right-hand side (two evaluations per `W`), and the row
//!   `∂s''/∂(x, v)` analytic through the exit element's tension (`∂s''/∂T`
//!   by a difference of the reel law alone).
//!
//! A rigid end (`crate::rigid`) enters through its effective inverse mass
//! at the attachment point, `(1/m) E − [ρ]× I_w⁻¹ [ρ]×`, in place of
//! `1/m`; its rotational states have identity rows (their right-hand side
//! is treated explicitly, as are the attitude's and the angular velocity's
//! effect on the attachment point's acceleration).
//!
//! Left out (a W-method keeps its order with any `W`): bending (it couples
//! second neighbours; its spectral-radius bound is added to the reported
//! one), drag on the line and
//! the bodies, the field (gravity is constant; the Hill-frame terms vary at
//! the orbital rate), applied and external forces, elements over edge
//! contacts and cut elements, the face constraint of resting nodes, the
//! dependence of the masses on `s` (all-out). Slack elements contribute
//! nothing (their force is zero around the state) — except in all-out
//! deployment, where a slack element longer than 90 % of its rest length
//! enters with its taut blocks at zero tension, `K = u (k u + c PΔv/d)ᵀ`,
//! `C = c uuᵀ` ([`slack_element_jacobian`]): from zero line out the
//! line, a spring between the follower and the reel that its start leaves
//! almost undamped, goes slack and taut again every cycle (≈ 10 ms at
//! first), and each re-tautening runs down the chain's short, stiff
//! elements; with their stiffness already in `W` the step does not have to
//! collapse to DOPRI5's size when they snap taut (100 beads: 34,406 →
//! 29,825 steps; pop-out is left as it was, where it gained nothing). While the bodies are
//! joined `W = 0` (rigid motion). Nodes not integrated (pop-out beads on the
//! lead, nodes down on the ground, fixed ends) have zero rows; a prescribed
//! end has zero acceleration rows.
//!
//! # The solve
//! `(σ I − J) (u_q, u_q̇) = (r_q, r_q̇)` reduces to
//! `(σ² I − σ Q − P) u_q = r_q̇ + σ r_q − Q r_q`, `u_q̇ = σ u_q − r_q`: a
//! block-tridiagonal matrix of 3×3 blocks over the airborne nodes, bordered
//! by the reel's row and column; factored by block LU
//! ([`BlockTridiagonal::factor`]) and a Schur complement on the border, in
//! O(n) operations, without allocation after the first call.
//!
//! `W`'s spectral radius is bounded by `max_k (Σ_l |Q_kl| + √(Σ_l |P_kl|))`
//! (for an eigenvector `(x, λx)`, `(λ² − λQ − P) x = 0`; take the row of the
//! largest `|x_k|`). The bound reported to the automatic method switching
//! is the larger of that and the same bound with every element taut (row
//! sums `2√3 k/m`, `2√3 c/m`): a slack element may go taut within the next
//! step, and an explicit step must then still be stable.

use crate::config::EndMotion;
use crate::forces::tension::slack_element_jacobian;
use crate::integrator::{BlockTridiagonal, JacobianUnavailable, OdeSystem, WUpdate};
use crate::reel::ReelMode;

use super::{pos, vel, Method, TetherOde};

/// All-out: a slack element longer than this fraction of its rest length
/// is in `W` with its taut stiffness (see the module docs).
pub(crate) const SLACK_IN_W_FRACTION: f64 = 0.9;

/// The factored `W` of the chain, and its scratch (sized on first use; not
/// part of a checkpoint: `W` is evaluated afresh at every step).
#[derive(Debug, Clone, Default)]
pub(crate) struct ChainW {
    /// Airborne nodes in chain order (block index → node).
    order: Vec<usize>,
    /// Per block: the node is integrated with `x' = v` (false: down/fixed,
    /// its rows are those of `σ I`).
    moving: Vec<bool>,
    /// Per block: the node's acceleration comes from its forces (false: a
    /// prescribed end, whose acceleration rows are zero).
    accel: Vec<bool>,
    /// `P = M⁻¹ K`, 1/s², and `Q = M⁻¹ C`, 1/s, over `order`.
    p: BlockTridiagonal,
    q: BlockTridiagonal,
    /// `σ² I − σ Q − P`, factored.
    s: BlockTridiagonal,
    /// Whether the reel is in `W` (running or retrieving).
    reel: bool,
    /// `∂a/∂s` (1/s²), `∂a/∂s'` (1/s) of the nodes (3 per block).
    col_p: Vec<f64>,
    col_q: Vec<f64>,
    /// `∂s''/∂x` (1/s²), `∂s''/∂v` (1/s) (3 per block).
    row_p: Vec<f64>,
    row_q: Vec<f64>,
    /// `∂s''/∂s`, 1/s², `∂s''/∂s'`, 1/s.
    p_ss: f64,
    q_ss: f64,
    /// After factoring: `S⁻¹ b` of the border column, the border row `c`,
    /// the Schur complement `d − c·S⁻¹ b`.
    z: Vec<f64>,
    c: Vec<f64>,
    schur: f64,
    sigma: f64,
    /// Scratch.
    rhs: Vec<f64>,
    f_pert: Vec<f64>,
    y_pert: Vec<f64>,
    lu_scratch: Vec<f64>,
    piv: Vec<usize>,
}

/// Adds `scale · m` (3×3, row-major rows of arrays) to a row-major block.
#[inline]
fn add_block(block: &mut [f64], m: &[[f64; 3]; 3], scale: f64) {
    for r in 0..3 {
        for c in 0..3 {
            block[3 * r + c] += scale * m[r][c];
        }
    }
}

impl TetherOde<'_> {
    /// Assembles `W` at `(t, y)` (`f = f(t, y)`); see the module docs.
    pub(crate) fn chain_w_update(
        &mut self,
        t: f64,
        y: &[f64],
        f: &[f64],
    ) -> Result<WUpdate, JacobianUnavailable> {
        let mut w = std::mem::take(&mut self.w);
        let out = self.assemble(&mut w, t, y, f);
        self.w = w;
        Ok(out)
    }

    fn assemble(&mut self, w: &mut ChainW, t: f64, y: &[f64], f: &[f64]) -> WUpdate {
        let p = self.p;
        let n = p.chain.elements;
        let m = self.first_airborne();
        w.order.clear();
        w.order.push(0);
        w.order.extend(m..=n);
        let blocks = w.order.len();
        if w.p.blocks() != blocks {
            w.p = BlockTridiagonal::zeros(blocks, 3);
            w.q = BlockTridiagonal::zeros(blocks, 3);
            w.s = BlockTridiagonal::zeros(blocks, 3);
            for v in [
                &mut w.col_p,
                &mut w.col_q,
                &mut w.row_p,
                &mut w.row_q,
                &mut w.z,
                &mut w.c,
                &mut w.rhs,
            ] {
                *v = vec![0.0; 3 * blocks];
            }
            w.lu_scratch = vec![0.0; 18];
            w.piv = vec![0; 3];
        } else {
            w.p.set_zero();
            w.q.set_zero();
        }
        let dim = p.dim();
        if w.f_pert.len() != dim {
            w.f_pert = vec![0.0; dim];
            w.y_pert = vec![0.0; dim];
        }
        w.moving.clear();
        w.accel.clear();
        for &i in &w.order {
            w.accel.push(
                !self.mode.joined
                    && !self.mode.down[i]
                    && (i != 0 && i != n || matches!(p.motion(i), EndMotion::Free)),
            );
            let integrated = !self.mode.down[i]
                && !matches!(
                    if i == 0 || i == n {
                        p.motion(i)
                    } else {
                        &EndMotion::Free
                    },
                    EndMotion::Fixed
                );
            w.moving.push(integrated);
        }
        let (s, rate) = self.line_out(y);
        let running = matches!(self.mode.reel, ReelMode::Running | ReelMode::Retrieving)
            && p.method != Method::FullyDeployed;
        w.reel = running && !self.mode.joined;
        for v in [&mut w.col_p, &mut w.col_q, &mut w.row_p, &mut w.row_q] {
            v.iter_mut().for_each(|x| *x = 0.0);
        }
        w.p_ss = 0.0;
        w.q_ss = 0.0;
        if self.mode.joined {
            return WUpdate {
                rhs_evals: 0,
                spectral_radius_bound: 0.0,
            };
        }
        let bead_mass = self.bead_mass(s);
        // Whether node i's acceleration is computed from its forces (free).
        let accelerates = |ode: &TetherOde, i: usize| {
            !ode.mode.down[i] && (i != 0 && i != n || matches!(p.motion(i), EndMotion::Free))
        };
        let mut exit_dt: Option<([f64; 3], [f64; 3], usize)> = None;
        let rho_taut = self.taut_spectral_bound(s, rate);
        for k in 0..self.elements_in_air() {
            let Some(spec) = self.element(k, s, rate) else {
                break;
            };
            let e_global = self.element_index(k);
            if self.scratch.special.iter().any(|sp| sp.element == e_global) {
                continue;
            }
            let (kk, cc) = self.stiffness_and_damping(&spec, bead_mass);
            let (pa, va, pb, vb) = (
                pos(y, spec.a),
                vel(y, spec.a),
                pos(y, spec.b),
                vel(y, spec.b),
            );
            let (pa, va, pb, vb) = (pa.into(), va.into(), pb.into(), vb.into());
            let law = &p.forces.tension.law;
            let jac = p.forces.tension.jacobian(
                &pa,
                &va,
                &pb,
                &vb,
                kk,
                cc,
                spec.rest_m,
                spec.rest_rate_m_s,
            );
            let jac = if jac.stiffness_n_m == [[0.0; 3]; 3] && jac.damping_n_s_m == [[0.0; 3]; 3] {
                // All-out: a slack element within 10 % of its rest length
                // enters with its stiffness as it goes taut (see the
                // module docs); otherwise a slack element contributes
                // nothing.
                let d = (0..3).map(|j| (pb[j] - pa[j]).powi(2)).sum::<f64>().sqrt();
                let near_taut = p.method == Method::AllOut
                    && spec.rest_m > 0.0
                    && d > SLACK_IN_W_FRACTION * spec.rest_m;
                if !near_taut {
                    continue;
                }
                let (rk, rc) = law.taut_ratios();
                slack_element_jacobian(&pa, &va, &pb, &vb, kk * rk, cc * rc)
            } else {
                jac
            };
            // Block indices: the element joins consecutive airborne nodes.
            let ia = if spec.a == 0 { 0 } else { spec.a - m + 1 };
            let ib = spec.b - m + 1;
            debug_assert_eq!(ib, ia + 1);
            if k == 0 {
                // ∂T/∂x_b = k u + c P Δv / d for the reel's row.
                let dp: [f64; 3] = std::array::from_fn(|j| pb[j] - pa[j]);
                let d = (dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]).sqrt();
                let u: [f64; 3] = std::array::from_fn(|j| dp[j] / d);
                let dv: [f64; 3] = std::array::from_fn(|j| vb[j] - va[j]);
                let rr = u[0] * dv[0] + u[1] * dv[1] + u[2] * dv[2];
                // The law's local slopes (k and c for the linear law).
                let (kk, cc) = if law.is_linear() {
                    (kk, cc)
                } else {
                    let (_, kt, ct) =
                        law.evaluate(kk, cc, d - spec.rest_m, rr - spec.rest_rate_m_s);
                    (kt, ct)
                };
                let dt_dx = std::array::from_fn(|j| kk * u[j] + cc * (dv[j] - rr * u[j]) / d);
                let dt_dv = std::array::from_fn(|j| cc * u[j]);
                exit_dt = Some((dt_dx, dt_dv, ib));
            }
            for (node, blk, sign_self) in [(spec.a, ia, 1.0), (spec.b, ib, -1.0)] {
                if !accelerates(self, node) {
                    continue;
                }
                if let Some(minv) = self.rigid_inverse_mass(node, s, y) {
                    // A rigid end: its effective inverse mass at the
                    // attachment point (`crate::rigid`) times the blocks.
                    let other = if sign_self > 0.0 { ib } else { ia };
                    let kb = minv * nalgebra::Matrix3::from_fn(|r, c| jac.stiffness_n_m[r][c]);
                    let cb = minv * nalgebra::Matrix3::from_fn(|r, c| jac.damping_n_s_m[r][c]);
                    let (kb, cb) = (
                        std::array::from_fn(|r| std::array::from_fn(|c| kb[(r, c)])),
                        std::array::from_fn(|r| std::array::from_fn(|c| cb[(r, c)])),
                    );
                    add_block(w.p.diag_mut(blk), &kb, -1.0);
                    add_block(w.q.diag_mut(blk), &cb, -1.0);
                    let pb = if other > blk {
                        w.p.upper_mut(blk)
                    } else {
                        w.p.lower_mut(blk)
                    };
                    add_block(pb, &kb, 1.0);
                    let qb = if other > blk {
                        w.q.upper_mut(blk)
                    } else {
                        w.q.lower_mut(blk)
                    };
                    add_block(qb, &cb, 1.0);
                    continue;
                }
                let inv_m = 1.0 / self.node_mass(node, s);
                // F_a = F(x_b − x_a): ∂F_a/∂x_a = −K, ∂F_a/∂x_b = K;
                // F_b = −F_a: ∂F_b/∂x_b = −K, ∂F_b/∂x_a = K.
                let other = if sign_self > 0.0 { ib } else { ia };
                add_block(w.p.diag_mut(blk), &jac.stiffness_n_m, -inv_m);
                add_block(w.q.diag_mut(blk), &jac.damping_n_s_m, -inv_m);
                let pb = if other > blk {
                    w.p.upper_mut(blk)
                } else {
                    w.p.lower_mut(blk)
                };
                add_block(pb, &jac.stiffness_n_m, inv_m);
                let qb = if other > blk {
                    w.q.upper_mut(blk)
                } else {
                    w.q.lower_mut(blk)
                };
                add_block(qb, &jac.damping_n_s_m, inv_m);
            }
        }
        let mut rhs_evals = 0;
        if w.reel {
            let r = p.reel_index();
            // Columns by forward differences of the whole right-hand side.
            for (col, (scale, floor)) in [
                (0usize, (s.abs(), 1e-3 * p.config.tether.length_m)),
                (1, (rate.abs(), 1.0)),
            ] {
                let delta = f64::EPSILON.sqrt() * scale.max(floor);
                w.y_pert.copy_from_slice(y);
                w.y_pert[r + col] += delta;
                let mut fp = std::mem::take(&mut w.f_pert);
                let yp = std::mem::take(&mut w.y_pert);
                self.rhs(t, &yp, &mut fp);
                w.f_pert = fp;
                w.y_pert = yp;
                rhs_evals += 1;
                let inv = 1.0 / delta;
                let target = if col == 0 { &mut w.col_p } else { &mut w.col_q };
                for (b, &i) in w.order.iter().enumerate() {
                    for j in 0..3 {
                        target[3 * b + j] = (w.f_pert[6 * i + 3 + j] - f[6 * i + 3 + j]) * inv;
                    }
                }
                let dss = (w.f_pert[r + 1] - f[r + 1]) * inv;
                if col == 0 {
                    w.p_ss = dss;
                } else {
                    w.q_ss = dss;
                }
            }
            // The row through the exit tension.
            if let Some((dt_dx, dt_dv, ib)) = exit_dt {
                let tension = self.exit_tension(y);
                let reel_acc = |tn: f64| {
                    p.reel.acceleration_against_m_s2(
                        self.mode.reel,
                        t,
                        s,
                        rate,
                        tn,
                        self.inputs.reel_resistance_override_n,
                    )
                };
                let dt = f64::EPSILON.sqrt() * tension.abs().max(1.0);
                let ds_dt = (reel_acc(tension + dt) - reel_acc(tension)) / dt;
                for j in 0..3 {
                    // T depends on x_b − x_a.
                    w.row_p[3 * ib + j] = ds_dt * dt_dx[j];
                    w.row_q[3 * ib + j] = ds_dt * dt_dv[j];
                    w.row_p[j] = -ds_dt * dt_dx[j];
                    w.row_q[j] = -ds_dt * dt_dv[j];
                }
            }
        }
        // Spectral-radius bound: max over rows of Σ|Q| + √Σ|P|.
        let mut rho: f64 = 0.0;
        for b in 0..blocks {
            for r in 0..3 {
                let mut sp = 0.0;
                let mut sq = 0.0;
                for (mat, acc) in [(&w.p, &mut sp), (&w.q, &mut sq)] {
                    let mut add = |blk: &[f64]| {
                        *acc += blk[3 * r..3 * r + 3].iter().map(|v| v.abs()).sum::<f64>()
                    };
                    add(mat.diag(b));
                    if b > 0 {
                        add(mat.lower(b));
                    }
                    if b + 1 < blocks {
                        add(mat.upper(b));
                    }
                }
                if w.reel {
                    sp += w.col_p[3 * b + r].abs();
                    sq += w.col_q[3 * b + r].abs();
                }
                rho = rho.max(sq + sp.sqrt());
            }
        }
        if w.reel {
            let sp = w.row_p.iter().map(|v| v.abs()).sum::<f64>() + w.p_ss.abs();
            let sq = w.row_q.iter().map(|v| v.abs()).sum::<f64>() + w.q_ss.abs();
            rho = rho.max(sq + sp.sqrt());
        }
        // Bending is not in W (it couples second neighbours): its own bound
        // is added (see forces::bending).
        if let Some(b) = &p.forces.bending {
            rho += b.spectral_radius_bound(self.min_node_mass(s), self.min_rest_length());
        }
        WUpdate {
            rhs_evals,
            spectral_radius_bound: rho.max(rho_taut),
        }
    }

    /// Bound of the spectral radius of `W` with every element taut (a slack
    /// element may go taut within the next step), 1/s, at line out `s`
    /// (m) and rate (m/s): per node, the sums of 2√3 k/m and 2√3 c/m over
    /// its elements bound the row sums of |P| and |Q| of straight elements
    /// (|u_i| Σ|u_j| ≤ √3); elements over edge contacts and cut elements
    /// are left out, as in `W`. It needs no state but line out.
    fn taut_spectral_bound(&self, s: f64, rate: f64) -> f64 {
        let p = self.p;
        let bead_mass = self.bead_mass(s);
        let mut rho_taut: f64 = 0.0;
        let mut pot = [0.0f64; 2];
        let mut last_b = usize::MAX;
        for k in 0..self.elements_in_air() {
            let Some(spec) = self.element(k, s, rate) else {
                break;
            };
            let e_global = self.element_index(k);
            if self.scratch.special.iter().any(|sp| sp.element == e_global) {
                continue;
            }
            let (kk, cc) = self.stiffness_and_damping(&spec, bead_mass);
            // The law's steepest tangent (1 for the linear law).
            let (rk, rc) = p.forces.tension.law.taut_ratios();
            let (kk, cc) = (kk * rk, cc * rc);
            let r3 = 2.0 * 3f64.sqrt();
            let inv_a = self.inverse_mass_bound(spec.a, s);
            let inv_b = self.inverse_mass_bound(spec.b, s);
            // Node a collects this element and the previous one.
            let (pa_, qa_) = if last_b == spec.a {
                (pot[0], pot[1])
            } else {
                (0.0, 0.0)
            };
            let (pa_, qa_) = (pa_ + r3 * kk * inv_a, qa_ + r3 * cc * inv_a);
            rho_taut = rho_taut.max(qa_ + pa_.sqrt());
            pot = [r3 * kk * inv_b, r3 * cc * inv_b];
            rho_taut = rho_taut.max(pot[1] + pot[0].sqrt());
            last_b = spec.b;
        }
        rho_taut
    }

    /// The spectral-radius bound of `W` with every element taut, plus
    /// bending's, 1/s, at `y`, without assembling `W` (no right-hand-side
    /// evaluation); 0 while the bodies are joined. What
    /// [`OdeSystem::stiffness_bound`] gives the automatic switching.
    pub(crate) fn chain_stiffness_bound(&self, y: &[f64]) -> f64 {
        if self.mode.joined {
            return 0.0;
        }
        let (s, rate) = self.line_out(y);
        let mut rho = self.taut_spectral_bound(s, rate);
        if let Some(b) = &self.p.forces.bending {
            rho += b.spectral_radius_bound(self.min_node_mass(s), self.min_rest_length());
        }
        rho
    }

    /// The smallest node mass (beads and end bodies), kg, with line out `s`.
    fn min_node_mass(&self, s: f64) -> f64 {
        let n = self.p.chain.elements;
        self.p
            .chain
            .bead_mass_kg
            .min(self.node_mass(0, s))
            .min(self.node_mass(n, s))
    }

    /// The shortest rest length of the chain's elements, m.
    fn min_rest_length(&self) -> f64 {
        self.p
            .chain
            .rest_length_m
            .iter()
            .fold(f64::INFINITY, |m, l| m.min(*l))
    }

    /// Factors `σ I − W` of the last update.
    pub(crate) fn chain_w_factor(&mut self, sigma: f64) -> Result<(), JacobianUnavailable> {
        let w = &mut self.w;
        let blocks = w.order.len();
        if w.p.blocks() != blocks || blocks == 0 {
            return Err(JacobianUnavailable);
        }
        w.sigma = sigma;
        let s2 = sigma * sigma;
        // S = σ² I − σ Q − P (rows of a node that is not integrated: σ I).
        for b in 0..blocks {
            let moving = w.moving[b];
            type Get = fn(&BlockTridiagonal, usize) -> &[f64];
            let parts: [(Get, bool); 3] = [
                (BlockTridiagonal::diag, true),
                (BlockTridiagonal::lower, b > 0),
                (BlockTridiagonal::upper, b + 1 < blocks),
            ];
            for (which, (get, present)) in parts.into_iter().enumerate() {
                if !present {
                    continue;
                }
                let (pp, qq) = (get(&w.p, b), get(&w.q, b));
                let mut blk = [0.0; 9];
                if moving {
                    for k in 0..9 {
                        blk[k] = -sigma * qq[k] - pp[k];
                    }
                    if which == 0 {
                        for d in 0..3 {
                            blk[4 * d] += s2;
                        }
                    }
                } else if which == 0 {
                    for d in 0..3 {
                        blk[4 * d] = sigma;
                    }
                }
                let dst = match which {
                    0 => w.s.diag_mut(b),
                    1 => w.s.lower_mut(b),
                    _ => w.s.upper_mut(b),
                };
                dst.copy_from_slice(&blk);
            }
        }
        w.s.factor(&mut w.lu_scratch, &mut w.piv)
            .map_err(|_| JacobianUnavailable)?;
        if w.reel {
            for b in 0..blocks {
                for j in 0..3 {
                    let k = 3 * b + j;
                    let on = if w.moving[b] { 1.0 } else { 0.0 };
                    w.z[k] = -(sigma * w.col_q[k] + w.col_p[k]) * on;
                    w.c[k] = -(sigma * w.row_q[k] + w.row_p[k]);
                }
            }
            let (s, z, scr) = (&w.s, &mut w.z, &mut w.lu_scratch);
            s.solve_factored(z, scr);
            let d = s2 - sigma * w.q_ss - w.p_ss;
            let cz: f64 = w.c.iter().zip(&w.z).map(|(a, b)| a * b).sum();
            w.schur = d - cz;
            if !(w.schur.is_finite() && w.schur != 0.0) {
                return Err(JacobianUnavailable);
            }
        }
        Ok(())
    }

    /// `x ← (σ I − W)⁻¹ x` with the last factorisation.
    pub(crate) fn chain_w_solve(&mut self, x: &mut [f64]) {
        let p = self.p;
        let w = &mut self.w;
        let sigma = w.sigma;
        let inv_sigma = 1.0 / sigma;
        let r = p.reel_index();
        let (rs, rsd) = (x[r], x[r + 1]);
        // Reduced right-hand side r_v + σ r_q − Q r_q (moving nodes) or r_q.
        let blocks = w.order.len();
        for b in 0..blocks {
            let i = w.order[b];
            for j in 0..3 {
                let rq = x[6 * i + j];
                let rv = x[6 * i + 3 + j];
                w.rhs[3 * b + j] = if w.moving[b] { rv + sigma * rq } else { rq };
            }
        }
        // − Q r_q over the moving rows.
        for b in 0..blocks {
            if !w.moving[b] {
                continue;
            }
            let mut acc = [0.0; 3];
            let mut mul = |blk: &[f64], node: usize| {
                for rr in 0..3 {
                    for c in 0..3 {
                        acc[rr] += blk[3 * rr + c] * x[6 * node + c];
                    }
                }
            };
            mul(w.q.diag(b), w.order[b]);
            if b > 0 {
                mul(w.q.lower(b), w.order[b - 1]);
            }
            if b + 1 < blocks {
                mul(w.q.upper(b), w.order[b + 1]);
            }
            for (j, a) in acc.iter().enumerate() {
                w.rhs[3 * b + j] -= a;
                if w.reel {
                    w.rhs[3 * b + j] -= w.col_q[3 * b + j] * rs;
                }
            }
        }
        w.s.solve_factored(&mut w.rhs, &mut w.lu_scratch);
        let mut us = 0.0;
        if w.reel {
            let qrow: f64 = (0..blocks)
                .map(|b| {
                    let i = w.order[b];
                    (0..3)
                        .map(|j| w.row_q[3 * b + j] * x[6 * i + j])
                        .sum::<f64>()
                })
                .sum();
            let w_s = rsd + sigma * rs - (qrow + w.q_ss * rs);
            let cx: f64 = w.c.iter().zip(&w.rhs).map(|(a, b)| a * b).sum();
            us = (w_s - cx) / w.schur;
            for (v, z) in w.rhs.iter_mut().zip(&w.z) {
                *v -= z * us;
            }
        }
        // Back to the full state: airborne nodes from the reduced solution,
        // everything else (not integrated) r/σ.
        let nodes = p.nodes();
        let mut next = 0;
        for i in 0..nodes {
            if next < blocks && w.order[next] == i {
                let b = next;
                next += 1;
                if w.moving[b] && !w.accel[b] {
                    // Zero acceleration rows (a prescribed end): u_v = r_v/σ
                    // and u_x = (r_x + u_v)/σ exactly, so a constant
                    // velocity stays bit for bit constant.
                    for j in 0..3 {
                        let uv = x[6 * i + 3 + j] * inv_sigma;
                        x[6 * i + j] = (x[6 * i + j] + uv) * inv_sigma;
                        x[6 * i + 3 + j] = uv;
                    }
                    continue;
                }
                if w.moving[b] {
                    for j in 0..3 {
                        let uq = w.rhs[3 * b + j];
                        let rq = x[6 * i + j];
                        x[6 * i + j] = uq;
                        x[6 * i + 3 + j] = sigma * uq - rq;
                    }
                    continue;
                }
            }
            for v in &mut x[6 * i..6 * i + 6] {
                *v *= inv_sigma;
            }
        }
        if w.reel {
            x[r] = us;
            x[r + 1] = sigma * us - rs;
        } else {
            x[r] = rs * inv_sigma;
            x[r + 1] = rsd * inv_sigma;
        }
        // The rigid ends' rotational states: identity rows of W (explicit).
        for v in &mut x[r + 2..] {
            *v *= inv_sigma;
        }
    }

    /// Bound of the inverse mass of node `i`, 1/kg, with line out `s` (m):
    /// `1/m`, or a rigid end's bound at its attachment point.
    fn inverse_mass_bound(&self, i: usize, s: f64) -> f64 {
        match self.p.rigid_end(i) {
            Some(r) => r.inverse_mass_bound(self.node_mass(i, s)),
            None => 1.0 / self.node_mass(i, s),
        }
    }

    /// A rigid end's effective inverse mass at its attachment point, 1/kg,
    /// world axes (`None` for a point mass).
    fn rigid_inverse_mass(&self, i: usize, s: f64, y: &[f64]) -> Option<nalgebra::Matrix3<f64>> {
        let r = self.p.rigid_end(i)?;
        Some(r.inverse_mass_at_attachment(&r.attitude(y), self.node_mass(i, s)))
    }
}

#[cfg(test)]
mod tests {
    use crate::atmosphere::Atmosphere;
    use crate::config::{Deployment, SystemConfig};
    use crate::integrator::OdeSystem;
    use crate::output::NoOutput;
    use crate::reel::ReelMode;
    use crate::{RunOptions, Simulation};

    /// The solve with `W` against `σ I − J`, `J` by central differences of
    /// the whole right-hand side: the residual `‖(σ I − J_fd) x − v‖ / ‖v‖`
    /// of `x = (σ I − W)⁻¹ v` over every sampled state, and its worst case,
    /// with the number of (state, vector) pairs checked (pairs whose
    /// differences straddle an element's tension-only kink are skipped).
    fn worst_residual(config: &SystemConfig, times: &[f64], sigma: f64) -> (f64, usize) {
        let sim = Simulation::new(config).unwrap();
        let opts = RunOptions::with_output_rate(10.0).unwrap();
        let mut run = sim.start(&opts, NoOutput).unwrap();
        let mut worst = 0.0f64;
        let mut checked = 0;
        for &t_run in times {
            run.step_to(t_run).unwrap();
            let (ode, t, y) = run.ode_and_state();
            let n = y.len();
            let mut f = vec![0.0; n];
            ode.rhs(t, &y, &mut f);
            ode.w_update(t, &y, &f).unwrap();
            ode.w_factor(sigma).unwrap();
            for trial in 0..3 {
                let mut v: Vec<f64> = (0..n)
                    .map(|k| ((k * 7 + trial * 13) as f64 * 0.37).sin())
                    .collect();
                if !matches!(ode.mode.reel, ReelMode::Running | ReelMode::Retrieving) {
                    // Line out is constant while the reel does not run
                    // (its stage increments are zero), and W leaves out
                    // its column then.
                    v[n - 2] = 0.0;
                    v[n - 1] = 0.0;
                }
                let mut x = v.clone();
                ode.w_solve(&mut x);
                let xn = x.iter().map(|a| a * a).sum::<f64>().sqrt();
                let yn = y.iter().map(|a| a * a).sum::<f64>().sqrt();
                let eps = 1e-8 * yn.max(1.0) / xn.max(1e-300);
                let (mut yp, mut ym) = (y.clone(), y.clone());
                for k in 0..n {
                    yp[k] += eps * x[k];
                    ym[k] -= eps * x[k];
                }
                let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
                ode.rhs(t, &yp, &mut fp);
                let taut_p: Vec<bool> = ode.tensions().iter().map(|&x| x > 0.0).collect();
                ode.rhs(t, &ym, &mut fm);
                let taut_m: Vec<bool> = ode.tensions().iter().map(|&x| x > 0.0).collect();
                if taut_p != taut_m {
                    // The differences straddle an element's tension-only
                    // kink, where no derivative exists.
                    continue;
                }
                let mut num = 0.0;
                let mut den = 0.0;
                for k in 0..n {
                    let jx = (fp[k] - fm[k]) / (2.0 * eps);
                    let r = sigma * x[k] - jx - v[k];
                    num += r * r;
                    den += v[k] * v[k];
                }
                worst = worst.max((num / den).sqrt());
                checked += 1;
            }
        }
        (worst, checked)
    }

    /// In a vacuum, with the follower released 60 m/s slower than the
    /// lead so that the line pays out (nothing else would separate them).
    fn vacuum(mut c: SystemConfig) -> SystemConfig {
        c.environment.atmosphere = Atmosphere::Vacuum;
        let v = c.initial.lead_velocity_m_s;
        c.initial.follower_velocity_m_s = Some([v[0] - 60.0, v[1], v[2]]);
        c
    }

    /// In a vacuum everything in the right-hand side but the constant field
    /// is in `W`: the solve agrees with the differenced Jacobian to the
    /// differences' accuracy, for every deployment method, with the reel
    /// running (its border by differences) and the line slack, taut and
    /// snatching, at a step's σ (h = 1 ms) and at a stiff one (h = 10 ms).
    #[test]
    fn val_chain_w_matches_differenced_jacobian() {
        let mut base = SystemConfig::frost1999_nominal();
        base.tether.beads = 20;
        base.solver.end_time_s = 12.0;
        let mut all_out = base.clone();
        all_out.deployment = Deployment::AllOut {
            initial_line_out_m: 5.0,
            direction: None,
        };
        let mut full = base.clone();
        full.deployment = Deployment::FullyDeployed { direction: None };
        let times = [0.3, 1.0, 3.0, 5.6, 6.0, 6.2, 8.0, 11.0];
        for (name, c) in [
            ("pop-out", &base),
            ("all-out", &all_out),
            ("fully deployed", &full),
        ] {
            for h in [1e-3, 1e-2] {
                let sigma = 1.0 / (h * crate::integrator::tableau::ROS34PW2.gamma);
                let (worst, checked) = worst_residual(&vacuum(c.clone()), &times, sigma);
                assert!(
                    checked >= 12,
                    "{name}: only {checked} checks away from kinks"
                );
                assert!(worst < 1e-4, "{name}, h = {h}: residual {worst:e}");
            }
        }
    }

    /// With air the drag is left out of `W`: the residual is what drag
    /// contributes, small against σ.
    #[test]
    fn val_chain_w_leaves_out_only_drag() {
        let mut c = SystemConfig::frost1999_nominal();
        c.tether.beads = 20;
        c.solver.end_time_s = 12.0;
        let sigma = 1.0 / (1e-3 * crate::integrator::tableau::ROS34PW2.gamma);
        let (worst, _) = worst_residual(&c, &[1.0, 6.0, 11.0], sigma);
        assert!(worst < 0.05, "residual with drag {worst:e}");
    }
}
