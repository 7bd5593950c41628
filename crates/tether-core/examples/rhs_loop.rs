//! Calls the right-hand side of the nominal chain N times (for profiling):
//! `cargo run --release -p tether-core --example rhs_loop -- [BEADS] [N]`.
use tether_core::config::Deployment;
use tether_core::integrator::OdeSystem;
use tether_core::model::{Params, TetherOde};
use tether_core::SystemConfig;

fn main() {
    let mut args = std::env::args().skip(1);
    let beads: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(100);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(100_000);
    let mut cfg = SystemConfig::frost1999_nominal();
    cfg.tether.beads = beads;
    cfg.deployment = Deployment::FullyDeployed { direction: None };
    let params = Params::new(&cfg).expect("valid");
    let y = tether_core::deployment::initial_state(&params).expect("valid");
    let mut ode = TetherOde::new(&params);
    let mut dy = vec![0.0; y.len()];
    let t0 = std::time::Instant::now();
    for _ in 0..n {
        ode.rhs(0.0, std::hint::black_box(&y), &mut dy);
    }
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "{:.2} ns per bead per call",
        dt / n as f64 / beads as f64 * 1e9
    );
}
