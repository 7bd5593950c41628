//! The snatch load is the peak of the snatch transient (from full
//! deployment to the first distance minimum after the snatch; definition in
//! `tether_core::summary`), not the largest tension of the run: issue 14,
//! item 1, on the thesis' stiffness study and a reel-law scenario, whose
//! largest tension is the tow at the lead's ground impact.

use std::path::{Path, PathBuf};

use tether_app::scenario::{apply_sets, Scenario};
use tether_app::sweep::{run_config_transient, transient_max_tension};
use tether_core::units::POUND_FORCE_N;
use tether_core::Summary;

fn scenario(name: &str, sets: &[&str]) -> Scenario {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(format!("scenarios/frost1999/{name}.toml"));
    let mut s = Scenario::from_path(&p).unwrap();
    let sets: Vec<String> = sets.iter().map(|x| x.to_string()).collect();
    apply_sets(&mut s, &sets).unwrap();
    s
}

/// The snatch window's contract on one run.
fn check_window(s: &Summary) {
    let out = s.line_fully_out_time_s.unwrap();
    let snatch = s.snatch_time_s.unwrap();
    let at = s.snatch_load_time_s.unwrap();
    let load = s.snatch_load_n.unwrap();
    assert!(
        at >= out && at < snatch + 0.5,
        "snatch load at {at} s (out {out} s, snatch {snatch} s)"
    );
    assert!(load <= s.max_tension_n);
    assert_eq!(s.snatches, 1);
    assert_eq!(
        transient_max_tension(s),
        load.max(s.deployment_max_tension_n.unwrap())
    );
}

/// EA = 10,000 lbf (thesis §3.4): the snatch at 6.03 s peaks at about
/// 1049 lbf at 5.98 s; the run's largest tension, 1268 lbf, is the tow at
/// the lead's impact (42.88 s). Before the fix `snatch_load_n` was that
/// 1268 lbf. Stored: 1048.7 lbf (±1 %), at the snatch (±0.1 s).
#[test]
fn regress_snatch_load_of_a_soft_line_is_the_snatch_not_the_impact() {
    let sc = scenario("stiffness", &["tether.stiffness=10000"]);
    let (s, tt) = run_config_transient(sc.config()).unwrap();
    check_window(&s);
    let lbf = |n: f64| n / POUND_FORCE_N;
    let load = lbf(s.snatch_load_n.unwrap());
    println!(
        "snatch {:.3} s, load {load:.1} lbf at {:.3} s; max {:.1} lbf at {:.3} s (lead impact {:?} s); Tt {:.1} lbf",
        s.snatch_time_s.unwrap(),
        s.snatch_load_time_s.unwrap(),
        lbf(s.max_tension_n),
        s.max_tension_time_s,
        s.lead_impact_time_s,
        lbf(tt)
    );
    assert!(
        (load - 1048.7).abs() < 0.01 * 1048.7,
        "snatch load {load} lbf"
    );
    assert!((s.snatch_load_time_s.unwrap() - s.snatch_time_s.unwrap()).abs() < 0.1);
    assert!((s.max_tension_time_s - s.lead_impact_time_s.unwrap()).abs() < 0.05);
    assert!(lbf(s.max_tension_n) > 1200.0);
    assert_eq!(tt, s.snatch_load_n.unwrap(), "Tt is the snatch load");
}

/// The line-out reel law at the thesis' parameters (reel-line-out.toml):
/// the snatch at 13.28 s peaks at 1874 N at 13.25 s; the run's largest
/// tension (5665 N) is again the tow at the lead's impact. Stored: 1874.4 N
/// (±1 %).
#[test]
fn regress_snatch_load_with_a_reel_law() {
    let sc = scenario("reel-line-out", &[]);
    let (s, _) = run_config_transient(sc.config()).unwrap();
    check_window(&s);
    let load = s.snatch_load_n.unwrap();
    assert!(
        (load - 1874.4).abs() < 0.01 * 1874.4,
        "snatch load {load} N"
    );
    assert!(s.max_tension_n > 2.0 * load);
}
