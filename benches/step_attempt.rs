//! Cost of one step attempt of each integrator, and of the pieces of the
//! Rosenbrock-W attempt, for 10 to 200 beads:
//!
//! ```text
//! cargo bench -p tether-core --bench step_attempt
//! python3 scripts/bench/criterion_table.py   # markdown from target/criterion
//! ```
//!
//! The state: the nominal line, fully deployed, towed for 1 s (every
//! element stretched; the state `benches/rhs.rs` calls `rhs_taut`). Groups
//! (criterion also prints each as a throughput in beads per second):
//!
//! * `attempt_dopri5/N`, `attempt_ros34pw2/N`, `attempt_rodas4p/N`: one
//!   call of `MethodStepper::step` from that state with the step fixed at
//!   `H` = 10 µs (`h_init = h_max`), small enough that every attempt is
//!   accepted, so a call is exactly one attempt: DOPRI5's 6 right-hand
//!   sides (FSAL) with its error estimate, dense-output coefficients and
//!   event checks; a Rosenbrock attempt's Jacobian blocks, factorisation,
//!   its stages' solves and right-hand sides (4 for ROS34PW2, 6 for RODAS4P)
//!   and the same bookkeeping. Each iteration starts from a fresh clone of
//!   the stepper (the clone is outside the timing).
//! * `rhs/N`: one right-hand side at that state, for scale.
//! * `w_jacobian/N`: `OdeSystem::w_update`, the chain's 3×3 Jacobian blocks
//!   (`K`, `C` of the taut elements, geometric stiffness included).
//! * `w_factor/N`: `OdeSystem::w_factor` at `σ = 1/(γ h)` with
//!   γ = 0.4358665 (ROS34PW2's) and h = 1 ms: the block-tridiagonal
//!   `M − hγ(C + hγK)`-type system assembled and factored by block LU.
//! * `w_solve/N`: `OdeSystem::w_solve`, one forward/back substitution.
//!
//! Results are quoted in docs/benchmarks.md ("Cost of one step attempt").

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion, Throughput};
use std::time::Duration;
use tether_core::config::Deployment;
use tether_core::integrator::{
    Dopri5, Method, MethodStepper, OdeSystem, Rosenbrock, RosenbrockKind, StepOutcome, Stepper,
};
use tether_core::model::{Params, TetherOde};
use tether_core::SystemConfig;

const BEADS: [usize; 5] = [10, 25, 50, 100, 200];
/// The fixed step of the attempt benches, s.
const H: f64 = 1e-5;
/// ROS34PW2's γ.
const GAMMA: f64 = 0.435_866_5;
/// The step of the factor bench, s.
const H_FACTOR: f64 = 1e-3;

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

/// One attempt per iteration of `method` started at `(1 s, y)`.
fn bench_attempt<M>(c: &mut Criterion, name: &str, make: impl Fn() -> M)
where
    M: Method,
    M::Stepper: Clone,
{
    let mut group = c.benchmark_group(name);
    for beads in BEADS {
        let params = params(beads);
        let y = towed_state(&params);
        let mut ode = TetherOde::new(&params);
        let start = make().start(&mut ode, 1.0, &y, 2.0).unwrap();
        // Every attempt accepted: one call = one attempt.
        let mut probe = start.clone();
        let before = probe.stats();
        assert_eq!(probe.step(&mut ode).unwrap(), StepOutcome::Accepted);
        let after = probe.stats();
        assert_eq!(after.accepted, before.accepted + 1);
        assert_eq!(after.rejected, before.rejected);
        group.throughput(Throughput::Elements(beads as u64));
        group.bench_with_input(BenchmarkId::from_parameter(beads), &beads, |b, _| {
            b.iter_batched_ref(
                || start.clone(),
                |st| st.step(&mut ode).unwrap(),
                BatchSize::SmallInput,
            )
        });
    }
    group.finish();
}

fn attempts(c: &mut Criterion) {
    bench_attempt(c, "attempt_dopri5", || {
        Dopri5::new(1e-6, 1e-6)
            .unwrap()
            .with_h_init(H)
            .unwrap()
            .with_h_max(H)
            .unwrap()
    });
    for (name, kind) in [
        ("attempt_ros34pw2", RosenbrockKind::Ros34pw2),
        ("attempt_rodas4p", RosenbrockKind::Rodas4p),
    ] {
        bench_attempt(c, name, || {
            Rosenbrock::new(1e-6, 1e-6)
                .unwrap()
                .with_kind(kind)
                .with_h_init(H)
                .unwrap()
                .with_h_max(H)
                .unwrap()
        });
    }
}

fn pieces(c: &mut Criterion) {
    let mut rhs = c.benchmark_group("rhs");
    let states: Vec<(usize, Params, Vec<f64>)> = BEADS
        .iter()
        .map(|&n| {
            let p = params(n);
            let y = towed_state(&p);
            (n, p, y)
        })
        .collect();
    for (beads, p, y) in &states {
        let mut ode = TetherOde::new(p);
        let mut dy = vec![0.0; y.len()];
        rhs.throughput(Throughput::Elements(*beads as u64));
        rhs.bench_with_input(BenchmarkId::from_parameter(beads), beads, |b, _| {
            b.iter(|| ode.rhs(1.0, std::hint::black_box(y), &mut dy))
        });
    }
    rhs.finish();
    let sigma = 1.0 / (GAMMA * H_FACTOR);
    for part in ["w_jacobian", "w_factor", "w_solve"] {
        let mut group = c.benchmark_group(part);
        for (beads, p, y) in &states {
            let mut ode = TetherOde::new(p);
            let mut f = vec![0.0; y.len()];
            ode.rhs(1.0, y, &mut f);
            ode.w_update(1.0, y, &f).unwrap();
            ode.w_factor(sigma).unwrap();
            let mut x = f.clone();
            group.throughput(Throughput::Elements(*beads as u64));
            group.bench_with_input(
                BenchmarkId::from_parameter(beads),
                beads,
                |b, _| match part {
                    "w_jacobian" => {
                        b.iter(|| ode.w_update(1.0, std::hint::black_box(y), &f).unwrap())
                    }
                    "w_factor" => b.iter(|| ode.w_factor(std::hint::black_box(sigma)).unwrap()),
                    _ => b.iter(|| {
                        x.copy_from_slice(&f);
                        ode.w_solve(std::hint::black_box(&mut x))
                    }),
                },
            );
        }
        group.finish();
    }
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(40)
}

criterion_group! {
    name = benches;
    config = config();
    targets = attempts, pieces
}
criterion_main!(benches);
