//! The step estimate of `tether check` (`tether_core::stability::estimate_steps`)
//! against the steps DOPRI5 actually takes: within a small factor either
//! way, for pop-out, all-out (from zero line out and from some) and a fully
//! deployed line. Short runs (10–20 beads, a few seconds).

use tether_core::config::Deployment;
use tether_core::output::NoOutput;
use tether_core::stability::estimate_steps;
use tether_core::{RunOptions, Simulation, SystemConfig};

fn actual_steps(c: &SystemConfig) -> u64 {
    let sim = Simulation::new(c).unwrap();
    let s = sim.run(&RunOptions::default(), &mut NoOutput).unwrap();
    s.steps_accepted
}

fn case(beads: usize, end_s: f64, deployment: Deployment) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = beads;
    c.solver.end_time_s = end_s;
    c.deployment = deployment;
    // The estimate is DOPRI5's stability bound.
    c.solver.method = tether_core::integrator::MethodKind::Dopri5;
    c
}

#[test]
fn val_step_estimate_brackets_the_run() {
    let l = SystemConfig::frost1999_nominal().tether.length_m;
    let all_out = |s0: f64| Deployment::AllOut {
        initial_line_out_m: s0,
        direction: None,
    };
    let cases = [
        ("pop-out", case(20, 8.0, Deployment::PopOut)),
        ("all-out from zero", case(20, 6.0, all_out(0.0))),
        ("all-out from 5 %", case(10, 8.0, all_out(0.05 * l))),
        (
            "fully deployed",
            case(10, 6.0, Deployment::FullyDeployed { direction: None }),
        ),
    ];
    for (name, c) in &cases {
        let est = estimate_steps(c).unwrap().steps;
        let actual = actual_steps(c) as f64;
        eprintln!("{name}: estimate {est:.0}, actual {actual}");
        assert!(
            est <= 2.0 * actual && est >= actual / 2.0,
            "{name}: estimate {est:.0} vs actual {actual}"
        );
    }
}
