//! Rosenbrock-W methods: their description ([`Rosenbrock`]: tableau,
//! tolerances, step-size limits) and per-run state ([`RosenbrockStepper`]).
//!
//! A Rosenbrock-W method is linearly implicit: each step factors
//! `σ I − W`, `σ = 1/(hγ)`, once (`W ≈ ∂f/∂y`, evaluated once per step at
//! its start, see [`OdeSystem::w_support`]) and solves with it once per
//! stage, in the transformed form of Hairer & Wanner II, §IV.7 (eq. 7.4';
//! [`RosenbrockCoefficients`](super::tableau::RosenbrockCoefficients)).
//! No Newton iteration: nothing to converge, which is what makes these
//! methods robust on the tension-only kink `max(0, ·)` of a slack line.
//! The order of a W-method holds for any `W`, so parts of the Jacobian
//! may be left out (the bead chain leaves out drag and contacts).
//!
//! - Methods ([`RosenbrockKind`]): [`ROS34PW2`](super::tableau::ROS34PW2)
//!   (Rang & Angermann 2005), order 3, embedded order 2, a W-method (the
//!   default); [`RODAS4P`](super::tableau::RODAS4P) (Steinebach 1995),
//!   order 4, embedded order 3, whose order 4 needs the exact Jacobian.
//!   Both L-stable and stiffly accurate.
//! - `∂f/∂t` is taken as zero: the systems here do not depend on `t`
//!   explicitly between events (a W-method's order conditions then hold;
//!   RODAS4P's hold for autonomous systems with the exact Jacobian).
//! - Error: the RMS norm of `Σ e_i u_i` scaled by `atol + rtol max(|y|,
//!   |y_new|)`, as DOPRI5's.
//! - Step-size control: Gustafsson's PI controller, `h_new = h · safety ·
//!   err^(−0.7/q) · err_old^(0.4/q)`, `q` = embedded order + 1 (3 for
//!   ROS34PW2, 4 for RODAS4P),
//!   clamped to `[0.2, 6] h`; after a rejection `h · max(0.2, safety ·
//!   err^(−1/q))` and no growth in the next step. A singular `σ I − W` or a
//!   non-finite stage rejects the step with `h / 4`.
//! - Dense output: cubic Hermite on `(y, f)` at both ends (`hermite.rs`);
//!   `f(t_new, y_new)` is the next step's first stage.
//! - Events: located on the dense output exactly as DOPRI5's.
//!
//! Work per step: `s − 1` stage evaluations of `f`, one `f(t_new, y_new)`,
//! one `W` (plus what it costs the system: the bead chain's reel border
//! takes two evaluations of `f` by finite differences while the reel
//! runs), one factorisation per attempt and `s` solves.

use serde::{Deserialize, Serialize};

use super::controller::{error_norm, initial_step, ERR_OLD_INIT};
use super::dopri5::first_non_finite;
use super::events::EventState;
use super::hermite::Hermite;
use super::jacobian::{DenseLu, WSupport};
use super::method::{Method, MethodStepper, StepOutcome};
use super::tableau::{RosenbrockCoefficients, RODAS4P, ROS34PW2};
use super::{IntegrationError, OdeSystem, Stats, Tolerances};

/// Most stages of the tableaux here.
const MAX_STAGES: usize = 6;

/// Which Rosenbrock tableau a [`Rosenbrock`] uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RosenbrockKind {
    /// [`ROS34PW2`](super::tableau::ROS34PW2): 4 stages, order 3(2), a
    /// W-method (its order holds for any `W`).
    #[default]
    Ros34pw2,
    /// [`RODAS4P`](super::tableau::RODAS4P): 6 stages, order 4(3) with the
    /// exact Jacobian (not a W-method).
    Rodas4p,
}

impl RosenbrockKind {
    /// Every tableau.
    pub const ALL: [RosenbrockKind; 2] = [RosenbrockKind::Ros34pw2, RosenbrockKind::Rodas4p];

