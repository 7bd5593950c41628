//! Continuous extension (dense output) of DOPRI5.
//!
//! Hairer's `CONTD5`: after a step from `(t_old, y0)` to `(t_old + h, y1)`
//! with stages `k1..k7`, the interpolant is
//!
//! ```text
//! u(θ) = r1 + θ (r2 + (1-θ) (r3 + θ (r4 + (1-θ) r5))),   θ = (t - t_old) / h,
//! r1 = y0,  r2 = y1 - y0,  r3 = h k1 - r2,  r4 = r2 - h k7 - r3,
//! r5 = h (d1 k1 + d3 k3 + d4 k4 + d5 k5 + d6 k6 + d7 k7),
//! ```
//!
//! a polynomial of degree 4 in θ, accurate to 4th order, that matches `y0`,
//! `y1` and the slopes `k1`, `k7` at both ends (so the piecewise dense output
//! is C¹).

use serde::{Deserialize, Serialize};

use super::coef::{D1, D3, D4, D5, D6, D7};
use super::events::Interpolant;

/// Coefficients of the dense output of the last accepted step.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct DenseOutput {
    n: usize,
    t_old: f64,
    h: f64,
    /// `r1..r5` stacked, `5 n` values.
    rcont: Vec<f64>,
}

impl DenseOutput {
    /// Buffers for a system of dimension `n`; evaluates to zero until set.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            t_old: 0.0,
            h: 0.0,
            rcont: vec![0.0; 5 * n],
        }
    }

    /// The constant interpolant `u(t) = y` (used before the first step and
    /// after a restart at a new time).
    pub(crate) fn set_constant(&mut self, t: f64, y: &[f64]) {
        let n = self.n;
        self.t_old = t;
        self.h = 0.0;
        self.rcont[..n].copy_from_slice(&y[..n]);
        self.rcont[n..].iter_mut().for_each(|r| *r = 0.0);
    }

    /// Checks that the buffers fit a system of dimension `n` (after
    /// deserialising).
    pub(crate) fn check_dim(&self, n: usize) -> Result<(), String> {
        if self.n == n && self.rcont.len() == 5 * n {
            Ok(())
        } else {
            Err(format!(
                "DOPRI5 dense output: dimension {} with {} coefficients, expected {n} and {}",
                self.n,
                self.rcont.len(),
                5 * n
            ))
        }
    }

    /// Builds the interpolant of the step `(t_old, y0) -> (t_old + h, y1)`
    /// from its stages `k1` and `k[0..6] = k2..k7` (`k2` is not used).
    #[allow(clippy::needless_range_loop)] // eleven arrays indexed in step
    pub(crate) fn prepare(
        &mut self,
        t_old: f64,
        h: f64,
        y0: &[f64],
        y1: &[f64],
        k1: &[f64],
        k: &[Vec<f64>; 6],
    ) {
        let n = self.n;
        self.t_old = t_old;
        self.h = h;
        let (r1, rest) = self.rcont.split_at_mut(n);
        let (r2, rest) = rest.split_at_mut(n);
        let (r3, rest) = rest.split_at_mut(n);
        let (r4, r5) = rest.split_at_mut(n);
        let (y0, y1) = (&y0[..n], &y1[..n]);
        let (k1, k3, k4, k5) = (&k1[..n], &k[1][..n], &k[2][..n], &k[3][..n]);
        let (k6, k7) = (&k[4][..n], &k[5][..n]);
        for i in 0..n {
            let ydiff = y1[i] - y0[i];
            let bspl = h * k1[i] - ydiff;
            r1[i] = y0[i];
            r2[i] = ydiff;
            r3[i] = bspl;
            r4[i] = ydiff - h * k7[i] - bspl;
            r5[i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
    }

    /// Writes `u(t)` into `out[..min(n, out.len())]`. Meant for `t` in the
    /// step's interval; outside it the polynomial is extrapolated.
    pub(crate) fn eval(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        let theta = if self.h != 0.0 {
            (t - self.t_old) / self.h
        } else {
            0.0
        };
        let theta1 = 1.0 - theta;
        let r = &self.rcont;
        for (i, o) in out.iter_mut().take(n).enumerate() {
            *o = r[i]
                + theta
                    * (r[n + i]
                        + theta1 * (r[2 * n + i] + theta * (r[3 * n + i] + theta1 * r[4 * n + i])));
        }
    }

    /// Writes `du/dt` at `t` into `out[..min(n, out.len())]` (zero for the
    /// constant interpolant).
    pub(crate) fn eval_derivative(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        if self.h == 0.0 {
            out.iter_mut().take(n).for_each(|o| *o = 0.0);
            return;
        }
        let theta = (t - self.t_old) / self.h;
        let theta1 = 1.0 - theta;
        let r = &self.rcont;
        for (i, o) in out.iter_mut().take(n).enumerate() {
            let (r2, r3, r4, r5) = (r[n + i], r[2 * n + i], r[3 * n + i], r[4 * n + i]);
            let p = r4 + theta1 * r5;
            let q = r3 + theta * p;
            let rr = r2 + theta1 * q;
            let dq = p - theta * r5;
            let drr = -q + theta1 * dq;
            *o = (rr + theta * drr) / self.h;
        }
    }
}

impl Interpolant for DenseOutput {
    fn eval(&self, t: f64, out: &mut [f64]) {
        DenseOutput::eval(self, t, out);
    }
}

#[cfg(test)]
mod tests {
    use super::super::coef::*;
    use super::*;

    /// One DOPRI5 step of the scalar ODE `y' = f(t, y)`; returns `(y1, k)`.
    fn one_step(f: impl Fn(f64, f64) -> f64, t: f64, y: f64, h: f64) -> (f64, [Vec<f64>; 7]) {
        let k1 = f(t, y);
        let k2 = f(t + C2 * h, y + h * A21 * k1);
        let k3 = f(t + C3 * h, y + h * (A31 * k1 + A32 * k2));
        let k4 = f(t + C4 * h, y + h * (A41 * k1 + A42 * k2 + A43 * k3));
        let k5 = f(
            t + C5 * h,
            y + h * (A51 * k1 + A52 * k2 + A53 * k3 + A54 * k4),
        );
        let k6 = f(
            t + h,
            y + h * (A61 * k1 + A62 * k2 + A63 * k3 + A64 * k4 + A65 * k5),
        );
        let y1 = y + h * (B1 * k1 + B3 * k3 + B4 * k4 + B5 * k5 + B6 * k6);
        let k7 = f(t + h, y1);
        let k = [k1, k2, k3, k4, k5, k6, k7].map(|v| vec![v]);
        (y1, k)
    }

    /// Largest deviation of the dense output of one step from the exact
    /// solution, over 50 interior points.
    fn max_dense_error(h: f64) -> f64 {
        // y' = y cos t, y = exp(sin t).
        let f = |t: f64, y: f64| y * t.cos();
        let exact = |t: f64| t.sin().exp();
        let t0 = 0.3;
        let y0 = exact(t0);
        let (y1, k) = one_step(f, t0, y0, h);
        let mut d = DenseOutput::new(1);
        d.prepare(
            t0,
            h,
            &[y0],
            &[y1],
            &k[0],
            &[
                k[1].clone(),
                k[2].clone(),
                k[3].clone(),
                k[4].clone(),
                k[5].clone(),
                k[6].clone(),
            ],
        );
        let mut out = [0.0];
        (1..50)
            .map(|j| {
                let t = t0 + h * j as f64 / 50.0;
                d.eval(t, &mut out);
                (out[0] - exact(t)).abs()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn dense_output_is_fourth_order() {
        // Local error of a 4th-order interpolant is O(h^5): halving h divides
        // it by about 32.
        let e1 = max_dense_error(0.2);
        let e2 = max_dense_error(0.1);
        let e3 = max_dense_error(0.05);
        let p12 = (e1 / e2).log2();
        let p23 = (e2 / e3).log2();
        assert!(p12 > 4.5 && p23 > 4.5, "observed local orders {p12}, {p23}");
        assert!(p23 < 6.0, "suspiciously high order {p23}");
    }

    #[test]
    fn dense_output_interpolates_end_points_and_slopes() {
        let f = |t: f64, y: f64| y * t.cos();
        let (t0, y0, h) = (0.3, 0.3f64.sin().exp(), 0.2);
        let (y1, k) = one_step(f, t0, y0, h);
        let mut d = DenseOutput::new(1);
        d.prepare(
            t0,
            h,
            &[y0],
            &[y1],
            &k[0],
            &[
                k[1].clone(),
                k[2].clone(),
                k[3].clone(),
                k[4].clone(),
                k[5].clone(),
                k[6].clone(),
            ],
        );
        let mut a = [0.0];
        d.eval(t0, &mut a);
        assert_eq!(a[0], y0);
        d.eval(t0 + h, &mut a);
        assert!((a[0] - y1).abs() < 1e-15);
        // One-sided difference quotients approximate k1 and k7.
        let eps = 1e-6;
        let mut b = [0.0];
        d.eval(t0, &mut a);
        d.eval(t0 + eps, &mut b);
        assert!(((b[0] - a[0]) / eps - k[0][0]).abs() < 1e-5);
        d.eval(t0 + h - eps, &mut a);
        d.eval(t0 + h, &mut b);
        assert!(((b[0] - a[0]) / eps - k[6][0]).abs() < 1e-5);
        // The analytic derivative matches both end slopes.
        d.eval_derivative(t0, &mut a);
        assert!((a[0] - k[0][0]).abs() < 1e-13);
        d.eval_derivative(t0 + h, &mut a);
        assert!((a[0] - k[6][0]).abs() < 1e-13);
        d.eval_derivative(t0 + 0.37 * h, &mut a);
        d.eval(t0 + 0.37 * h - eps, &mut b);
        let mut c = [0.0];
        d.eval(t0 + 0.37 * h + eps, &mut c);
        assert!((a[0] - (c[0] - b[0]) / (2.0 * eps)).abs() < 1e-8);
    }

    #[test]
    fn constant_interpolant_and_short_output() {
        let mut d = DenseOutput::new(2);
        d.set_constant(1.0, &[3.0, 4.0]);
        let mut out = [0.0; 2];
        d.eval(5.0, &mut out);
        assert_eq!(out, [3.0, 4.0]);
        let mut short = [0.0; 1];
        d.eval(1.0, &mut short);
        assert_eq!(short, [3.0]);
    }
}
