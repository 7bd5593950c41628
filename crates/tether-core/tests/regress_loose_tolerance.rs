//! Loose tolerances give either numbers close to the truth or an error,
//! never silent nonsense (the stiff-integration issue's defect: DOPRI5 at
//! rtol = atol = 1e-2 reported 6.85 MN and 78,541 g, at 1e-3 10.3 kN at
//! 0.95 s).
//!
//! Reference: the nominal 100-bead drop integrated by DOPRI5 at rtol = atol
//! = 1e-9 (`tether run scenarios/frost1999/nominal.toml --set
//! simulation.integrator='"dopri5"' --set simulation.rtol=1e-9 --set
//! simulation.atol=1e-9`; 94,848 steps), stored below.

use tether_core::{Simulation, SystemConfig};

/// Snatch load, N; snatch time, s; follower range, m; lead range, m.
const REFERENCE: [f64; 4] = [8993.469, 5.7543, 5444.2747, 5448.0561];

fn nominal(tol: f64) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.solver.rtol = tol;
    c.solver.atol = tol;
    c
}

#[test]
fn regress_auto_at_1e3_is_within_5_percent_of_the_tight_reference() {
    let s = Simulation::new(&nominal(1e-3))
        .unwrap()
        .run_summary()
        .unwrap();
    let got = [
        s.snatch_load_n.unwrap(),
        s.snatch_time_s.unwrap(),
        s.follower_range_m,
        s.lead_range_m,
    ];
    for ((g, r), what) in got.iter().zip(REFERENCE).zip([
        "snatch load",
        "snatch time",
        "follower range",
        "lead range",
    ]) {
        assert!(
            (g - r).abs() <= 0.05 * r.abs(),
            "{what}: {g} against the reference {r}"
        );
    }
    // No spurious tension anywhere in the run (the defect's 10.3 kN).
    assert!(s.max_tension_n < 1.05 * REFERENCE[0], "{}", s.max_tension_n);
}

#[test]
fn regress_auto_at_1e2_fails_loudly_rather_than_report_nonsense() {
    match Simulation::new(&nominal(1e-2)).unwrap().run_summary() {
        Err(e) => {
            let m = e.to_string();
            assert!(m.contains("stretched beyond"), "{m}");
        }
        Ok(s) => {
            // If it ever finishes, it must be close to the reference.
            assert!(
                (s.snatch_load_n.unwrap() - REFERENCE[0]).abs() <= 0.05 * REFERENCE[0],
                "{s:?}"
            );
        }
    }
}