    /// The tableau's published name, e.g. `"ROS34PW2"`.
    pub fn name(self) -> &'static str {
        match self {
            RosenbrockKind::Ros34pw2 => ROS34PW2.name,
            RosenbrockKind::Rodas4p => RODAS4P.name,
        }
    }

    /// Number of stages (linear solves per step attempt).
    pub fn stages(self) -> usize {
        match self {
            RosenbrockKind::Ros34pw2 => ROS34PW2.stages(),
            RosenbrockKind::Rodas4p => RODAS4P.stages(),
        }
    }

    /// Order of the solution and of the embedded solution.
    pub fn orders(self) -> (u32, u32) {
        match self {
            RosenbrockKind::Ros34pw2 => (ROS34PW2.order, ROS34PW2.embedded_order),
            RosenbrockKind::Rodas4p => (RODAS4P.order, RODAS4P.embedded_order),
        }
    }

    /// The transformed coefficients, with zero stages past
    /// [`RosenbrockKind::stages`].
    fn coefficients(self) -> RosenbrockCoefficients<MAX_STAGES> {
        match self {
            RosenbrockKind::Ros34pw2 => pad(ROS34PW2.transformed()),
            RosenbrockKind::Rodas4p => pad(RODAS4P.transformed()),
        }
    }
}

impl From<RosenbrockKind> for super::MethodKind {
    fn from(k: RosenbrockKind) -> Self {
        match k {
            RosenbrockKind::Ros34pw2 => super::MethodKind::Rosenbrock,
            RosenbrockKind::Rodas4p => super::MethodKind::Rodas4p,
        }
    }
}

/// `c` with zero coefficients for the stages past its own.
fn pad<const S: usize>(c: RosenbrockCoefficients<S>) -> RosenbrockCoefficients<MAX_STAGES> {
    let mut p = RosenbrockCoefficients {
        gamma: c.gamma,
        alpha_sum: [0.0; MAX_STAGES],
        a: [[0.0; MAX_STAGES]; MAX_STAGES],
        c: [[0.0; MAX_STAGES]; MAX_STAGES],
        m: [0.0; MAX_STAGES],
        e: [0.0; MAX_STAGES],
    };
    for i in 0..S {
        p.alpha_sum[i] = c.alpha_sum[i];
        p.m[i] = c.m[i];
        p.e[i] = c.e[i];
        p.a[i][..S].copy_from_slice(&c.a[i]);
        p.c[i][..S].copy_from_slice(&c.c[i]);
    }
    p
}

/// The step-size controller's constants (Gustafsson's PI controller).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Control {
    safety: f64,
    fac_min: f64,
    fac_max: f64,
    /// `1/q`, q = embedded order + 1.
    inv_q: f64,
}

impl Control {
    fn for_kind(kind: RosenbrockKind) -> Self {
        Self {
            safety: 0.9,
            fac_min: 0.2,
            fac_max: 6.0,
            inv_q: 1.0 / (kind.orders().1 + 1) as f64,
        }
    }

    /// Whether `err` is accepted, and the next step size.
    fn accept(&self, err: f64, err_old: f64, h: f64, last_rejected: bool) -> (bool, f64) {
        if !err.is_finite() {
            return (false, 0.25 * h);
        }
        if err <= 1.0 {
            let e = err.max(1e-10);
            let fac = self.safety * e.powf(-0.7 * self.inv_q) * err_old.powf(0.4 * self.inv_q);
            let fac = fac.clamp(self.fac_min, self.fac_max);
            let fac = if last_rejected { fac.min(1.0) } else { fac };
            (true, h * fac)
        } else {
            let fac = (self.safety * err.powf(-self.inv_q)).max(self.fac_min);
            (false, h * fac)
        }
    }
}

/// A Rosenbrock-W method with its run parameters.
///
/// Immutable and cheap to clone; one `Rosenbrock` drives any number of
/// [`RosenbrockStepper`]s. Build with [`Rosenbrock::new`] and the `with_*`
/// methods (each validates its argument).
#[derive(Clone, Debug, PartialEq)]
pub struct Rosenbrock {
    kind: RosenbrockKind,
    rtol: f64,
    atol: f64,
    h_init: Option<f64>,
    h_max: f64,
    h_min: f64,
    max_steps: u64,
}

