//! The solar-panel swing scenario (the collision Note's Fig. 3 case) runs
//! from the CLI and goes through the Note's stages: free, contact with the
//! panel edge, sliding along it with the tether rebounding off the face, and
//! release. Its contact force is bounded by the line's tension, which for a
//! sub-satellite of mass m swinging at speed v on a line of length L is of
//! the order m v²/L (plus the tiny gravity-gradient share).

use std::path::PathBuf;
use std::process::Command;

fn scenario() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/space/solar-panel-swing.toml")
}

#[test]
fn solar_panel_swing_goes_free_contact_slide_rebound_release() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_tether"))
        .args(["run", scenario().to_str().unwrap(), "--quiet", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    let s = &summary;
    let first = s["first_contact_time_s"].as_f64().expect("a contact");
    assert!(first > 1.0, "free flight first: {first} s");
    assert!(s["contacts"].as_u64().unwrap() >= 1);
    assert!(
        s["face_impacts"].as_u64().unwrap() >= 1,
        "rebound off the face"
    );
    let f = s["max_contact_force_n"].as_f64().unwrap();
    // m v² / L with m = 20 kg, v ≈ 0.61 m/s, L = 20 m is 0.37 N; the swing
    // speeds up as the line wraps the edge (shorter radius) and impacts
    // jerk it, so allow two orders of magnitude, but not a blow-up.
    assert!(f > 0.0 && f < 100.0, "max contact force {f} N");
    // The contact slid along the edge: its points in contacts.csv span more
    // than a centimetre along y (the edge runs along y at x = 15 m).
    let mut r = csv::Reader::from_path(dir.path().join("contacts.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let iy = h.iter().position(|c| c == "point_y_m").unwrap();
    let ix = h.iter().position(|c| c == "point_x_m").unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for rec in r.records() {
        let rec = rec.unwrap();
        let x: f64 = rec[ix].parse().unwrap();
        let y: f64 = rec[iy].parse().unwrap();
        assert!(
            (x - 15.0).abs() < 1e-9,
            "contact off the outer edge: x = {x}"
        );
        lo = lo.min(y);
        hi = hi.max(y);
    }
    assert!(hi - lo > 0.01, "the contact slid {} m", hi - lo);
    // Released after it was made.
    let events = std::fs::read_to_string(dir.path().join("summary.json")).unwrap();
    assert!(events.contains("contact-released"), "no release");
}
