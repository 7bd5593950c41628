//! Event functions: sign-change detection and root location on the dense
//! output.

use serde::{Deserialize, Serialize};

use super::{IntegrationError, OdeSystem, Stats};

/// The dense output of a method's last step, as the event search needs it.
pub(crate) trait Interpolant {
    /// Writes the interpolated state at `t` (s) into `out`.
    fn eval(&self, t: f64, out: &mut [f64]);
}

/// Which sign changes of an event function `g` fire the event.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Direction {
    /// `g` goes from `< 0` to `>= 0`.
    Rising,
    /// `g` goes from `> 0` to `<= 0`.
    Falling,
    /// Either of the above.
    Either,
}

impl Direction {
    /// Whether going from `g_start` to `g_end` is a sign change in this
    /// direction. A start exactly on `g = 0` never counts, so a state left
    /// on the switching surface does not re-fire; NaN never counts.
    pub fn crossed(self, g_start: f64, g_end: f64) -> bool {
        let rising = g_start < 0.0 && g_end >= 0.0;
        let falling = g_start > 0.0 && g_end <= 0.0;
        match self {
            Direction::Rising => rising,
            Direction::Falling => falling,
            Direction::Either => rising || falling,
        }
    }
}

/// Locates a sign change of a scalar function on `[t_a, t_b]` by the Illinois
/// variant of regula falsi, with a bisection step whenever the bracket fails
/// to halve over two iterations.
///
/// Invariant: `t_a` has not crossed (relative to `g_start`, in `dir`) and
/// `t_b` has. Returns the right end of the final bracket, i.e. a time at
/// which the crossing has happened, within `tol` of the left end.
#[allow(clippy::too_many_arguments)]
pub(crate) fn locate_root(
    mut t_a: f64,
    mut g_a: f64,
    mut t_b: f64,
    mut g_b: f64,
    g_start: f64,
    dir: Direction,
    tol: f64,
    mut g: impl FnMut(f64) -> f64,
) -> f64 {
    // -1: a moved last, +1: b moved last.
    let mut side = 0i8;
    let mut width_before = t_b - t_a;
    for iter in 0..200 {
        let width = t_b - t_a;
        if width.is_nan() || width <= tol {
            break;
        }
        let bisect = iter % 2 == 0 && iter > 0 && width > 0.5 * width_before;
        if iter % 2 == 0 {
            width_before = width;
        }
        let secant = t_b - g_b * (t_b - t_a) / (g_b - g_a);
        let mut t_m = if bisect || !secant.is_finite() {
            0.5 * (t_a + t_b)
        } else {
            secant
        };
        // Keep the trial point strictly inside so that the bracket shrinks.
        t_m = t_m.max(t_a + 0.25 * tol).min(t_b - 0.25 * tol);
        let g_m = g(t_m);
        if dir.crossed(g_start, g_m) {
            t_b = t_m;
            g_b = g_m;
            if side == 1 {
                g_a *= 0.5;
            }
            side = 1;
        } else {
            t_a = t_m;
            g_a = g_m;
            if side == -1 {
                g_b *= 0.5;
            }
            side = -1;
        }
    }
    t_b
}

/// Event bookkeeping of a stepper: reference signs, scratch buffers (all
/// sized once) and events found but not yet reported. The scratch is not
/// serialised ([`EventState::restore_scratch`] allocates it again).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct EventState {
    /// Active event functions now.
    n: usize,
    /// Capacity, `OdeSystem::max_events()` at construction.
    max: usize,
    /// Values at the start of the current step (the reference signs).
    g_prev: Vec<f64>,
    /// Values at the right end of the current search interval.
    #[serde(skip)]
    g_hi: Vec<f64>,
    /// Values just after the start of the step, for events that start
    /// exactly on `g = 0`.
    #[serde(skip)]
    g_probe: Vec<f64>,
    /// Scratch for trial evaluations.
    #[serde(skip)]
    g_tmp: Vec<f64>,
    /// Interpolated state at trial times.
    #[serde(skip)]
    y_ev: Vec<f64>,
    /// Events that crossed at the reported event time but were not reported.
    pending: Vec<bool>,
}

