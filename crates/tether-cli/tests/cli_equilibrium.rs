//! `tether check` on a scenario that starts from its static equilibrium
//! (`deployment.initial_shape = "equilibrium"`): it prints the solve's
//! iterations and residual, and `--json` gives them as `equilibrium`.

use std::path::Path;
use std::process::{Command, Output};

fn tether(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tether"))
        .args(args)
        .output()
        .expect("the tether binary runs")
}

#[test]
fn check_reports_the_equilibrium_solve() {
    let tow = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/bench/tow.toml");
    let tow = tow.to_str().unwrap();
    let sets = [
        "--set",
        "tether.beads=20",
        "--set",
        "deployment.initial_shape=\"equilibrium\"",
    ];
    let mut args = vec!["check", tow];
    args.extend(sets);
    let o = tether(&args);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.contains("initial shape: the static equilibrium"),
        "{out}"
    );
    args.push("--json");
    let o = tether(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let e = &v["equilibrium"];
    assert!(e["iterations"].as_u64().unwrap() > 0, "{v}");
    assert!(e["relative_residual"].as_f64().unwrap() < 1e-8, "{v}");
    assert_eq!(e["velocity_m_s"][0].as_f64(), Some(50.0), "{v}");
    // The straight start prints nothing of the kind.
    let o = tether(&["check", tow, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v.get("equilibrium").is_none(), "{v}");
}
