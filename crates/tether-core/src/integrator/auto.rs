//! Automatic switching between Dormand–Prince and a Rosenbrock-W method:
//! DOPRI5 while the step is set by accuracy (the snatch, slack phases,
//! events), the Rosenbrock method while DOPRI5 would sit at its stability
//! limit (the taut tow, the short early line of an all-out deployment).
//!
//! # The switching rule
//! - **DOPRI5 → Rosenbrock**: Hairer's stiffness estimate (Hairer &
//!   Wanner II, §IV.2; the `NSTIFF` test of `DOPRI5`) after each accepted
//!   step, `h ρ = h ‖k₇ − k₆‖ / ‖y_new − y₆‖`, an estimate of `|hλ|` for the
//!   dominant eigenvalue. A step whose `h ρ` exceeds
//!   [`Switching::stiff_h_rho`] (2.5, about ¾ of DOPRI5's stability radius
//!   3.3–3.4) counts as stiff; when at least [`Switching::stiff_steps`] (16)
//!   of the last [`Switching::window`] (32) accepted steps were stiff, the
//!   step is set by stability, and the Rosenbrock method takes over. (A
//!   step-size controller at the stability limit makes `h ρ` oscillate about
//!   the boundary, and the estimate jumps where an element goes slack or
//!   taut, so a fraction over a window decides rather than a run of steps:
//!   measured on the nominal drop, Hairer's rule of 15 stiff steps reset by
//!   6 non-stiff ones switched 4.6 s late.) A step DOPRI5's stability guard
//!   rejected ([`Dopri5::with_stability_guard`]) makes the switch at once.
//! - **Rosenbrock → DOPRI5**: after each accepted Rosenbrock step, with
//!   `ρ̂` the system's bound on the spectral radius of `W` (see
//!   [`WUpdate`](super::WUpdate)), DOPRI5 would be stable with the
//!   Rosenbrock's next step `h` if `h ρ̂ < `[`Switching::explicit_h_rho`]
//!   (2.5, inside DOPRI5's region, whose radius is 3.3–3.4); after
//!   [`Switching::explicit_steps`] (10) such steps in a row the accuracy,
//!   not stability, sets the step, and DOPRI5 (5th order, cheaper per step)
//!   takes over.
//! - **At the start of a run**: if DOPRI5's first step times the system's cheap bound on
//!   the spectral radius ([`OdeSystem::stiffness_bound`]; the bead chain's
//!   with every element taut) exceeds [`Switching::restart_h_rho`] (330,
//!   100 × DOPRI5's stability radius), the Rosenbrock method takes the
//!   step. Measured on the all-out deployment from zero line out (100
//!   beads, `h ρ̂ ≈ 7·10⁴` at the start): without it DOPRI5 spends the first
//!   8 ms on 15,400 steps of 2–4·10⁻⁷ s at `h ρ ≈ 1–2`, set by the accuracy
//!   of an undamped transverse ringing (geometric stiffness `T/d` of
//!   elements a few µm long) that its stiffness estimate does not flag,
//!   where ROS34PW2 from the start takes 70 steps (it damps the ringing
//!   before it is resolved). The shipped pop-out runs start at `h ρ̂ ≈ 3.5`
//!   (unchanged; at rtol = atol = 10⁻² ≈ 22). Not after restarts: there
//!   DOPRI5's proposed step grows with the tolerance (the nominal drop at
//!   10⁻² restarts at 0.13 s beyond the threshold, and ROS34PW2 at that
//!   tolerance gives a nonsense snatch load instead of failing loudly).
//! - A switch happens between steps, at the current point, without a
//!   restart: the other method continues from `(t, y, f(t, y))` with the
//!   proposed step, the same event reference signs and the same end time; no extra
//!   evaluation of `f`. A discrete event's restart goes to the active method.
//!
//! The run's work counters are the sum of both methods'; [`AutoStepper`]
//! also reports each method's own ([`AutoStepper::stats_by_method`]) and the
//! simulated time each integrated.

use serde::{Deserialize, Serialize};

use super::dopri5::{Dopri5, Dopri5Stepper};
use super::method::{Method, MethodStepper, StepOutcome};
use super::rosenbrock::{Rosenbrock, RosenbrockKind, RosenbrockStepper};
use super::{IntegrationError, OdeSystem, Stats, Tolerances, WSupport};

/// The thresholds of the switching rule (see the module docs); defaults as
/// documented there.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Switching {
    /// `h ρ` above which a DOPRI5 step counts as stiff.
    pub stiff_h_rho: f64,
    /// Stiff DOPRI5 steps among the last [`Switching::window`] that make
    /// the switch to the Rosenbrock method.
    pub stiff_steps: u32,
    /// Number of recent DOPRI5 steps looked at (at most 64).
    pub window: u32,
    /// `h ρ̂` below which a Rosenbrock step would be stable for DOPRI5.
    pub explicit_h_rho: f64,
    /// Such Rosenbrock steps in a row that make the switch back.
    pub explicit_steps: u32,
    /// At the start, `h ρ̂` (DOPRI5's first step times the system's
    /// [`OdeSystem::stiffness_bound`]) above which the Rosenbrock method
    /// takes the first step (`+inf`: never).
    #[serde(default = "default_restart_h_rho")]
    pub restart_h_rho: f64,
}

