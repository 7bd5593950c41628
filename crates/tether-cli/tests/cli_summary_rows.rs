//! The printed summary table says what each number is: a range of a body
//! still airborne at the end is marked so, beside the untethered lead's
//! range at its landing (issue 14, item 2); a space run gets space rows,
//! not the drop's (issue 14, item 6).

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_tether");

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs a shipped scenario; gives the printed text and summary.json.
fn run(scenario: &str, dir: &Path, sets: &[&str]) -> (String, serde_json::Value) {
    let mut args = vec![
        "run".to_string(),
        repo().join(scenario).display().to_string(),
        "--out".to_string(),
        dir.display().to_string(),
    ];
    for s in sets {
        args.push("--set".into());
        args.push(s.to_string());
    }
    let out = Command::new(BIN).args(&args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    (String::from_utf8(out.stdout).unwrap(), doc)
}

fn line<'a>(text: &'a str, label: &str) -> &'a str {
    text.lines()
        .find(|l| l.starts_with(&format!("{label}  ")))
        .unwrap_or_else(|| panic!("no row {label:?} in\n{text}"))
}

/// Quickstart (10 s, released at 3000 m): neither body lands, the
/// untethered lead lands at about 25 s. Its range is the range at its
/// landing (documented so), marked as such beside the tethered ranges,
/// which are marked airborne; no deviation. Before the fix the table put
/// 2403 m beside 742 m without a word.
#[test]
fn quickstart_marks_airborne_and_landed_ranges() {
    let dir = tempfile::tempdir().unwrap();
    let (text, doc) = run("scenarios/quickstart.toml", dir.path(), &[]);
    assert!(doc["lead_impact_time_s"].is_null());
    let t_ref = doc["untethered_lead_impact_time_s"].as_f64().unwrap();
    assert!(t_ref > doc["end_time_s"].as_f64().unwrap(), "{t_ref}");
    assert!(doc["lead_impact_deviation_m"].is_null());
    assert!(
        line(&text, "lead range").contains("airborne at the end, 10 s"),
        "{text}"
    );
    assert!(
        line(&text, "follower range").contains("airborne at the end"),
        "{text}"
    );
    let u = line(&text, "untethered lead range");
    assert!(
        u.contains("at its landing") && u.contains("still airborne"),
        "{text}"
    );
}

/// A run long enough for the lead to land: its range is at impact.
#[test]
fn landed_ranges_are_marked_at_impact() {
    let dir = tempfile::tempdir().unwrap();
    let (text, doc) = run(
        "scenarios/quickstart.toml",
        dir.path(),
        &["simulation.end_time=40", "simulation.output_rate=5"],
    );
    let ti = doc["lead_impact_time_s"].as_f64().unwrap();
    assert!(line(&text, "lead range").contains("at impact"), "{text}");
    let u = line(&text, "untethered lead range");
    assert!(
        u.contains("at its landing") && !u.contains("airborne"),
        "{text}"
    );
    assert!(ti < 40.0);
}

/// A space run (the solar-panel swing): contact rows, none of the drop's.
#[test]
fn space_run_has_space_rows() {
    let dir = tempfile::tempdir().unwrap();
    let (text, _) = run(
        "scenarios/space/solar-panel-swing.toml",
        dir.path(),
        &["simulation.output_rate=2"],
    );
    for absent in [
        "untethered lead range",
        "time to steady state",
        "lead range",
        "follower range",
        "lead impact time",
        "snatch load",
    ] {
        assert!(
            !text.lines().any(|l| l.starts_with(&format!("{absent}  "))),
            "{absent} in\n{text}"
        );
    }
    for present in [
        "contacts",
        "max contact force",
        "time in contact",
        "max tension",
    ] {
        line(&text, present);
    }
}

/// `tether plot` of a space run draws the space figures: the line and the
/// panels in the orbit plane and from above, contact force and active
/// contacts, contact positions along the edges — not altitude against
/// range.
#[test]
fn space_plot_draws_space_figures() {
    let dir = tempfile::tempdir().unwrap();
    run(
        "scenarios/space/solar-panel-swing.toml",
        dir.path(),
        &["simulation.output_rate=2"],
    );
    let figs = dir.path().join("figs");
    let out = Command::new(BIN)
        .args([
            "plot",
            dir.path().join("run.mcap").to_str().unwrap(),
            "--out",
            figs.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in tether_cli::plot::SPACE_FIGURES {
        let png = std::fs::read(figs.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert_eq!(&png[1..4], b"PNG", "{f}");
    }
    assert!(!figs.join("trajectory.png").exists());
    // The record knows the panels and the contacts.
    let rec = tether_cli::plot::read_run(&dir.path().join("run.mcap")).unwrap();
    assert!(rec.is_space());
    assert_eq!(rec.quads().len(), 2);
    assert_eq!(rec.quads()[0].1[1], [15.0, 2.0, 4.0]);
    assert!(rec.contacts.iter().any(|c| !c.contacts.is_empty()));
}