impl Rosenbrock {
    /// ROS34PW2 (change with [`Rosenbrock::with_kind`]) with tolerances `rtol` (finite, in `[1e-14, 1]`) and `atol`
    /// (finite, `> 0`); no step-size limit, automatic initial step, at most
    /// 10 000 000 step attempts.
    pub fn new(rtol: f64, atol: f64) -> Result<Self, IntegrationError> {
        let tol = Tolerances { rtol, atol };
        tol.validate()?;
        Ok(Self {
            kind: RosenbrockKind::Ros34pw2,
            rtol,
            atol,
            h_init: None,
            h_max: f64::INFINITY,
            h_min: 0.0,
            max_steps: 10_000_000,
        })
    }

    /// Uses tableau `kind`.
    pub fn with_kind(mut self, kind: RosenbrockKind) -> Self {
        self.kind = kind;
        self
    }

    /// Largest step size, s, `> 0` (may be `+inf`, the default).
    pub fn with_h_max(mut self, h_max: f64) -> Result<Self, IntegrationError> {
        if h_max.is_nan() || h_max <= 0.0 {
            return Err(IntegrationError::InvalidParameter {
                name: "h_max",
                value: h_max,
                expected: "> 0 (may be +inf)",
            });
        }
        self.h_max = h_max;
        Ok(self)
    }

    /// Fixed first step size, s (finite, `> 0`).
    pub fn with_h_init(mut self, h0: f64) -> Result<Self, IntegrationError> {
        if !(h0 > 0.0 && h0.is_finite()) {
            return Err(IntegrationError::InvalidParameter {
                name: "h_init",
                value: h0,
                expected: "finite and > 0",
            });
        }
        self.h_init = Some(h0);
        Ok(self)
    }

    /// Smallest step size, s (finite, `>= 0`).
    pub fn with_h_min(mut self, h_min: f64) -> Result<Self, IntegrationError> {
        if !(h_min >= 0.0 && h_min.is_finite()) {
            return Err(IntegrationError::InvalidParameter {
                name: "h_min",
                value: h_min,
                expected: "finite and >= 0",
            });
        }
        self.h_min = h_min;
        Ok(self)
    }

    /// Budget of step attempts per run, `>= 1`.
    pub fn with_max_steps(mut self, n: u64) -> Result<Self, IntegrationError> {
        if n == 0 {
            return Err(IntegrationError::InvalidParameter {
                name: "max_steps",
                value: 0.0,
                expected: ">= 1",
            });
        }
        self.max_steps = n;
        Ok(self)
    }

    /// The tableau in use.
    pub fn kind(&self) -> RosenbrockKind {
        self.kind
    }

    /// Largest step size, s.
    pub fn h_max(&self) -> f64 {
        self.h_max
    }

    /// Budget of step attempts per run.
    pub fn max_steps(&self) -> u64 {
        self.max_steps
    }
}

impl Method for Rosenbrock {
    type Stepper = RosenbrockStepper;

    fn name(&self) -> &'static str {
        self.kind.name()
    }

    fn tolerances(&self) -> Tolerances {
        Tolerances {
            rtol: self.rtol,
            atol: self.atol,
        }
    }

    fn start<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<RosenbrockStepper, IntegrationError> {
        RosenbrockStepper::new(self, sys, t0, y0, t_end)
    }
}

/// One integration run of a [`Rosenbrock`] method. Its calls are those of
/// [`MethodStepper`].
///
/// All memory is allocated in [`RosenbrockStepper::new`] (or when
/// deserialised). The serialised form holds every field that decides the
/// continuation (the point, `f`, the controller memory, the dense output,
/// the events, the counters); the stages and the factorisation are scratch:
/// `W` is evaluated afresh at the start of every step, so a restored run
/// continues bit for bit.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(remote = "Self")]
pub struct RosenbrockStepper {
    kind: RosenbrockKind,
    rtol: f64,
    atol: f64,
    #[serde(with = "unbounded")]
    h_max: f64,
    h_min: f64,
    max_steps: u64,
    n: usize,
    t: f64,
    t_prev: f64,
    t_end: f64,
    h: f64,
    err_old: f64,
    last_rejected: bool,
    f_valid: bool,
    y: Vec<f64>,
    f: Vec<f64>,
    dense: Hermite,
    events: EventState,
    stats: Stats,
    /// Spectral-radius bound of the last `W`, 1/s.
    rho: f64,
    #[serde(skip)]
    scratch: Scratch,
}

