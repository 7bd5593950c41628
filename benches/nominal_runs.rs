//! Whole nominal runs (Frost 1999, Table 2: 45 s, default tolerances) at 25,
//! 50, 100 and 200 beads, pop-out and all-out: `cargo bench --bench
//! nominal_runs`.
//!
//! All-out starts with one interior element length of line out, L/(n−1)
//! (the thesis suggests starting with some line out; with none the first
//! elements are arbitrarily stiff and light). Each sample is one
//! `Simulation::run_summary` (validation and parameter derivation are
//! outside the timed loop); 10 samples per case.

use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode};
use tether_core::config::Deployment;
use tether_core::{Simulation, SystemConfig};

/// The nominal case with `beads` beads, pop-out or all-out.
fn config(all_out: bool, beads: usize) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = beads;
    if all_out {
        c.deployment = Deployment::AllOut {
            initial_line_out_m: c.tether.length_m / beads as f64,
            direction: None,
        };
    }
    c
}

fn nominal_runs(c: &mut Criterion) {
    for (name, all_out) in [("pop-out", false), ("all-out", true)] {
        let mut group = c.benchmark_group(format!("nominal_run/{name}"));
        group
            .sample_size(10)
            .sampling_mode(SamplingMode::Flat)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(10));
        for beads in [25usize, 50, 100, 200] {
            let sim = Simulation::new(&config(all_out, beads)).expect("valid");
            group.bench_with_input(BenchmarkId::from_parameter(beads), &beads, |b, _| {
                b.iter(|| sim.run_summary().expect("run"))
            });
        }
        group.finish();
    }
}

criterion_group!(benches, nominal_runs);
criterion_main!(benches);
