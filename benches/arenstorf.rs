//! One period of the Arenstorf orbit (problem AREN of Hairer, Nørsett &
//! Wanner, *Solving ODEs I*, §II.0) with the project's DOPRI5 at
//! rtol = atol = 1e-6, 1e-8 and 1e-10: `cargo bench --bench arenstorf`.
//! The same setup as `crates/tether-core/examples/arenstorf.rs` (whose
//! counters `scripts/arenstorf_scipy.py` puts beside SciPy's); here the
//! integration is timed.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use tether_core::integrator::problems::Arenstorf;
use tether_core::integrator::{Dopri5, StepOutcome, Stepper};

const Y0: [f64; 4] = Arenstorf::Y0;
const PERIOD: f64 = Arenstorf::PERIOD;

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
