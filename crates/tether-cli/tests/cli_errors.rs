//! Scenario and usage errors of the `tether` binary: exit status 2, an
//! `error: ` message on stderr naming the culprit key (and file:line:column
//! for mistakes in a file), and no output file.

mod common;

use std::fs;
use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_tether");

const GOOD: &str = common::SMALL_SCENARIO;

/// Line of `needle` in `GOOD` (1-based).
fn line_of(needle: &str) -> usize {
    GOOD.lines()
        .position(|l| l.starts_with(needle))
        .expect(needle)
        + 1
}

fn tether(args: &[&str], cwd: &Path) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run tether")
}

/// Runs `tether run FILE --out DIR ARGS` with `text` as the file, checks exit
/// status 2, an `error:` line and that DIR got no file; returns stderr.
fn run_fails(text: Option<&str>, extra: &[&str]) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("scenario.toml");
    if let Some(text) = text {
        fs::write(&file, text).unwrap();
    }
    // One output directory that does not exist and one that does.
    let missing = tmp.path().join("out-new");
    let existing = tmp.path().join("out-old");
    fs::create_dir(&existing).unwrap();
    let mut last = String::new();
    for out in [&missing, &existing] {
        let mut args = vec![
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = tether(&args, tmp.path());
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(2), "stderr: {err}");
        assert!(err.starts_with("error: "), "{err}");
        assert!(
            o.stdout.is_empty(),
            "{}",
            String::from_utf8_lossy(&o.stdout)
        );
        assert!(!missing.exists(), "{} was created", missing.display());
        assert_eq!(
            fs::read_dir(&existing).unwrap().count(),
            0,
            "files left in the out dir"
        );
        last = err;
    }
    // `check` rejects it the same way.
    let mut args = vec!["check", file.to_str().unwrap()];
    args.extend(extra.iter().copied().filter(|a| *a != "--quiet"));
    let o = tether(&args, tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&o.stderr), last);
    last
}

#[test]
fn the_good_scenario_is_good() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("scenario.toml");
    fs::write(&file, GOOD).unwrap();
    let o = tether(&["check", file.to_str().unwrap()], tmp.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn malformed_toml() {
    let text = GOOD.replace("[tether]", "[tether");
    let err = run_fails(Some(&text), &[]);
    let at = format!("scenario.toml:{}:", line_of("[tether]"));
    assert!(err.contains(&at), "{err}");
    assert!(err.contains("TOML"), "{err}");
}

#[test]
fn unknown_key() {
    let text = GOOD.replace("stiffness = 5e4", "stifness = 5e4");
    let err = run_fails(Some(&text), &[]);
    let at = format!("scenario.toml:{}:1: tether.stifness", line_of("stiffness"));
    assert!(err.contains(&at), "{err}");
    assert!(err.contains("stiffness"), "no suggestion in {err}");
}

#[test]
fn wrong_type() {
    let text = GOOD.replace("beads = 10", "beads = \"ten\"");
    let err = run_fails(Some(&text), &[]);
    let at = format!("scenario.toml:{}:9: tether.beads", line_of("beads"));
    assert!(err.contains(&at), "{err}");
    // The caret snippet shows the source line.
    assert!(err.contains("beads = \"ten\""), "{err}");
}

#[test]
fn out_of_range() {
    let text = GOOD.replace("length = 100", "length = -100");
    let err = run_fails(Some(&text), &[]);
    let at = format!("scenario.toml:{}:", line_of("length"));
    assert!(err.contains(&at) && err.contains("tether.length"), "{err}");
    assert!(err.contains("-100"), "{err}");
}

#[test]
fn missing_file() {
    let err = run_fails(None, &[]);
    assert!(err.contains("scenario.toml"), "{err}");
}

#[test]
fn bad_set_unknown_key() {
    let err = run_fails(Some(GOOD), &["--set", "tether.lenght=5"]);
    assert!(
        err.contains("--set:1:") && err.contains("tether.lenght"),
        "{err}"
    );
}

#[test]
fn bad_set_wrong_type() {
    let err = run_fails(Some(GOOD), &["--set", "tether.beads=abc"]);
    assert!(err.contains("--set:1:14: tether.beads"), "{err}");
}

#[test]
fn bad_set_out_of_range() {
    let err = run_fails(Some(GOOD), &["--set", "simulation.end_time=-1"]);
    assert!(err.contains("simulation.end_time"), "{err}");
}

#[test]
fn bad_set_syntax() {
    let err = run_fails(Some(GOOD), &["--set", "tether.beads"]);
    assert!(err.contains("tether.beads"), "{err}");
}

#[test]
fn bad_output_rate() {
    let err = run_fails(Some(GOOD), &["--set", "simulation.output_rate=0"]);
    assert!(err.contains("simulation.output_rate"), "{err}");
}

#[test]
fn usage_errors_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    for args in [
        &["run"][..],
        &["run", "x.toml", "--bogus"],
        &["atmosphere"],
        &["atmosphere", "--altitude", "high"],
        &["atmosphere", "--altitude", "0", "--units", "imperial"],
        &["frobnicate"],
        &[],
    ] {
        let o = tether(args, tmp.path());
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

/// SIGINT during a run removes the run's temporary files: nothing partial
/// is left in the output directory.
#[cfg(unix)]
#[test]
fn interrupted_run_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let scenario =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/frost1999/nominal.toml");
    let mut child = Command::new(BIN)
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run has started writing (its temporaries exist), then interrupt.
    let started = std::time::Instant::now();
    while started.elapsed().as_secs_f64() < 20.0 {
        let n = fs::read_dir(&out).map(|d| d.count()).unwrap_or(0);
        if n > 0 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let status = child.wait().unwrap();
    if status.success() {
        // The run finished before the signal arrived: then all files are whole.
        assert!(out.join("summary.json").exists());
        return;
    }
    assert_eq!(status.code(), Some(130), "{status:?}");
    let left: Vec<_> = fs::read_dir(&out)
        .map(|d| d.map(|e| e.unwrap().file_name()).collect())
        .unwrap_or_default();
    assert!(left.is_empty(), "files left after the interrupt: {left:?}");
}
