//! Cubic Hermite dense output: the continuous extension of the
//! Rosenbrock-W steps, from the values and slopes at both ends of a step,
//!
//! ```text
//! u(θ) = (1 − θ) y₀ + θ y₁ + θ (θ − 1) ((1 − 2θ)(y₁ − y₀) + (θ − 1) h f₀ + θ h f₁),
//! θ = (t − t₀)/h
//! ```
//!
//! (Hairer, Nørsett & Wanner I, §II.6, eq. 6.7): third order, matching
//! ROS34PW2's order, and C¹ across steps. `f₁ = f(t₁, y₁)` is the next
//! step's first stage, so it costs nothing extra.

use serde::{Deserialize, Serialize};

use super::events::Interpolant;

/// The cubic Hermite interpolant of one step.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub(crate) struct Hermite {
    t0: f64,
    h: f64,
    y0: Vec<f64>,
    y1: Vec<f64>,
    f0: Vec<f64>,
    f1: Vec<f64>,
}

impl Hermite {
    /// Storage for dimension `n`.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            t0: 0.0,
            h: 0.0,
            y0: vec![0.0; n],
            y1: vec![0.0; n],
            f0: vec![0.0; n],
            f1: vec![0.0; n],
        }
    }

    /// Checks the stored dimension (after deserialising).
    pub(crate) fn check_dim(&self, n: usize) -> Result<(), String> {
        for (name, v) in [
            ("y0", &self.y0),
            ("y1", &self.y1),
            ("f0", &self.f0),
            ("f1", &self.f1),
        ] {
            if v.len() != n {
                return Err(format!(
                    "Hermite dense output: {name} has {} components, expected {n}",
                    v.len()
                ));
            }
        }
        Ok(())
    }

    /// The constant `y` at `t`.
    pub(crate) fn set_constant(&mut self, t: f64, y: &[f64]) {
        self.t0 = t;
        self.h = 0.0;
        self.y0.copy_from_slice(y);
        self.y1.copy_from_slice(y);
        self.f0.iter_mut().for_each(|v| *v = 0.0);
        self.f1.iter_mut().for_each(|v| *v = 0.0);
    }

    /// The step from `(t0, y0, f0)` to `(t0 + h, y1, f1)`.
    pub(crate) fn set(&mut self, t0: f64, h: f64, y0: &[f64], f0: &[f64], y1: &[f64], f1: &[f64]) {
        self.t0 = t0;
        self.h = h;
        self.y0.copy_from_slice(y0);
        self.f0.copy_from_slice(f0);
        self.y1.copy_from_slice(y1);
        self.f1.copy_from_slice(f1);
    }

    /// The value at `t`, into `out[..min(n, out.len())]`.
    pub(crate) fn eval(&self, t: f64, out: &mut [f64]) {
        if self.h == 0.0 {
            let k = out.len().min(self.y0.len());
            out[..k].copy_from_slice(&self.y0[..k]);
            return;
        }
        let th = (t - self.t0) / self.h;
        let h = self.h;
        for (i, o) in out.iter_mut().enumerate().take(self.y0.len()) {
            let (y0, y1) = (self.y0[i], self.y1[i]);
            let d = y1 - y0;
            *o = (1.0 - th) * y0
                + th * y1
                + th * (th - 1.0)
                    * ((1.0 - 2.0 * th) * d + (th - 1.0) * h * self.f0[i] + th * h * self.f1[i]);
        }
    }

    /// The slope at `t`, into `out[..min(n, out.len())]`.
    pub(crate) fn eval_derivative(&self, t: f64, out: &mut [f64]) {
        if self.h == 0.0 {
            out.iter_mut().for_each(|o| *o = 0.0);
            return;
        }
        let th = (t - self.t0) / self.h;
        let h = self.h;
        for (i, o) in out.iter_mut().enumerate().take(self.y0.len()) {
            let d = self.y1[i] - self.y0[i];
            // d/dθ of the interpolant, divided by h.
            let (f0, f1) = (h * self.f0[i], h * self.f1[i]);
            let g = (1.0 - 2.0 * th) * d + (th - 1.0) * f0 + th * f1;
            let dg = -2.0 * d + f0 + f1;
            *o = (d + (2.0 * th - 1.0) * g + th * (th - 1.0) * dg) / h;
        }
    }
}

impl Interpolant for Hermite {
    fn eval(&self, t: f64, out: &mut [f64]) {
        Hermite::eval(self, t, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The interpolant reproduces a cubic exactly, with its slope.
    #[test]
    fn val_hermite_is_exact_for_cubics() {
        let p = |t: f64| 1.0 + 2.0 * t - 0.5 * t * t + 0.25 * t * t * t;
        let dp = |t: f64| 2.0 - t + 0.75 * t * t;
        let (t0, h) = (0.3, 1.7);
        let mut d = Hermite::new(1);
        d.set(t0, h, &[p(t0)], &[dp(t0)], &[p(t0 + h)], &[dp(t0 + h)]);
        for k in 0..=10 {
            let t = t0 + h * k as f64 / 10.0;
            let (mut v, mut s) = ([0.0], [0.0]);
            d.eval(t, &mut v);
            d.eval_derivative(t, &mut s);
            assert!((v[0] - p(t)).abs() < 1e-13, "{t}: {} vs {}", v[0], p(t));
            assert!((s[0] - dp(t)).abs() < 1e-12, "{t}: {} vs {}", s[0], dp(t));
        }
    }
}