fn default_restart_h_rho() -> f64 {
    330.0
}

impl Default for Switching {
    fn default() -> Self {
        Self {
            stiff_h_rho: 2.5,
            stiff_steps: 16,
            window: 32,
            explicit_h_rho: 2.5,
            explicit_steps: 10,
            restart_h_rho: default_restart_h_rho(),
        }
    }
}

/// DOPRI5 and a Rosenbrock-W method with automatic switching.
#[derive(Clone, Debug, PartialEq)]
pub struct Auto {
    /// The explicit method (its tolerances are the run's).
    pub dopri5: Dopri5,
    /// The stiff method.
    pub rosenbrock: Rosenbrock,
    /// The switching rule.
    pub switching: Switching,
}

impl Auto {
    /// Both methods with tolerances `rtol`, `atol` and the default rule.
    pub fn new(rtol: f64, atol: f64) -> Result<Self, IntegrationError> {
        Ok(Self {
            dopri5: Dopri5::new(rtol, atol)?,
            rosenbrock: Rosenbrock::new(rtol, atol)?,
            switching: Switching::default(),
        })
    }
}

impl Method for Auto {
    type Stepper = AutoStepper;

    fn name(&self) -> &'static str {
        "auto"
    }

    fn tolerances(&self) -> Tolerances {
        self.dopri5.tolerances()
    }

    fn start<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<AutoStepper, IntegrationError> {
        let d = self.dopri5.start(sys, t0, y0, t_end)?;
        let mut a = AutoStepper {
            kind: self.rosenbrock.kind(),
            switching: self.switching,
            max_steps: self.dopri5.max_steps(),
            stiff: sys.w_support() != WSupport::None,
            active: Active::Dopri5,
            d,
            r: None,
            recent: 0,
            seen: 0,
            explicit_count: 0,
            switches: 0,
            time_s: [0.0; 2],
        };
        a.stiff_start(sys, t0, y0)?;
        Ok(a)
    }
}

/// Which method an [`AutoStepper`] is using.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Active {
    /// Dormand–Prince 5(4).
    Dopri5,
    /// The Rosenbrock-W method.
    Rosenbrock,
}

/// A run with automatic switching: both methods' states and the switching
/// rule's memory. Serialisable; a restored run continues bit for bit.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AutoStepper {
    kind: RosenbrockKind,
    switching: Switching,
    max_steps: u64,
    /// Whether the system provides `W` (else DOPRI5 only).
    stiff: bool,
    active: Active,
    d: Dopri5Stepper,
    /// Created at the first switch.
    r: Option<RosenbrockStepper>,
    /// The last DOPRI5 steps, bit k = 1 if the k-th most recent was stiff.
    recent: u64,
    /// DOPRI5 steps since the last switch (at most the window).
    seen: u32,
    explicit_count: u32,
    switches: u64,
    /// Simulated time integrated by each method, s.
    time_s: [f64; 2],
}

impl AutoStepper {
    /// The method in use now.
    pub fn active(&self) -> Active {
        self.active
    }

    /// Stiff steps among the last `window` DOPRI5 steps.
    fn recent_stiff(&self) -> u32 {
        let w = self.switching.window.min(64);
        let mask = if w >= 64 { u64::MAX } else { (1u64 << w) - 1 };
        (self.recent & mask).count_ones()
    }

    /// Number of switches so far.
    pub fn switches(&self) -> u64 {
        self.switches
    }

    /// Each method's work counters: (DOPRI5, Rosenbrock).
    pub fn stats_by_method(&self) -> (Stats, Stats) {
        (
            self.d.stats(),
            self.r.as_ref().map(|r| r.stats()).unwrap_or_default(),
        )
    }

    /// Simulated time each method integrated, s: (DOPRI5, Rosenbrock).
    pub fn time_by_method_s(&self) -> (f64, f64) {
        (self.time_s[0], self.time_s[1])
    }

    /// At the start of a run: the Rosenbrock method takes over at once if
    /// DOPRI5's first step is far beyond its stability limit by the
    /// system's bound ([`Switching::restart_h_rho`]).
    fn stiff_start<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrationError> {
        if self.active != Active::Dopri5 || !self.stiff || !self.d.f_valid() {
            return Ok(());
        }
        let bound = sys.stiffness_bound(t, y).unwrap_or(0.0);
        if self.d.h() * bound > self.switching.restart_h_rho {
            self.switch_to_rosenbrock(sys)?;
        }
        Ok(())
    }