/// Root tolerance at time `t`: `1e-12 * max(1, |t|)`.
fn root_tol(t: f64) -> f64 {
    1e-12 * t.abs().max(1.0)
}

impl EventState {
    /// Buffers for up to `max` events on a system of dimension `dim`.
    pub(crate) fn new(max: usize, dim: usize) -> Self {
        Self {
            n: 0,
            max,
            g_prev: vec![0.0; max],
            g_hi: vec![0.0; max],
            g_probe: vec![0.0; max],
            g_tmp: vec![0.0; max],
            y_ev: vec![0.0; dim],
            pending: vec![false; max],
        }
    }

    /// Checks a deserialised state and allocates its scratch for a system
    /// of dimension `dim`.
    pub(crate) fn restore_scratch(&mut self, dim: usize) -> Result<(), String> {
        let max = self.max;
        if self.n > max || self.g_prev.len() != max || self.pending.len() != max {
            return Err(format!(
                "event state: {} active of {max}, with {} reference values and {} pending flags",
                self.n,
                self.g_prev.len(),
                self.pending.len()
            ));
        }
        self.g_hi = vec![0.0; max];
        self.g_probe = vec![0.0; max];
        self.g_tmp = vec![0.0; max];
        self.y_ev = vec![0.0; dim];
        Ok(())
    }

    /// Re-reads the number of active events and takes the values at `(t, y)`
    /// as the new reference signs; forgets pending events.
    pub(crate) fn reset<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<(), IntegrationError> {
        let n = self.check_capacity(sys)?;
        self.n = n;
        self.pending.iter_mut().for_each(|p| *p = false);
        if n > 0 {
            sys.events(t, y, &mut self.g_prev[..n]);
            stats.event_evals += 1;
        }
        Ok(())
    }

    /// Returns `sys.n_events()` if it fits the buffers.
    pub(crate) fn check_capacity<S: OdeSystem + ?Sized>(
        &self,
        sys: &S,
    ) -> Result<usize, IntegrationError> {
        let n = sys.n_events();
        if n > self.max {
            return Err(IntegrationError::InvalidParameter {
                name: "n_events",
                value: n as f64,
                expected:
                    "at most OdeSystem::max_events() as reported when the Stepper was created",
            });
        }
        Ok(n)
    }

    /// Takes the lowest-indexed pending event, if any.
    pub(crate) fn take_pending(&mut self) -> Option<usize> {
        let i = self.pending[..self.n].iter().position(|&p| p)?;
        self.pending[i] = false;
        Some(i)
    }