use super::dopri5::unbounded;

#[derive(Clone, Debug, Default)]
struct Scratch {
    coef: Option<RosenbrockCoefficients<MAX_STAGES>>,
    control: Option<Control>,
    u: Vec<Vec<f64>>,
    y_stage: Vec<f64>,
    f_stage: Vec<f64>,
    y_new: Vec<f64>,
    f_new: Vec<f64>,
    /// Dense Jacobian and its LU ([`WSupport::Dense`] only).
    jac: Vec<f64>,
    lu: DenseLu,
    support: Option<WSupport>,
}

impl Scratch {
    fn new(kind: RosenbrockKind, n: usize) -> Self {
        Self {
            coef: Some(kind.coefficients()),
            control: Some(Control::for_kind(kind)),
            u: vec![vec![0.0; n]; kind.stages()],
            y_stage: vec![0.0; n],
            f_stage: vec![0.0; n],
            y_new: vec![0.0; n],
            f_new: vec![0.0; n],
            jac: Vec::new(),
            lu: DenseLu::default(),
            support: None,
        }
    }
}

impl Serialize for RosenbrockStepper {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        RosenbrockStepper::serialize(self, s)
    }
}

impl<'de> Deserialize<'de> for RosenbrockStepper {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut s = RosenbrockStepper::deserialize(d)?;
        let n = s.n;
        for (name, len) in [("y", s.y.len()), ("f", s.f.len())] {
            if len != n {
                return Err(serde::de::Error::custom(format!(
                    "Rosenbrock stepper: {name} has {len} components, expected n = {n}"
                )));
            }
        }
        s.dense.check_dim(n).map_err(serde::de::Error::custom)?;
        s.events
            .restore_scratch(n)
            .map_err(serde::de::Error::custom)?;
        s.scratch = Scratch::new(s.kind, n);
        Ok(s)
    }
}

