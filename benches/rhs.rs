//! Cost of the right-hand side per bead, for 10 to 400 beads:
//! `cargo bench --bench rhs` (ns per bead = time / beads; criterion also
//! prints it as a throughput in beads per second).
//!
//! Two states of the nominal line, fully deployed: `rhs/N` the initial one
//! (straight, unstretched, every element exactly at its rest length, so the
//! tension law takes its slack branch), and `rhs_taut/N` the line after
//! being towed for 1 s (every element stretched, the line curved, nodes at
//! different speeds): the state the integrator mostly sees.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use tether_core::config::Deployment;
use tether_core::integrator::{Dopri5, OdeSystem, StepOutcome, Stepper};
use tether_core::model::{Params, TetherOde};
use tether_core::SystemConfig;

const BEADS: [usize; 6] = [10, 25, 50, 100, 200, 400];

fn params(beads: usize) -> Params {
    let mut cfg = SystemConfig::frost1999_nominal();
    cfg.tether.beads = beads;
    cfg.deployment = Deployment::FullyDeployed { direction: None };
    Params::new(&cfg).unwrap()
}

/// The state after towing the deployed line for 1 s.
fn towed_state(params: &Params) -> Vec<f64> {
    let y0 = tether_core::deployment::initial_state(params).unwrap();
    let mut ode = TetherOde::new(params);
    let method = Dopri5::new(1e-6, 1e-6).unwrap();
    let mut st = Stepper::new(&method, &mut ode, 0.0, &y0, 1.0).unwrap();
    while st.step(&mut ode).unwrap() != StepOutcome::Finished {}
    st.y().to_vec()
}

fn bench_group(c: &mut Criterion, name: &str, state: fn(&Params) -> Vec<f64>) {
    let mut group = c.benchmark_group(name);
    for beads in BEADS {
        let params = params(beads);
        let y = state(&params);
        let mut ode = TetherOde::new(&params);
        let mut dy = vec![0.0; y.len()];
        group.throughput(Throughput::Elements(beads as u64));
        group.bench_with_input(BenchmarkId::from_parameter(beads), &beads, |b, _| {
            b.iter(|| ode.rhs(0.0, std::hint::black_box(&y), &mut dy))
        });
    }
    group.finish();
}

fn rhs_per_bead(c: &mut Criterion) {
    bench_group(c, "rhs", |p| {
        tether_core::deployment::initial_state(p).unwrap()
    });
    bench_group(c, "rhs_taut", towed_state);
}

criterion_group!(benches, rhs_per_bead);
criterion_main!(benches);
