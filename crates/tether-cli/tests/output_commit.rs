//! The outputs of `tether run` are one unit (issue 15, items 1–4): two runs
//! racing into one directory never mix their files; a failed commit leaves
//! the previous files byte-identical; planted links are not followed; an
//! interrupt during the commit leaves one run's files and a message that
//! says which; stale files tether owns are replaced, other files kept; an
//! interrupted run leaves no directory it created; a scenario file that the
//! outputs would overwrite is refused.
//!
//! Each run is told apart by its release altitude, which appears in all
//! three files: the first row of `timeseries.csv` (`lead_z_m` at t = 0),
//! the resolved scenario in `summary.json` and the scenario metadata of
//! `run.mcap`.

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_tether");

fn write_small(dir: &Path) -> PathBuf {
    let p = dir.join("small.toml");
    fs::write(&p, common::SMALL_SCENARIO).unwrap();
    p
}

/// `tether run SCENARIO --out OUT --quiet` at release altitude `altitude`
/// (m), ending at `end_time` (s); not waited for.
fn spawn_run(
    scenario: &Path,
    out: &Path,
    altitude: u32,
    end_time: f64,
    env: &[(&str, &str)],
) -> Child {
    let mut c = Command::new(BIN);
    c.args([
        "run",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ])
    .args(["--set", &format!("release.altitude={altitude}")])
    .args(["--set", &format!("simulation.end_time={end_time}")])
    .stdout(Stdio::piped())
    .stderr(Stdio::piped());
    for (k, v) in env {
        c.env(k, v);
    }
    c.spawn().expect("start tether")
}

fn run(scenario: &Path, out: &Path, altitude: u32) -> Output {
    spawn_run(scenario, out, altitude, 0.2, &[])
        .wait_with_output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

const OUTPUTS: [&str; 3] = ["run.mcap", "summary.json", "timeseries.csv"];

/// The release altitude (m) each output file says its run had.
fn altitudes(dir: &Path) -> [f64; 3] {
    let summary: Value =
        serde_json::from_slice(&fs::read(dir.join("summary.json")).unwrap()).unwrap();
    let from_summary = summary["scenario"]["release"]["altitude"]
        .as_f64()
        .expect("release.altitude in summary.json");
    let csv = common::Table::read(&dir.join("timeseries.csv"));
    let from_csv: f64 = csv.rows[0][csv.col("lead_z_m")].parse().unwrap();
    let bytes = fs::read(dir.join("run.mcap")).unwrap();
    let mut from_mcap = f64::NAN;
    for rec in mcap::read::LinearReader::new(&bytes).unwrap() {
        if let mcap::records::Record::Metadata(md) = rec.unwrap() {
            if md.name == "scenario" {
                let s: Value = serde_json::from_str(&md.metadata["json"]).unwrap();
                from_mcap = s["release"]["altitude"].as_f64().unwrap();
            }
        }
    }
    [from_csv, from_summary, from_mcap]
}

/// Which run (by altitude) every file of `dir` comes from; panics on a mix.
fn one_run(dir: &Path) -> f64 {
    let a = altitudes(dir);
    assert!(
        a[0] == a[1] && a[1] == a[2],
        "files of different runs in {}: {a:?}",
        dir.display()
    );
    a[0]
}

fn no_leftovers(dir: &Path) {
    let left: Vec<String> = names_in(dir)
        .into_iter()
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "left in {}: {left:?}", dir.display());
}

#[test]
fn racing_runs_never_mix_their_files() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write_small(tmp.path());
    let out = tmp.path().join("out");
    for trial in 0..50 {
        let a = spawn_run(&scenario, &out, 1000, 0.2, &[]);
        let b = spawn_run(&scenario, &out, 1001, 0.2, &[]);
        let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
        assert!(a.status.success(), "trial {trial}: {}", stderr(&a));
        assert!(b.status.success(), "trial {trial}: {}", stderr(&b));
        assert_eq!(names_in(&out), OUTPUTS, "trial {trial}");
        let alt = one_run(&out);
        assert!(alt == 1000.0 || alt == 1001.0, "{alt}");
    }
}