impl RosenbrockStepper {
    /// Starts a run of `method` on `sys` from `(t0, y0)` towards `t_end`
    /// (validations as [`Method::start`]; the system must provide `W`,
    /// [`OdeSystem::w_support`]).
    pub fn new<S: OdeSystem + ?Sized>(
        method: &Rosenbrock,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<Self, IntegrationError> {
        if !(t0.is_finite() && t_end.is_finite() && t_end > t0) {
            return Err(IntegrationError::InvalidInterval { t0, t_end });
        }
        let n = sys.dim();
        if y0.len() != n {
            return Err(IntegrationError::DimensionMismatch {
                expected: n,
                got: y0.len(),
            });
        }
        if let Some(i) = first_non_finite(y0) {
            return Err(IntegrationError::NonFinite {
                t: t0,
                component: sys.component_name(i),
            });
        }
        if sys.w_support() == WSupport::None {
            return Err(IntegrationError::InvalidParameter {
                name: "method",
                value: f64::NAN,
                expected: "a system that provides its Jacobian (OdeSystem::w_support) for a \
                           Rosenbrock-W method",
            });
        }
        let mut s = RosenbrockStepper {
            kind: method.kind,
            rtol: method.rtol,
            atol: method.atol,
            h_max: method.h_max,
            h_min: method.h_min,
            max_steps: method.max_steps,
            n,
            t: t0,
            t_prev: t0,
            t_end,
            h: 0.0,
            err_old: ERR_OLD_INIT,
            last_rejected: false,
            f_valid: false,
            y: y0.to_vec(),
            f: vec![0.0; n],
            dense: Hermite::new(n),
            events: EventState::new(sys.max_events(), n),
            stats: Stats::default(),
            rho: 0.0,
            scratch: Scratch::new(method.kind, n),
        };
        s.dense.set_constant(t0, y0);
        s.events.reset(sys, t0, y0, &mut s.stats)?;
        s.eval_f(sys)?;
        let h = match method.h_init {
            Some(h0) => h0,
            None => {
                let Scratch { y_new, f_new, .. } = &mut s.scratch;
                initial_step(
                    sys,
                    t0,
                    &s.y,
                    &s.f,
                    s.rtol,
                    s.atol,
                    s.h_max,
                    y_new,
                    f_new,
                    &mut s.stats,
                )
            }
        };
        s.h = h.min(s.h_max).max(s.h_min);
        Ok(s)
    }

    /// A stepper for `sys` that has not started: it starts with
    /// [`RosenbrockStepper::adopt`] (automatic switching).
    pub(crate) fn idle<S: OdeSystem + ?Sized>(method: &Rosenbrock, sys: &S) -> Self {
        let n = sys.dim();
        RosenbrockStepper {
            kind: method.kind,
            rtol: method.rtol,
            atol: method.atol,
            h_max: method.h_max,
            h_min: method.h_min,
            max_steps: method.max_steps,
            n,
            t: 0.0,
            t_prev: 0.0,
            t_end: 0.0,
            h: 0.0,
            err_old: ERR_OLD_INIT,
            last_rejected: false,
            f_valid: false,
            y: vec![0.0; n],
            f: vec![0.0; n],
            dense: Hermite::new(n),
            events: EventState::new(sys.max_events(), n),
            stats: Stats::default(),
            rho: 0.0,
            scratch: Scratch::new(method.kind, n),
        }
    }

    /// Continues another method's run from its current point without
    /// evaluating `f` again: `(t, y, f = f(t, y))`, the proposed step `h`,
    /// its event bookkeeping and its end time (used by automatic switching).
    pub(crate) fn adopt(
        &mut self,
        t: f64,
        y: &[f64],
        f: &[f64],
        h: f64,
        t_end: f64,
        events: &EventState,
    ) {
        self.t = t;
        self.t_prev = t;
        self.t_end = t_end;
        self.y.copy_from_slice(y);
        self.f.copy_from_slice(f);
        self.f_valid = true;
        self.h = h.min(self.h_max);
        self.err_old = ERR_OLD_INIT;
        self.last_rejected = false;
        self.dense.set_constant(t, y);
        self.events.clone_from(events);
    }

    /// The event bookkeeping (for automatic switching).
    pub(crate) fn events(&self) -> &EventState {
        &self.events
    }

    /// Whether `f` holds `f(t, y)`.
    pub(crate) fn f_valid(&self) -> bool {
        self.f_valid
    }

    /// The tableau this run uses.
    pub fn kind(&self) -> RosenbrockKind {
        self.kind
    }

    /// The spectral-radius bound of the last `W`, 1/s (0 before the first
    /// step).
    pub fn spectral_radius_bound(&self) -> f64 {
        self.rho
    }

    fn eval_f<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) -> Result<(), IntegrationError> {
        sys.rhs(self.t, &self.y, &mut self.f);
        self.stats.rhs_evals += 1;
        self.f_valid = false;
        if let Some(i) = first_non_finite(&self.f) {
            return Err(IntegrationError::NonFinite {
                t: self.t,
                component: sys.component_name(i),
            });
        }
        self.f_valid = true;
        Ok(())
    }

