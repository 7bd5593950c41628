//! One period of the Arenstorf orbit (problem AREN of Hairer, Nørsett &
//! Wanner, *Solving ODEs I*, §II.0) with the project's DOPRI5 at
//! rtol = atol = 1e-6, 1e-8 and 1e-10: `cargo bench --bench arenstorf`.
//! The same setup as `crates/tether-core/examples/arenstorf.rs` (whose
//! counters `scripts/arenstorf_scipy.py` puts beside SciPy's); here the
//! integration is timed.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use tether_core::integrator::{Dopri5, OdeSystem, StepOutcome, Stepper};

/// Mass ratio moon / (earth + moon).
const MU: f64 = 0.012277471;
/// Initial state `[x, y, x', y']`.
#[allow(clippy::excessive_precision)] // digits as published by HNW
const Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.00158510637908252240537862224];
/// Period of the orbit.
#[allow(clippy::excessive_precision)] // digits as published by HNW
const PERIOD: f64 = 17.0652165601579625588917206249;

/// Restricted three-body problem in the rotating frame.
struct Arenstorf;

impl OdeSystem for Arenstorf {
    fn dim(&self) -> usize {
        4
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        let mu1 = 1.0 - MU;
        let (x, z, vx, vz) = (y[0], y[1], y[2], y[3]);
        let d1 = ((x + MU).powi(2) + z * z).powf(1.5);
        let d2 = ((x - mu1).powi(2) + z * z).powf(1.5);
        dydt[0] = vx;
        dydt[1] = vz;
        dydt[2] = x + 2.0 * vz - mu1 * (x + MU) / d1 - MU * (x - mu1) / d2;
        dydt[3] = z - 2.0 * vx - mu1 * z / d1 - MU * z / d2;
    }
}

/// One period; returns the final state (so that nothing is optimised away).
fn period(method: &Dopri5) -> [f64; 4] {
    let mut sys = Arenstorf;
    let mut st = Stepper::new(method, &mut sys, 0.0, &Y0, PERIOD).expect("valid");
    while st.step(&mut sys).expect("integrates") != StepOutcome::Finished {}
    let y = st.y();
    [y[0], y[1], y[2], y[3]]
}

fn arenstorf(c: &mut Criterion) {
    let mut group = c.benchmark_group("arenstorf");
    for tol in [1e-6, 1e-8, 1e-10] {
        let method = Dopri5::new(tol, tol).expect("valid tolerances");
        group.bench_with_input(
            BenchmarkId::from_parameter(format!("{tol:e}")),
            &tol,
            |b, _| b.iter(|| period(&method)),
        );
    }
    group.finish();
}

criterion_group!(benches, arenstorf);
criterion_main!(benches);