/// A directory in the place of one output (where the commit's last rename
/// went on main): the run fails with status 1 naming it, and every file of
/// the previous run is still there, byte for byte.
#[test]
fn a_failed_commit_leaves_the_previous_files_byte_identical() {
    for blocked in ["summary.json", "run.mcap", "timeseries.csv"] {
        let tmp = tempfile::tempdir().unwrap();
        let scenario = write_small(tmp.path());
        let out = tmp.path().join("out");
        assert!(run(&scenario, &out, 1000).status.success());
        fs::remove_file(out.join(blocked)).unwrap();
        fs::create_dir(out.join(blocked)).unwrap();
        fs::write(out.join(blocked).join("inside"), "keep me").unwrap();
        let before: Vec<(String, Vec<u8>)> = OUTPUTS
            .iter()
            .filter(|n| **n != blocked)
            .map(|n| (n.to_string(), fs::read(out.join(n)).unwrap()))
            .collect();
        let o = run(&scenario, &out, 1001);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.starts_with("error: ") && err.contains(blocked), "{err}");
        assert!(err.contains("a directory"), "{err}");
        for (n, bytes) in &before {
            assert_eq!(
                &fs::read(out.join(n)).unwrap(),
                bytes,
                "{blocked}: {n} changed"
            );
        }
        assert_eq!(
            fs::read_to_string(out.join(blocked).join("inside")).unwrap(),
            "keep me"
        );
        assert_eq!(names_in(&out), OUTPUTS);
    }
}