    /// After an accepted step from `t_prev` to `(t_new, y_new)` with dense
    /// output `dense`: finds the earliest event that fired in the step, if
    /// any, and returns `(index, t_event)`. Updates the reference signs to
    /// the values at the returned time (or at `t_new`), and marks other
    /// events that have also crossed by then as pending.
    ///
    /// An event whose reference value is exactly 0 takes its reference sign
    /// from a probe just after the start, `t_prev + 1e-12 max(1, |t|)`, so
    /// that leaving the surface `g = 0` (e.g. a bounce restarted on the
    /// ground) is not a crossing but coming back to it is. Events within the
    /// root tolerance of the earliest one count as simultaneous: the lowest
    /// index is returned, the others stay pending.
    pub(crate) fn detect<S: OdeSystem + ?Sized, D: Interpolant>(
        &mut self,
        sys: &mut S,
        dense: &D,
        t_prev: f64,
        t_new: f64,
        y_new: &[f64],
        stats: &mut Stats,
    ) -> Option<(usize, f64)> {
        let n = self.n;
        if n == 0 {
            return None;
        }
        sys.events(t_new, y_new, &mut self.g_hi[..n]);
        stats.event_evals += 1;
        let t_probe = t_prev + root_tol(t_prev).min(0.5 * (t_new - t_prev));
        let mut probed = false;
        let mut t_hi = t_new;
        let mut best: Option<usize> = None;
        for i in 0..n {
            let dir = sys.event_direction(i);
            let (mut t_a, mut g_a) = (t_prev, self.g_prev[i]);
            if g_a == 0.0 {
                if !probed {
                    dense.eval(t_probe, &mut self.y_ev);
                    sys.events(t_probe, &self.y_ev, &mut self.g_probe[..n]);
                    stats.event_evals += 1;
                    probed = true;
                }
                (t_a, g_a) = (t_probe, self.g_probe[i]);
            }
            if t_a >= t_hi || !dir.crossed(g_a, self.g_hi[i]) {
                continue;
            }
            let tol = root_tol(t_hi);
            let (g_tmp, y_ev) = (&mut self.g_tmp[..n], &mut self.y_ev);
            let sys_ref = &mut *sys;
            let mut evals = 0u64;
            let t_root = locate_root(t_a, g_a, t_hi, self.g_hi[i], g_a, dir, tol, |t| {
                dense.eval(t, y_ev);
                sys_ref.events(t, y_ev, g_tmp);
                evals += 1;
                g_tmp[i]
            });
            stats.event_evals += evals;
            // A root within the tolerance of the current earliest one is
            // simultaneous with it (and pending); only a clearly earlier one
            // takes over.
            if best.is_some() && t_root >= t_hi - tol {
                continue;
            }
            if t_root < t_hi {
                // Values of all events at the new right end.
                dense.eval(t_root, &mut self.y_ev);
                sys.events(t_root, &self.y_ev, &mut self.g_hi[..n]);
                stats.event_evals += 1;
                t_hi = t_root;
            }
            best = Some(i);
        }
        let Some(best) = best else {
            self.g_prev[..n].copy_from_slice(&self.g_hi[..n]);
            return None;
        };
        for j in 0..n {
            let g0 = if self.g_prev[j] == 0.0 && probed {
                self.g_probe[j]
            } else {
                self.g_prev[j]
            };
            self.pending[j] = j != best && sys.event_direction(j).crossed(g0, self.g_hi[j]);
        }
        self.g_prev[..n].copy_from_slice(&self.g_hi[..n]);
        Some((best, t_hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossed_respects_direction_and_zero_start() {
        use Direction::*;
        assert!(Rising.crossed(-1.0, 0.0));
        assert!(Rising.crossed(-1.0, 2.0));
        assert!(!Rising.crossed(1.0, -1.0));
        assert!(!Rising.crossed(0.0, 1.0));
        assert!(Falling.crossed(1.0, 0.0));
        assert!(Falling.crossed(1.0, -3.0));
        assert!(!Falling.crossed(-1.0, 1.0));
        assert!(!Falling.crossed(0.0, -1.0));
        assert!(Either.crossed(1.0, -1.0) && Either.crossed(-1.0, 1.0));
        assert!(!Either.crossed(0.0, 1.0) && !Either.crossed(0.0, -1.0));
        assert!(!Either.crossed(f64::NAN, 1.0) && !Either.crossed(-1.0, f64::NAN));
    }

    #[test]
    fn illinois_finds_roots_to_tolerance() {
        let tol = 1e-12;
        // Strongly curved function: plain regula falsi would stall.
        let f = |t: f64| t.powi(5) - 0.3;
        let root = 0.3f64.powf(0.2);
        let mut calls = 0;
        let t = locate_root(
            0.0,
            f(0.0),
            1.0,
            f(1.0),
            f(0.0),
            Direction::Rising,
            tol,
            |t| {
                calls += 1;
                f(t)
            },
        );
        assert!(
            t >= root - 1e-15 && t - root <= tol,
            "t = {t}, root = {root}"
        );
        assert!(f(t) >= 0.0);
        assert!(calls < 40, "{calls} calls");

        let g = |t: f64| t.cos();
        let t = locate_root(1.0, g(1.0), 2.0, g(2.0), g(1.0), Direction::Falling, tol, g);
        assert!((t - std::f64::consts::FRAC_PI_2).abs() <= tol);
    }

    #[test]
    fn root_at_bracket_end_and_nan_do_not_loop() {
        let t = locate_root(0.0, -1.0, 1.0, 0.0, -1.0, Direction::Rising, 1e-12, |t| {
            t - 1.0
        });
        assert!((t - 1.0).abs() <= 1e-12);
        let t = locate_root(0.0, -1.0, 1.0, 1.0, -1.0, Direction::Rising, 1e-12, |_| {
            f64::NAN
        });
        assert!(t.is_finite() && t <= 1.0);
    }
}
