//! Step-size selection: Hairer's PI controller of DOPRI5 and the initial-step
//! heuristic `HINIT`.
//!
//! Reference: Hairer, Nørsett & Wanner, *Solving ODEs I*, 2nd ed., §II.4
//! (automatic step size control, starting step size) and the Fortran code
//! `DOPRI5` (PI stabilisation after Gustafsson, §IV.2 of volume II).

use serde::{Deserialize, Serialize};

use super::{IntegrationError, OdeSystem, Stats};

/// Error memory before the first accepted step (Hairer's `FACOLD = 1e-4`).
pub(crate) const ERR_OLD_INIT: f64 = 1e-4;

/// Hairer's PI step-size controller for DOPRI5.
///
/// With the scaled error norm `err` of a step of size `h` and the error
/// `err_old` of the previous accepted step, the new step is
/// `h_new = h * safety / (err^alpha * err_old^-beta)` with
/// `alpha = 0.2 - 0.75 beta`, the ratio `h_new / h` clamped to
/// `[fac_min, fac_max]`. A rejected step uses the plain (I) controller,
/// `h_new = h * max(fac_min, safety / err^alpha)`, and the step after a
/// rejection may not grow.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PiController {
    /// Safety factor on the optimal step, in `(0, 1]` (default 0.9).
    pub safety: f64,
    /// Smallest ratio `h_new / h`, in `(0, 1)` (default 0.2).
    pub fac_min: f64,
    /// Largest ratio `h_new / h`, finite and `> 1` (default 10).
    pub fac_max: f64,
    /// Weight of the previous error (PI term), in `[0, 0.2]` (default 0.04;
    /// 0 gives the classical I controller).
    pub beta: f64,
}

impl Default for PiController {
    fn default() -> Self {
        Self {
            safety: 0.9,
            fac_min: 0.2,
            fac_max: 10.0,
            beta: 0.04,
        }
    }
}

fn invalid(name: &'static str, value: f64, expected: &'static str) -> IntegrationError {
    IntegrationError::InvalidParameter {
        name,
        value,
        expected,
    }
}

impl PiController {
    /// Exponent of the current error, `alpha = 0.2 - 0.75 beta`.
    pub fn alpha(&self) -> f64 {
        0.2 - 0.75 * self.beta
    }

    /// Checks that every field is in its documented range.
    pub fn validate(&self) -> Result<(), IntegrationError> {
        if !(self.safety > 0.0 && self.safety <= 1.0) {
            return Err(invalid("safety", self.safety, "in (0, 1]"));
        }
        if !(self.fac_min > 0.0 && self.fac_min < 1.0) {
            return Err(invalid("fac_min", self.fac_min, "in (0, 1)"));
        }
        if !(self.fac_max > 1.0 && self.fac_max.is_finite()) {
            return Err(invalid("fac_max", self.fac_max, "finite and > 1"));
        }
        if !(0.0..=0.2).contains(&self.beta) {
            return Err(invalid("beta", self.beta, "in [0, 0.2]"));
        }
        Ok(())
    }

    /// Given the scaled error norm `err` of a step of size `h` and the previous
    /// accepted error (`err_old`, initially 1e-4), returns (accepted?, next h).
    /// After a rejection the step may not grow.
    ///
    /// A NaN or infinite `err` (a non-finite trial) is a rejection with the
    /// largest allowed shrink, `h * fac_min`.
    pub fn accept(&self, err: f64, err_old: f64, h: f64, last_rejected: bool) -> (bool, f64) {
        if !err.is_finite() {
            return (false, h * self.fac_min);
        }
        let fac11 = err.max(0.0).powf(self.alpha());
        if err <= 1.0 {
            // `fac` is h / h_new, as in Hairer's code.
            let fac = fac11 / err_old.max(ERR_OLD_INIT).powf(self.beta) / self.safety;
            let fac = fac.max(1.0 / self.fac_max).min(1.0 / self.fac_min);
            let mut h_new = h / fac;
            if last_rejected {
                h_new = h_new.min(h);
            }
            (true, h_new)
        } else {
            (false, h / (fac11 / self.safety).min(1.0 / self.fac_min))
        }
    }
}

/// The scaled error norm of a step from the sums of squared scaled errors
/// of the two groups of [`OdeSystem::error_norm_split`]: `sum_a` over the
/// `n_a` components of the first (translational) group and `sum_b` over
/// the `n_b` of the second (rotational). Every component's squared error
/// counts as in Hairer's RMS, but the mean is over the first group's
/// components only, `√((sum_a + sum_b) / n_a)`: components whose error is
/// zero leave the norm exactly as without them, and adding them does not
/// loosen the control of the others (as counting them in the mean would).
/// With `n_b = 0` this is Hairer's RMS `√(sum_a / n_a)`, bit for bit. The
/// RMS of the second group alone if the first is empty; 0 for an empty
/// state.
#[inline]
pub(crate) fn error_norm(sum_a: f64, n_a: usize, sum_b: f64, n_b: usize) -> f64 {
    if n_a > 0 {
        ((sum_a + sum_b) / n_a as f64).sqrt()
    } else if n_b > 0 {
        (sum_b / n_b as f64).sqrt()
    } else {
        0.0
    }
}