/// Symbolic links planted where main's temporaries went
/// (`.<name>.tmp-<pid>`, for the next hundred process ids) and at the final
/// names: no file outside the directory is written through them.
#[cfg(unix)]
#[test]
fn planted_links_are_not_followed() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write_small(tmp.path());
    let out = tmp.path().join("out");
    fs::create_dir(&out).unwrap();
    let victim = tmp.path().join("victim");
    fs::write(&victim, "precious").unwrap();
    std::os::unix::fs::symlink(&victim, out.join("summary.json")).unwrap();
    // Process ids are handed out in turn: the next run's is near this one.
    let mut probe = Command::new("true").spawn().unwrap();
    let next = probe.id();
    probe.wait().unwrap();
    let mut planted = Vec::new();
    for pid in next..next + 100 {
        for name in ["summary.json", "timeseries.csv", "run.mcap"] {
            let p = out.join(format!(".{name}.tmp-{pid}"));
            std::os::unix::fs::symlink(&victim, &p).unwrap();
            planted.push(p);
        }
    }
    let o = run(&scenario, &out, 1000);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(fs::read_to_string(&victim).unwrap(), "precious");
    // The link at summary.json was replaced by the file, not written through.
    assert!(!fs::symlink_metadata(out.join("summary.json"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(one_run(&out), 1000.0);
    for p in &planted {
        assert!(fs::symlink_metadata(p).unwrap().file_type().is_symlink());
    }
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{sig}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
}

/// Waits until `dir` holds an entry starting with `prefix`.
fn wait_for_entry(dir: &Path, prefix: &str, limit: Duration) -> bool {
    let start = Instant::now();
    while start.elapsed() < limit {
        if fs::read_dir(dir)
            .map(|d| {
                d.flatten()
                    .any(|e| e.file_name().to_string_lossy().starts_with(prefix))
            })
            .unwrap_or(false)
        {
            return true;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    false
}

/// SIGINT (and SIGTERM) while a commit is under way — renames slowed to
/// 0.3 s by the test hook, as on a slow network filesystem: the commit
/// completes, the message says the outputs were written, and every file is
/// the new run's. On main the message said "no output was written" beside
/// the new run's timeseries.csv.
#[test]
fn an_interrupt_during_the_commit_leaves_one_runs_files_and_says_which() {
    for sig in ["INT", "TERM"] {
        let tmp = tempfile::tempdir().unwrap();
        let scenario = write_small(tmp.path());
        let out = tmp.path().join("out");
        assert!(run(&scenario, &out, 1000).status.success());
        let child = spawn_run(
            &scenario,
            &out,
            1001,
            0.2,
            &[("TETHER_TEST_COMMIT_DELAY_MS", "300")],
        );
        // The commit has begun when the old files' directory appears.
        assert!(
            wait_for_entry(&out, ".tether-old-", Duration::from_secs(20)),
            "no commit seen"
        );
        std::thread::sleep(Duration::from_millis(350));
        signal(&child, sig);
        let o = child.wait_with_output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(130), "{sig}: {err}");
        assert!(
            err.contains("interrupted: the complete outputs in")
                && err.contains("had been written"),
            "{sig}: {err}"
        );
        assert!(!err.contains("no output was written"), "{err}");
        assert_eq!(names_in(&out), OUTPUTS);
        assert_eq!(one_run(&out), 1001.0);
    }
}

/// SIGINT while the run is still computing: nothing is committed, the
/// previous files stay, the message says so, and no staging directory or
/// directory the run created is left.
#[test]
fn an_interrupt_before_the_commit_writes_nothing_and_leaves_no_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write_small(tmp.path());
    let out = tmp.path().join("out");
    assert!(run(&scenario, &out, 1000).status.success());
    let before: Vec<Vec<u8>> = OUTPUTS
        .iter()
        .map(|n| fs::read(out.join(n)).unwrap())
        .collect();
    let fresh = tmp.path().join("fresh/a/b");
    for dir in [&out, &fresh] {
        // A long run (about a minute of work) that is stopped early.
        let child = spawn_run(&scenario, dir, 30000, 600.0, &[]);
        let parent = if dir == &out {
            out.clone()
        } else {
            fresh.clone()
        };
        assert!(wait_for_entry(
            &parent,
            ".tether-new-",
            Duration::from_secs(20)
        ));
        std::thread::sleep(Duration::from_millis(100));
        signal(&child, "INT");
        let o = child.wait_with_output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(130), "{err}");
        assert!(err.contains("interrupted: no output was written"), "{err}");
    }
    let after: Vec<Vec<u8>> = OUTPUTS
        .iter()
        .map(|n| fs::read(out.join(n)).unwrap())
        .collect();
    assert!(before == after, "the previous files changed");
    no_leftovers(&out);
    assert!(
        !tmp.path().join("fresh").exists(),
        "created directories left behind"
    );
}

/// Files tether owns in a run's directory (summary.json, timeseries.csv,
/// run.mcap, contacts.csv) are replaced as a set: a contacts.csv that this
/// run does not write goes; files of other names stay.
#[test]
fn stale_owned_files_are_removed_and_others_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write_small(tmp.path());
    let out = tmp.path().join("out");
    fs::create_dir(&out).unwrap();
    fs::write(out.join("contacts.csv"), "time_s,contact\n0,1\n").unwrap();
    fs::write(out.join("notes.txt"), "mine").unwrap();
    fs::write(out.join("shape_sequence.png"), "a figure").unwrap();
    let o = run(&scenario, &out, 1000);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        names_in(&out),
        [
            "notes.txt",
            "run.mcap",
            "shape_sequence.png",
            "summary.json",
            "timeseries.csv"
        ]
    );
    assert_eq!(fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
}

/// A scenario file inside its own output directory under an output's name
/// is refused (status 2) and left as it is.
#[test]
fn a_scenario_the_outputs_would_overwrite_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    fs::create_dir(&out).unwrap();
    for name in ["summary.json", "timeseries.csv"] {
        let scenario = out.join(name);
        fs::write(&scenario, common::SMALL_SCENARIO).unwrap();
        // Given through another spelling of the path, too.
        let shown = tmp.path().join("out/../out").join(name);
        let o = Command::new(BIN)
            .args([
                "run",
                shown.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains("inside the output directory") && err.contains(name),
            "{err}"
        );
        assert_eq!(
            fs::read_to_string(&scenario).unwrap(),
            common::SMALL_SCENARIO
        );
        fs::remove_file(&scenario).unwrap();
    }
    assert!(names_in(&out).is_empty());
}
