//! The maxima in the summary come from the dense output between accepted
//! steps, not only from the accepted points: at the default tolerance the
//! nominal drop's deployment load, snatch load and peak follower
//! acceleration match a tight reference to 0.2 % (taken at the accepted
//! points only, the deployment load was 2.1 % low: 213.76 N).
//!
//! Reference: the nominal 100-bead drop integrated by DOPRI5 at rtol = atol
//! = 1e-10 (`tether run scenarios/frost1999/nominal.toml --set
//! simulation.integrator='"dopri5"' --set simulation.rtol=1e-10 --set
//! simulation.atol=1e-10 --set simulation.max_steps=100000000`; 140,563
//! steps), stored below.

use tether_core::{Simulation, SystemConfig};

/// Deployment load, N; snatch load, N; its time, s; max follower
/// acceleration, g.
const REFERENCE: [f64; 4] = [218.43176, 8993.49997, 5.738158, 83.486789];

#[test]
fn regress_maxima_between_steps_match_the_tight_reference() {
    let s = Simulation::new(&SystemConfig::frost1999_nominal())
        .unwrap()
        .run_summary()
        .unwrap();
    let got = [
        s.deployment_max_tension_n.unwrap(),
        s.snatch_load_n.unwrap(),
        s.snatch_load_time_s.unwrap(),
        s.max_follower_accel_g,
    ];
    for (i, (g, r)) in got.iter().zip(REFERENCE).enumerate() {
        let what = [
            "deployment load",
            "snatch load",
            "snatch load time",
            "max accel",
        ][i];
        let tol = if i == 2 { 1e-4 } else { 2e-3 * r };
        assert!((g - r).abs() <= tol, "{what}: {g} against {r}");
    }
    // The search is cheap: a fraction of a per cent of the run's work.
    let extra = s.integrator.maxima_rhs_evals;
    assert!(
        extra > 0 && extra * 100 < s.rhs_evals,
        "{extra} of {}",
        s.rhs_evals
    );
}