/// Hairer's `HINIT` starting step for a method of order 5: from the sizes of
/// `y0`, `f0` and a second-derivative estimate from one explicit Euler step
/// (one RHS evaluation, counted in `stats`), chooses `h` such that
/// `h^5 max(|f0|, |y''|) = 0.01` (norms weighted by `atol + rtol |y0|`), but
/// at most `100 h_euler` and `h_max`.
///
/// With two error-norm groups ([`OdeSystem::error_norm_split`]) each group
/// is sized on its own (weighted 2-norms over its components): the Euler
/// trial step is the smallest `0.01 |y0|_g / |f0|_g` of the groups whose
/// `f0` is not zero, and `max(|f0|, |y''|)` the largest over the groups. A
/// group that does not move (`f0 = 0` and `y'' = 0`) asks for nothing, so
/// the step is the one of the other group alone, bit for bit.
#[allow(clippy::too_many_arguments)]
pub(crate) fn initial_step<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    f0: &[f64],
    rtol: f64,
    atol: f64,
    h_max: f64,
    y1: &mut [f64],
    f1: &mut [f64],
    stats: &mut Stats,
) -> f64 {
    let n = y0.len();
    let split = sys.error_norm_split().min(n);
    let groups = [0..split, split..n];
    let sk = |y: f64| atol + rtol * y.abs();
    let mut dnf = [0.0; 2];
    let mut ask: Option<f64> = None;
    for (g, range) in groups.iter().enumerate() {
        if range.is_empty() {
            continue;
        }
        let mut dny = 0.0;
        for (&y, &f) in y0[range.clone()].iter().zip(&f0[range.clone()]) {
            dnf[g] += (f / sk(y)).powi(2);
            dny += (y / sk(y)).powi(2);
        }
        let h_g = if dnf[g] <= 1e-10 {
            continue;
        } else if dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf[g]).sqrt() * 0.01
        };
        ask = Some(ask.map_or(h_g, |h: f64| h.min(h_g)));
    }
    let mut h = ask.unwrap_or(1e-6);
    h = h.min(h_max);
    for ((y1, &y), &f) in y1.iter_mut().zip(y0).zip(f0) {
        *y1 = y + h * f;
    }
    sys.rhs(t0 + h, y1, f1);
    stats.rhs_evals += 1;
    let mut der12: f64 = 0.0;
    for (g, range) in groups.iter().enumerate() {
        if range.is_empty() {
            continue;
        }
        let mut der2 = 0.0;
        for ((&a, &b), &y) in f1[range.clone()]
            .iter()
            .zip(&f0[range.clone()])
            .zip(&y0[range.clone()])
        {
            der2 += ((a - b) / sk(y)).powi(2);
        }
        let der2: f64 = der2.sqrt() / h;
        // f64::max ignores a NaN der2 (non-finite trial).
        der12 = der12.max(der2.abs().max(dnf[g].sqrt()));
    }
    let h1 = if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / 5.0)
    };
    let h = (100.0 * h).min(h1).min(h_max);
    if h.is_finite() && h > 0.0 {
        h
    } else {
        1e-6f64.min(h_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const H: f64 = 0.1;

    /// `y' = -1000 y` for the first `moving` components (fast, so that
    /// `HINIT`'s first trial `0.01 |y0| / |f0|` sets the step), `y' = 0` for
    /// the rest
    /// (a second error-norm group from `split`).
    struct Groups {
        moving: usize,
        n: usize,
        split: usize,
    }

    impl OdeSystem for Groups {
        fn dim(&self) -> usize {
            self.n
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
            for (k, (d, y)) in dydt.iter_mut().zip(y).enumerate() {
                *d = if k < self.moving { -1000.0 * y } else { 0.0 };
            }
        }
        fn error_norm_split(&self) -> usize {
            self.split
        }
    }

    /// Components that do not move, in a second group, leave the error
    /// norm and the initial step exactly as without them; in the first
    /// group (Hairer's single RMS) they would not.
    #[test]
    fn a_resting_second_group_changes_nothing() {
        let (sum, n) = (0.37, 5);
        let rms = (sum / n as f64).sqrt();
        assert_eq!(error_norm(sum, n, 0.0, 0).to_bits(), rms.to_bits());
        assert_eq!(error_norm(sum, n, 0.0, 7).to_bits(), rms.to_bits());
        assert!(error_norm(sum, n, 0.1, 7) > rms);
        assert!((error_norm(0.0, 0, 0.28, 7) - 0.2).abs() < 1e-15);
        assert_eq!(error_norm(0.0, 0, 0.0, 0), 0.0);
        assert!(error_norm(f64::NAN, n, 0.0, 7).is_nan());
        assert!(error_norm(sum, n, f64::NAN, 7).is_nan());

        let hinit = |mut sys: Groups| {
            let y0: Vec<f64> = (0..sys.n).map(|k| 1.0 + k as f64).collect();
            let mut f0 = vec![0.0; sys.n];
            sys.rhs(0.0, &y0, &mut f0);
            let (mut y1, mut f1) = (vec![0.0; sys.n], vec![0.0; sys.n]);
            let mut stats = Stats::default();
            initial_step(
                &mut sys, 0.0, &y0, &f0, 1e-6, 1e-6, 1.0, &mut y1, &mut f1, &mut stats,
            )
        };
        let alone = hinit(Groups {
            moving: 3,
            n: 3,
            split: 3,
        });
        let grouped = hinit(Groups {
            moving: 3,
            n: 10,
            split: 3,
        });
        let mixed = hinit(Groups {
            moving: 3,
            n: 10,
            split: 10,
        });
        assert_eq!(alone.to_bits(), grouped.to_bits());
        assert_ne!(alone.to_bits(), mixed.to_bits());
    }

    #[test]
    fn defaults_are_hairers() {
        let c = PiController::default();
        assert_eq!(
            (c.safety, c.fac_min, c.fac_max, c.beta),
            (0.9, 0.2, 10.0, 0.04)
        );
        assert!((c.alpha() - 0.17).abs() < 1e-15);
        assert!(c.validate().is_ok());
    }

    #[test]
    fn accepts_err_at_most_one_and_rejects_above() {
        let c = PiController::default();
        assert!(c.accept(0.5, ERR_OLD_INIT, H, false).0);
        assert!(c.accept(1.0, ERR_OLD_INIT, H, false).0);
        let (ok, h) = c.accept(1.0 + 1e-12, ERR_OLD_INIT, H, false);
        assert!(!ok && h < H);
        let (ok, h) = c.accept(f64::NAN, 0.5, H, false);
        assert!(!ok && (h - 0.2 * H).abs() < 1e-15);
        let (ok, h) = c.accept(f64::INFINITY, 0.5, H, false);
        assert!(!ok && (h - 0.2 * H).abs() < 1e-15);
    }

    #[test]
    fn growth_is_clamped_to_fac_max() {
        let c = PiController::default();
        let (ok, h) = c.accept(0.0, ERR_OLD_INIT, H, false);
        assert!(ok);
        assert!((h - 10.0 * H).abs() < 1e-12);
        let (_, h) = c.accept(1e-30, 1.0, H, false);
        assert!(h <= 10.0 * H * (1.0 + 1e-15));
    }

    #[test]
    fn no_growth_after_rejection() {
        let c = PiController::default();
        let (ok, h) = c.accept(1e-6, ERR_OLD_INIT, H, true);
        assert!(ok && h <= H);
        // Without the rejection the same step would have grown.
        assert!(c.accept(1e-6, ERR_OLD_INIT, H, false).1 > H);
    }

    #[test]
    fn shrink_is_bounded_by_fac_min() {
        let c = PiController::default();
        let (ok, h) = c.accept(1e12, 0.5, H, false);
        assert!(!ok && (h - 0.2 * H).abs() < 1e-15);
        let (ok, h) = c.accept(2.0, 0.5, H, false);
        assert!(!ok && h > 0.2 * H && h < 0.9 * H);
        // An accepted step with err = 1 shrinks by safety / err_old^-beta, still >= fac_min.
        let (ok, h) = c.accept(1.0, 1.0, H, false);
        assert!(ok && (h - 0.9 * H).abs() < 1e-12);
    }

    #[test]
    fn pi_term_uses_previous_error() {
        let c = PiController::default();
        // Same current error: a larger previous error allows a larger step.
        let small = c.accept(0.5, 1e-3, H, false).1;
        let large = c.accept(0.5, 0.9, H, false).1;
        assert!(large > small);
        let i_only = PiController { beta: 0.0, ..c };
        let (_, h) = i_only.accept(0.5, 0.9, H, false);
        assert!((h - H * 0.9 / 0.5f64.powf(0.2)).abs() < 1e-12);
    }

    #[test]
    fn validation_names_the_field() {
        let bad = [
            (
                PiController {
                    safety: 0.0,
                    ..Default::default()
                },
                "safety",
            ),
            (
                PiController {
                    fac_min: 1.0,
                    ..Default::default()
                },
                "fac_min",
            ),
            (
                PiController {
                    fac_max: f64::INFINITY,
                    ..Default::default()
                },
                "fac_max",
            ),
            (
                PiController {
                    beta: f64::NAN,
                    ..Default::default()
                },
                "beta",
            ),
        ];
        for (c, field) in bad {
            match c.validate() {
                Err(IntegrationError::InvalidParameter { name, .. }) => assert_eq!(name, field),
                other => panic!("{field}: {other:?}"),
            }
        }
    }

    #[test]
    fn invalid_controller_does_not_panic() {
        let c = PiController {
            safety: f64::NAN,
            fac_min: 5.0,
            fac_max: 0.1,
            beta: -1.0,
        };
        let _ = c.accept(0.5, 0.1, H, false);
        let _ = c.accept(5.0, 0.1, H, true);
    }
}