    /// Switches to the Rosenbrock method at the current DOPRI5 point.
    fn switch_to_rosenbrock<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
    ) -> Result<(), IntegrationError> {
        let (t, h, t_end) = (self.d.t(), self.d.h(), self.d.t_end());
        if self.r.is_none() {
            let tol = self.d.tolerances();
            let m = Rosenbrock::new(tol.rtol, tol.atol)?
                .with_kind(self.kind)
                .with_max_steps(self.max_steps)?
                .with_h_max(self.d.h_max())?;
            self.r = Some(RosenbrockStepper::idle(&m, sys));
        }
        let r = self.r.as_mut().expect("just created");
        r.adopt(t, self.d.y(), self.d.dydt(), h, t_end, self.d.events());
        self.active = Active::Rosenbrock;
        self.switches += 1;
        self.explicit_count = 0;
        Ok(())
    }

    fn switch_to_dopri5(&mut self) {
        let r = self.r.as_ref().expect("active");
        let (t, h, t_end) = (r.t(), r.h(), r.t_end());
        self.d.adopt(t, r.y(), r.dydt(), h, t_end, r.events());
        self.active = Active::Dopri5;
        self.switches += 1;
        self.recent = 0;
        self.seen = 0;
    }
}

/// Evaluates `$e` with `$s` bound to the active stepper.
macro_rules! active {
    ($self:expr, $s:ident => $e:expr) => {
        match $self.active {
            Active::Dopri5 => {
                let $s = &$self.d;
                $e
            }
            Active::Rosenbrock => {
                let $s = $self.r.as_ref().expect("created at the switch");
                $e
            }
        }
    };
}

impl MethodStepper for AutoStepper {
    fn step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
    ) -> Result<StepOutcome, IntegrationError> {
        let total = self.stats().attempts();
        if total >= self.max_steps {
            return Err(IntegrationError::MaxSteps {
                t: self.t(),
                steps: total,
            });
        }
        // Switch between steps, where f(t, y) is known.
        let sw = self.switching;
        match self.active {
            Active::Dopri5
                if self.stiff
                    && self.seen >= sw.window
                    && self.recent_stiff() >= sw.stiff_steps
                    && self.d.f_valid() =>
            {
                self.switch_to_rosenbrock(sys)?
            }
            Active::Rosenbrock
                if self.explicit_count >= sw.explicit_steps
                    && self.r.as_ref().is_some_and(|r| r.f_valid()) =>
            {
                self.switch_to_dopri5()
            }
            _ => {}
        }
        let t0 = self.t();
        let out = match self.active {
            Active::Dopri5 => {
                let guarded = self.d.stats().stability_limited;
                let out = self.d.step(sys)?;
                if self.d.stats().stability_limited > guarded {
                    // The stability guard acted: stiff for certain.
                    self.recent = u64::MAX;
                    self.seen = 64;
                }
                if out != StepOutcome::Finished {
                    let stiff = self.d.h_rho() > sw.stiff_h_rho;
                    self.recent = (self.recent << 1) | stiff as u64;
                    self.seen = (self.seen + 1).min(64);
                }
                out
            }
            Active::Rosenbrock => {
                let r = self.r.as_mut().expect("active");
                let out = r.step(sys)?;
                if out != StepOutcome::Finished {
                    if r.h() * r.spectral_radius_bound() < sw.explicit_h_rho {
                        self.explicit_count += 1;
                    } else {
                        self.explicit_count = 0;
                    }
                }
                out
            }
        };
        let i = self.active as usize;
        self.time_s[i] += self.t() - t0;
        Ok(out)
    }

    fn restart<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrationError> {
        match self.active {
            Active::Dopri5 => self.d.restart(sys, t, y),
            Active::Rosenbrock => self.r.as_mut().expect("active").restart(sys, t, y),
        }
    }

    fn set_t_end(&mut self, t_end: f64) -> Result<(), IntegrationError> {
        self.d.set_t_end(t_end)?;
        if let Some(r) = self.r.as_mut() {
            r.set_t_end(t_end.max(r.t()))?;
        }
        Ok(())
    }

    fn truncate(&mut self, t: f64) -> Result<(), IntegrationError> {
        match self.active {
            Active::Dopri5 => self.d.truncate(t),
            Active::Rosenbrock => self.r.as_mut().expect("active").truncate(t),
        }
    }

    fn dense_eval(&self, t: f64, out: &mut [f64]) {
        active!(self, s => s.dense_eval(t, out))
    }

    fn t(&self) -> f64 {
        active!(self, s => s.t())
    }

    fn t_prev(&self) -> f64 {
        active!(self, s => s.t_prev())
    }

    fn t_end(&self) -> f64 {
        active!(self, s => s.t_end())
    }

    fn y(&self) -> &[f64] {
        active!(self, s => s.y())
    }

    fn dydt(&self) -> &[f64] {
        active!(self, s => s.dydt())
    }

    fn h(&self) -> f64 {
        active!(self, s => s.h())
    }

    fn stats(&self) -> Stats {
        let (mut a, b) = self.stats_by_method();
        a.merge(&b);
        a
    }
}