    /// Evaluates `W` at the current point.
    fn update_w<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) -> Result<(), IntegrationError> {
        let support = *self.scratch.support.get_or_insert_with(|| sys.w_support());
        let unavailable = |_| IntegrationError::InvalidParameter {
            name: "method",
            value: f64::NAN,
            expected: "a system that provides its Jacobian for a Rosenbrock-W method",
        };
        match support {
            WSupport::Dense => {
                let n = self.n;
                let sc = &mut self.scratch;
                if sc.jac.len() != n * n {
                    sc.jac = vec![0.0; n * n];
                    sc.lu = DenseLu::new(n);
                }
                sys.dense_jacobian(self.t, &self.y, &self.f, &mut sc.jac)
                    .map_err(unavailable)?;
                // Gershgorin bound of the spectral radius.
                self.rho = (0..n)
                    .map(|r| sc.jac[r * n..(r + 1) * n].iter().map(|v| v.abs()).sum())
                    .fold(0.0, f64::max);
            }
            WSupport::Own => {
                let u = sys
                    .w_update(self.t, &self.y, &self.f)
                    .map_err(unavailable)?;
                self.stats.rhs_evals += u.rhs_evals;
                self.rho = u.spectral_radius_bound;
            }
            WSupport::None => return Err(unavailable(super::JacobianUnavailable)),
        }
        self.stats.jacobian_evals += 1;
        Ok(())
    }

    /// One trial step of size `h`: the stages, `y_new` and the scaled error
    /// (infinite if `σ I − W` is singular or something is not finite).
    fn attempt<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64) -> f64 {
        let n = self.n;
        let sc = &mut self.scratch;
        let coef = sc.coef.expect("coefficients are set with the scratch");
        let s = self.kind.stages();
        let sigma = 1.0 / (h * coef.gamma);
        let support = sc.support.unwrap_or(WSupport::None);
        let factored = match support {
            WSupport::Dense => sc.lu.factor_shifted(sigma, &sc.jac).is_ok(),
            _ => sys.w_factor(sigma).is_ok(),
        };
        self.stats.factorizations += 1;
        if !factored {
            return f64::INFINITY;
        }
        for i in 0..s {
            // Stage state and f at it (stage 1 is f(t, y)).
            let (done, rest) = sc.u.split_at_mut(i);
            let ui = &mut rest[0];
            if i == 0 {
                ui.copy_from_slice(&self.f);
            } else {
                sc.y_stage.copy_from_slice(&self.y);
                for (j, uj) in done.iter().enumerate() {
                    let a = coef.a[i][j];
                    if a != 0.0 {
                        for (ys, u) in sc.y_stage.iter_mut().zip(uj.iter()) {
                            *ys += a * u;
                        }
                    }
                }
                sys.rhs(t + coef.alpha_sum[i] * h, &sc.y_stage, &mut sc.f_stage);
                self.stats.rhs_evals += 1;
                ui.copy_from_slice(&sc.f_stage);
            }
            for (j, uj) in done.iter().enumerate() {
                let c = coef.c[i][j] / h;
                if c != 0.0 {
                    for (o, u) in ui.iter_mut().zip(uj.iter()) {
                        *o += c * u;
                    }
                }
            }
            match support {
                WSupport::Dense => sc.lu.solve(ui),
                _ => sys.w_solve(ui),
            }
            self.stats.linear_solves += 1;
        }
        sc.y_new.copy_from_slice(&self.y);
        let split = sys.error_norm_split().min(n);
        let mut sums = [0.0; 2];
        for k in 0..n {
            let mut yn = self.y[k];
            let mut e = 0.0;
            for i in 0..s {
                yn += coef.m[i] * sc.u[i][k];
                e += coef.e[i] * sc.u[i][k];
            }
            sc.y_new[k] = yn;
            let sk = self.atol + self.rtol * self.y[k].abs().max(yn.abs());
            sums[usize::from(k >= split)] += (e / sk).powi(2);
        }
        error_norm(sums[0], split, sums[1], n - split)
    }
}

