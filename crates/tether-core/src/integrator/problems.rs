//! Standard test problems for the integrator.

use super::OdeSystem;

/// The Arenstorf orbit: the restricted three-body problem AREN of Hairer,
/// Nørsett & Wanner, *Solving ODEs I* (2nd ed.), §II.0, in the rotating
/// frame. State `[x, y, x', y']`; start at [`Arenstorf::Y0`], periodic with
/// [`Arenstorf::PERIOD`].
///
/// ```
/// use tether_core::integrator::{problems::Arenstorf, Dopri5, StepOutcome, Stepper};
/// let method = Dopri5::new(1e-10, 1e-10).unwrap();
/// let mut sys = Arenstorf;
/// let mut st = Stepper::new(&method, &mut sys, 0.0, &Arenstorf::Y0, Arenstorf::PERIOD).unwrap();
/// while st.step(&mut sys).unwrap() != StepOutcome::Finished {}
/// let y = st.y();
/// assert!(((y[0] - 0.994).powi(2) + y[1].powi(2)).sqrt() < 1e-6);
/// ```
#[derive(Debug, Clone, Copy, Default)]
pub struct Arenstorf;

impl Arenstorf {
    /// Mass ratio moon / (earth + moon).
    pub const MU: f64 = 0.012277471;
    /// Initial state `[x, y, x', y']`, as published by HNW.
    #[allow(clippy::excessive_precision)]
    pub const Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.00158510637908252240537862224];
    /// Period of the orbit, as published by HNW.
    #[allow(clippy::excessive_precision)]
    pub const PERIOD: f64 = 17.0652165601579625588917206249;
}

impl OdeSystem for Arenstorf {
    fn dim(&self) -> usize {
        4
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        let mu = Self::MU;
        let mu1 = 1.0 - mu;
        let (x, z, vx, vz) = (y[0], y[1], y[2], y[3]);
        let d1 = ((x + mu).powi(2) + z * z).powf(1.5);
        let d2 = ((x - mu1).powi(2) + z * z).powf(1.5);
        dydt[0] = vx;
        dydt[1] = vz;
        dydt[2] = x + 2.0 * vz - mu1 * (x + mu) / d1 - mu * (x - mu1) / d2;
        dydt[3] = z - 2.0 * vx - mu1 * z / d1 - mu * z / d2;
    }
}
