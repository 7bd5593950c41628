//! The documented contract of `[retrieval] start_time` (docs/scenario.md,
//! docs/space.md, `config::RetrievalConfig`): before it the reel is locked.
//! A pop-out line with a retrieval law pays nothing out before hauling
//! starts (it used to pay out about 21 m), and a retrieval with nothing to
//! haul stops at once.

use tether_core::config::{Deployment, RetrievalConfig, RetrievalLaw};
use tether_core::{EventName, Simulation, SystemConfig};

fn pop_out_with_retrieval(start_time_s: f64) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = 10;
    c.solver.end_time_s = 3.0;
    c.deployment = Deployment::PopOut;
    c.space.retrieval = Some(RetrievalConfig {
        start_time_s,
        law: RetrievalLaw::Rate { rate_m_s: 1.0 },
        stop_line_out_m: 0.0,
    });
    c
}

#[test]
fn reel_is_locked_before_retrieval_starts() {
    let c = pop_out_with_retrieval(2.0);
    let (_, rec) = Simulation::new(&c).unwrap().run_recorded(50.0).unwrap();
    for (t, s) in rec.time_s.iter().zip(&rec.line_out_m) {
        assert!(
            *s <= 1e-9,
            "line out {s} m at t = {t} s (retrieval starts at 2 s; the reel is locked before)"
        );
    }
    let names: Vec<EventName> = rec.events.iter().map(|e| e.kind).collect();
    assert!(
        !names.contains(&EventName::BeadRelease),
        "no bead pops out while the reel is locked: {names:?}"
    );
    // Hauling starts at 2 s with no line out: it stops at once.
    let start = rec
        .events
        .iter()
        .find(|e| e.kind == EventName::RetrievalStart)
        .expect("retrieval starts");
    assert!((start.time_s - 2.0).abs() < 1e-9, "{start:?}");
    let stop = rec
        .events
        .iter()
        .find(|e| e.kind == EventName::RetrievalStop)
        .expect("retrieval stops");
    assert!((stop.time_s - 2.0).abs() < 1e-9, "{stop:?}");
}

#[test]
fn pop_out_without_retrieval_still_pays_out() {
    // The same run without [retrieval] deploys as before.
    let mut c = pop_out_with_retrieval(2.0);
    c.space.retrieval = None;
    let (_, rec) = Simulation::new(&c).unwrap().run_recorded(50.0).unwrap();
    assert!(*rec.line_out_m.last().unwrap() > 100.0);
}