impl MethodStepper for RosenbrockStepper {
    fn step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
    ) -> Result<StepOutcome, IntegrationError> {
        if let Some(index) = self.events.take_pending() {
            return Ok(StepOutcome::Event { index, t: self.t });
        }
        if self.t >= self.t_end {
            return Ok(StepOutcome::Finished);
        }
        if sys.dim() != self.n {
            return Err(IntegrationError::DimensionMismatch {
                expected: self.n,
                got: sys.dim(),
            });
        }
        if !self.f_valid {
            self.eval_f(sys)?;
        }
        self.update_w(sys)?;
        let control = self.scratch.control.expect("set with the scratch");
        let mut non_finite: Option<usize> = None;
        loop {
            let t = self.t;
            let attempts = self.stats.attempts();
            if attempts >= self.max_steps {
                return Err(IntegrationError::MaxSteps { t, steps: attempts });
            }
            let h_prop = self.h.min(self.h_max);
            let limit = (16.0 * f64::EPSILON * t.abs().max(1.0)).max(self.h_min);
            if h_prop.is_nan() || h_prop < limit {
                return Err(match non_finite {
                    Some(i) => IntegrationError::NonFinite {
                        t,
                        component: sys.component_name(i),
                    },
                    None => IntegrationError::StepSizeUnderflow { t, h: h_prop },
                });
            }
            let (h, t_new) = if t + 1.01 * h_prop >= self.t_end {
                (self.t_end - t, self.t_end)
            } else {
                (h_prop, t + h_prop)
            };
            let mut err = self.attempt(sys, t, h);
            if err.is_finite() {
                // f at the new point: the dense output's end slope and the
                // next step's first stage.
                let sc = &mut self.scratch;
                sys.rhs(t_new, &sc.y_new, &mut sc.f_new);
                self.stats.rhs_evals += 1;
                if first_non_finite(&sc.f_new).is_some() {
                    err = f64::INFINITY;
                }
            }
            non_finite = if err.is_finite() {
                None
            } else {
                first_non_finite(&self.scratch.y_new)
                    .or_else(|| first_non_finite(&self.scratch.f_new))
            };
            let (ok, h_next) = control.accept(err, self.err_old, h, self.last_rejected);
            if ok {
                self.stats.accepted += 1;
                self.err_old = err.max(ERR_OLD_INIT);
                self.last_rejected = false;
                let sc = &mut self.scratch;
                self.dense.set(t, h, &self.y, &self.f, &sc.y_new, &sc.f_new);
                std::mem::swap(&mut self.y, &mut sc.y_new);
                std::mem::swap(&mut self.f, &mut sc.f_new);
                self.f_valid = true;
                self.t_prev = t;
                self.t = t_new;
                self.h = h_next.min(self.h_max);
                break;
            }
            self.stats.rejected += 1;
            self.last_rejected = true;
            self.h = h_next;
        }
        let found = self.events.detect(
            sys,
            &self.dense,
            self.t_prev,
            self.t,
            &self.y,
            &mut self.stats,
        );
        if let Some((index, t_ev)) = found {
            if t_ev < self.t {
                self.t = t_ev;
                self.dense.eval(t_ev, &mut self.y);
                self.dense.eval_derivative(t_ev, &mut self.f);
                self.f_valid = false;
            }
            return Ok(StepOutcome::Event { index, t: self.t });
        }
        Ok(if self.t >= self.t_end {
            StepOutcome::Finished
        } else {
            StepOutcome::Accepted
        })
    }

    fn restart<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrationError> {
        if !(t.is_finite() && t <= self.t_end) {
            return Err(IntegrationError::InvalidInterval {
                t0: t,
                t_end: self.t_end,
            });
        }
        for got in [sys.dim(), y.len()] {
            if got != self.n {
                return Err(IntegrationError::DimensionMismatch {
                    expected: self.n,
                    got,
                });
            }
        }
        if let Some(i) = first_non_finite(y) {
            return Err(IntegrationError::NonFinite {
                t,
                component: sys.component_name(i),
            });
        }
        self.events.check_capacity(sys)?;
        if t != self.t {
            self.t_prev = t;
            self.dense.set_constant(t, y);
        }
        self.t = t;
        self.y.copy_from_slice(y);
        self.err_old = ERR_OLD_INIT;
        self.last_rejected = false;
        self.h = self.h.min(self.h_max);
        let remaining = self.t_end - t;
        if remaining > 0.0 {
            self.h = self.h.min(remaining);
        }
        self.events.reset(sys, t, y, &mut self.stats)?;
        self.eval_f(sys)
    }

    fn set_t_end(&mut self, t_end: f64) -> Result<(), IntegrationError> {
        if !(t_end.is_finite() && t_end >= self.t) {
            return Err(IntegrationError::InvalidInterval { t0: self.t, t_end });
        }
        self.t_end = t_end;
        Ok(())
    }

    fn truncate(&mut self, t: f64) -> Result<(), IntegrationError> {
        if !(t >= self.t_prev && t <= self.t) {
            return Err(IntegrationError::InvalidInterval {
                t0: self.t_prev,
                t_end: t,
            });
        }
        if t < self.t {
            self.t = t;
            self.dense.eval(t, &mut self.y);
            self.dense.eval_derivative(t, &mut self.f);
            self.f_valid = false;
        }
        Ok(())
    }

    fn dense_eval(&self, t: f64, out: &mut [f64]) {
        self.dense.eval(t, out);
    }

    fn t(&self) -> f64 {
        self.t
    }

    fn t_prev(&self) -> f64 {
        self.t_prev
    }

    fn t_end(&self) -> f64 {
        self.t_end
    }

    fn y(&self) -> &[f64] {
        &self.y
    }

    fn dydt(&self) -> &[f64] {
        &self.f
    }

    fn h(&self) -> f64 {
        self.h
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}
