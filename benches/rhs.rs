//! Cost of the right-hand side per bead, for 10 to 400 beads.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use tether_core::integrator::OdeSystem;
use tether_core::model::{Params, TetherOde};
use tether_core::SystemConfig;

fn rhs_per_bead(c: &mut Criterion) {
    let mut group = c.benchmark_group("rhs");
    for beads in [10usize, 25, 50, 100, 200, 400] {
        let mut cfg = SystemConfig::frost1999_nominal();
        cfg.tether.beads = beads;
        cfg.deployment = tether_core::config::Deployment::FullyDeployed { direction: None };
        let params = Params::new(&cfg).unwrap();
        let y = tether_core::deployment::initial_state(&params).unwrap();
        let mut ode = TetherOde::new(&params);
        let mut dy = vec![0.0; y.len()];
        group.throughput(Throughput::Elements(beads as u64));
        group.bench_with_input(BenchmarkId::from_parameter(beads), &beads, |b, _| {
            b.iter(|| ode.rhs(0.0, std::hint::black_box(&y), &mut dy))
        });
    }
    group.finish();
}

criterion_group!(benches, rhs_per_bead);
criterion_main!(benches);
