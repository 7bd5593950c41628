//! Standard test problems for the integrators: the non-stiff Arenstorf
//! orbit, and the stiff Van der Pol (μ = 1000), Robertson and HIRES
//! problems with their published reference solutions and dense Jacobians.

use super::{JacobianUnavailable, OdeSystem, WSupport};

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

/// The stiff Van der Pol oscillator VDPOL of Hairer & Wanner, *Solving ODEs
/// II* (2nd ed.), §IV.10, in its scaled form with `ε = 1/μ² = 10⁻⁶` (μ =
/// 1000): `y₁' = y₂`, `y₂' = ((1 − y₁²) y₂ − y₁)/ε`, from `(2, −0.66)`.
/// Provides its Jacobian densely.
#[derive(Debug, Clone, Copy)]
pub struct VanDerPol {
    /// `ε`.
    pub eps: f64,
}

impl VanDerPol {
    /// The published initial value.
    pub const Y0: [f64; 2] = [2.0, -0.66];
    /// The reference solution at `t = 2` for `ε = 10⁻⁶`, as published with
    /// Hairer's test drivers of RADAU5/RODAS (`y₁`, `y₂`).
    #[allow(clippy::excessive_precision)]
    pub const Y_AT_2: [f64; 2] = [0.1706167732170483e1, -0.8928097010248125];
}

impl Default for VanDerPol {
    fn default() -> Self {
        Self { eps: 1e-6 }
    }
}

impl OdeSystem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = y[1];
        dydt[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / self.eps;
    }

    fn w_support(&self) -> WSupport {
        WSupport::Dense
    }

    fn dense_jacobian(
        &mut self,
        _t: f64,
        y: &[f64],
        _f: &[f64],
        jac: &mut [f64],
    ) -> Result<(), JacobianUnavailable> {
        jac[0] = 0.0;
        jac[1] = 1.0;
        jac[2] = (-2.0 * y[0] * y[1] - 1.0) / self.eps;
        jac[3] = (1.0 - y[0] * y[0]) / self.eps;
        Ok(())
    }
}

/// Robertson's chemical reaction (ROBER, Hairer & Wanner II, §IV.1): three
/// species with rate constants 0.04, 10⁴ and 3·10⁷, from `(1, 0, 0)`; the
/// sum of the three is conserved. Dense Jacobian.
#[derive(Debug, Clone, Copy, Default)]
pub struct Robertson;

impl Robertson {
    /// Initial value.
    pub const Y0: [f64; 3] = [1.0, 0.0, 0.0];
    /// Reference solution at `t = 10¹¹` of the "Test Set for IVP Solvers"
    /// (F. Mazzia, C. Magherini et al., Univ. Bari, problem ROBER).
    #[allow(clippy::excessive_precision)]
    pub const Y_AT_1E11: [f64; 3] = [
        0.2083340149701255e-7,
        0.8333360770334713e-13,
        0.9999999791665050,
    ];
}

impl OdeSystem for Robertson {
    fn dim(&self) -> usize {
        3
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        let r1 = 0.04 * y[0];
        let r2 = 1e4 * y[1] * y[2];
        let r3 = 3e7 * y[1] * y[1];
        dydt[0] = -r1 + r2;
        dydt[1] = r1 - r2 - r3;
        dydt[2] = r3;
    }

    fn w_support(&self) -> WSupport {
        WSupport::Dense
    }

    fn dense_jacobian(
        &mut self,
        _t: f64,
        y: &[f64],
        _f: &[f64],
        jac: &mut [f64],
    ) -> Result<(), JacobianUnavailable> {
        jac.copy_from_slice(&[
            -0.04,
            1e4 * y[2],
            1e4 * y[1],
            0.04,
            -1e4 * y[2] - 6e7 * y[1],
            -1e4 * y[1],
            0.0,
            6e7 * y[1],
            0.0,
        ]);
        Ok(())
    }
}

/// HIRES (Schäfer 1975; Hairer & Wanner II, §IV.10): the "high irradiance
/// responses" of photomorphogenesis, 8 components on `[0, 321.8122]`. Dense
/// Jacobian.
#[derive(Debug, Clone, Copy, Default)]
pub struct Hires;

impl Hires {
    /// Initial value.
    pub const Y0: [f64; 8] = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0057];
    /// End of the interval.
    pub const T_END: f64 = 321.8122;
    /// Reference solution at [`Hires::T_END`] of the "Test Set for IVP
    /// Solvers" (Mazzia, Magherini et al., problem HIRES).
    #[allow(clippy::excessive_precision)]
    pub const Y_END: [f64; 8] = [
        0.7371312573325668e-3,
        0.1442485726316185e-3,
        0.5888729740967575e-4,
        0.1175651343283149e-2,
        0.2386356198831331e-2,
        0.6238968252742796e-2,
        0.2849998395185769e-2,
        0.2850001604814231e-2,
    ];
}

impl OdeSystem for Hires {
    fn dim(&self) -> usize {
        8
    }

    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = -1.71 * y[0] + 0.43 * y[1] + 8.32 * y[2] + 0.0007;
        f[1] = 1.71 * y[0] - 8.75 * y[1];
        f[2] = -10.03 * y[2] + 0.43 * y[3] + 0.035 * y[4];
        f[3] = 8.32 * y[1] + 1.71 * y[2] - 1.12 * y[3];
        f[4] = -1.745 * y[4] + 0.43 * y[5] + 0.43 * y[6];
        f[5] = -280.0 * y[5] * y[7] + 0.69 * y[3] + 1.71 * y[4] - 0.43 * y[5] + 0.69 * y[6];
        f[6] = 280.0 * y[5] * y[7] - 1.81 * y[6];
        f[7] = -f[6];
    }

    fn w_support(&self) -> WSupport {
        WSupport::Dense
    }

    fn dense_jacobian(
        &mut self,
        _t: f64,
        y: &[f64],
        _f: &[f64],
        jac: &mut [f64],
    ) -> Result<(), JacobianUnavailable> {
        jac.fill(0.0);
        let mut set = |r: usize, c: usize, v: f64| jac[r * 8 + c] = v;
        set(0, 0, -1.71);
        set(0, 1, 0.43);
        set(0, 2, 8.32);
        set(1, 0, 1.71);
        set(1, 1, -8.75);
        set(2, 2, -10.03);
        set(2, 3, 0.43);
        set(2, 4, 0.035);
        set(3, 1, 8.32);
        set(3, 2, 1.71);
        set(3, 3, -1.12);
        set(4, 4, -1.745);
        set(4, 5, 0.43);
        set(4, 6, 0.43);
        set(5, 3, 0.69);
        set(5, 4, 1.71);
        set(5, 5, -280.0 * y[7] - 0.43);
        set(5, 6, 0.69);
        set(5, 7, -280.0 * y[5]);
        set(6, 5, 280.0 * y[7]);
        set(6, 6, -1.81);
        set(6, 7, 280.0 * y[5]);
        set(7, 5, -280.0 * y[7]);
        set(7, 6, 1.81);
        set(7, 7, -280.0 * y[5]);
        Ok(())
    }
}
