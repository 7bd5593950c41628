//! `tether check`'s step estimate against the steps the run then takes, and
//! its warning when a run cannot finish within `simulation.max_steps`
//! ("valid, but …"). Short runs (20 beads, a few seconds simulated).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../scenarios/frost1999/{name}.toml"))
}

fn tether(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tether"))
        .args(args)
        .output()
        .expect("the tether binary runs")
}

fn json(o: &Output) -> Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

#[test]
fn val_check_estimate_is_of_the_order_of_the_steps_taken() {
    // DOPRI5 runs: the estimate is its stability bound.
    let tmp = tempfile::tempdir().unwrap();
    for (name, sets) in [
        (
            "all-out",
            [
                "tether.beads=20",
                "simulation.end_time=6",
                "simulation.output_rate=10",
                "simulation.integrator=\"dopri5\"",
            ],
        ),
        (
            "nominal",
            [
                "tether.beads=20",
                "simulation.end_time=8",
                "simulation.output_rate=10",
                "simulation.integrator=\"dopri5\"",
            ],
        ),
    ] {
        let path = scenario(name);
        let mut args = vec!["check", path.to_str().unwrap(), "--json"];
        for s in &sets {
            args.extend(["--set", s]);
        }
        let check = json(&tether(&args));
        assert_eq!(check["valid"], true);
        assert_eq!(check["within_max_steps"], true);
        let estimate = check["expected_steps"].as_f64().unwrap();

        let out = tmp.path().join(name);
        let mut args = vec![
            "run",
            path.to_str().unwrap(),
            "--json",
            "--out",
            out.to_str().unwrap(),
        ];
        for s in &sets {
            args.extend(["--set", s]);
        }
        let run = json(&tether(&args));
        let steps = run["steps_accepted"].as_f64().unwrap();
        assert!(
            estimate <= 2.0 * steps && estimate >= steps / 2.0,
            "{name}: check estimated {estimate} steps, the run took {steps}"
        );
    }
}

#[test]
fn check_warns_when_the_run_cannot_finish_within_max_steps() {
    let path = scenario("all-out");
    // The estimate is DOPRI5's stability bound: it holds a DOPRI5 run.
    let base = [
        "tether.beads=20",
        "simulation.end_time=6",
        "simulation.integrator=\"dopri5\"",
    ];
    let mut args = vec!["check", path.to_str().unwrap()];
    for s in &base {
        args.extend(["--set", s]);
    }
    args.extend(["--set", "simulation.max_steps=1000"]);
    let o = tether(&args);
    assert!(o.status.success(), "still a valid scenario");
    let out = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    let first = out.lines().next().unwrap_or_default();
    assert!(first.contains("valid, but"), "{out}");
    assert!(first.contains("simulation.max_steps = 1000"), "{first}");
    assert!(
        err.contains("warning:") && err.contains("max_steps"),
        "{err}"
    );

    args.push("--json");
    let v = json(&tether(&args));
    assert_eq!(v["valid"], true);
    assert_eq!(v["within_max_steps"], false);
    assert!(v["warnings"][0].as_str().unwrap().contains("max_steps"));

    // And the run does stop at the limit, as warned.
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("r");
    let mut run = vec![
        "run",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ];
    for s in &base {
        run.extend(["--set", s]);
    }
    run.extend(["--set", "simulation.max_steps=1000"]);
    let o = tether(&run);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("max_steps"));

    // Within the limit: no warning.
    let mut args = vec!["check", path.to_str().unwrap()];
    for s in &base {
        args.extend(["--set", s]);
    }
    let o = tether(&args);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(!out.contains("but"), "{out}");
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn converge_warns_before_a_run_predicted_to_fail() {
    // 200 beads all-out from zero line out: the stability estimate is far
    // beyond the step limit set here, so the warning comes before any run
    // (which then stops at the limit at once).
    let tmp = tempfile::tempdir().unwrap();
    let path = scenario("convergence");
    let out = tmp.path().join("c");
    let o = tether(&[
        "converge",
        path.to_str().unwrap(),
        "--beads",
        "200",
        "--deployment",
        "all-out",
        "--set",
        "simulation.max_steps=200",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning: the 200-bead all-out run is estimated to need at least about"),
        "{err}"
    );
    assert!(err.contains("simulation.max_steps = 200"), "{err}");
}

#[test]
fn check_does_not_hold_an_auto_run_to_the_dopri5_bound() {
    // Under "auto" (the default) the W-method takes the stiff phases: the
    // bound is marked as not binding and the expected range printed; the
    // nominal drop takes 23,901 steps under auto, inside that range.
    let path = scenario("nominal");
    let o = tether(&["check", path.to_str().unwrap()]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("DOPRI5 steps at its stability bound*"),
        "{out}"
    );
    assert!(out.contains("steps expected (W-method), from"), "{out}");
    assert!(out.contains("not held to DOPRI5's bound"), "{out}");
    let v = json(&tether(&["check", path.to_str().unwrap(), "--json"]));
    assert_eq!(v["stability_bound_binds"], false);
    let bound = v["expected_steps"].as_f64().unwrap();
    let (lo, hi) = tether_cli::commands::check::W_METHOD_STEP_RATIOS;
    assert!(lo * bound < 23_901.0 && 23_901.0 < hi * bound, "{bound}");
    // Under "dopri5" the bound is the run's, as before.
    let o = tether(&[
        "check",
        path.to_str().unwrap(),
        "--set",
        "simulation.integrator=\"dopri5\"",
        "--json",
    ]);
    assert_eq!(json(&o)["stability_bound_binds"], true);
}
