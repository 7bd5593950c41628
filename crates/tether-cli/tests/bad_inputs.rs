//! Bounded and located errors for bad inputs (issue 15, items 9–13, and
//! issue 14 item 10): capped input files, `/dev/zero` and over-cap files
//! refused at once, invalid UTF-8 at file:line:column, TOML syntax errors
//! that name their key, bounded sweep and convergence arguments, a bounded
//! output size, and every command quiet on a closed standard output and
//! clear on a full one.

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_tether");

fn tether(args: &[&str], cwd: &Path) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run tether")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The small scenario, ending at `end_time` s, in `dir`.
fn small(dir: &Path, end_time: f64) -> PathBuf {
    let p = dir.join("small.toml");
    let text = common::SMALL_SCENARIO.replace("end_time = 10", &format!("end_time = {end_time}"));
    fs::write(&p, text).unwrap();
    p
}

/// Exit status 2, one `error:` message containing every `needle`, in less
/// than `secs` seconds.
fn fails_with(args: &[&str], cwd: &Path, needles: &[&str], secs: u64) -> String {
    let start = Instant::now();
    let o = tether(args, cwd);
    let took = start.elapsed();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.starts_with("error: "), "{err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: no {n:?} in {err}");
    }
    assert!(took < Duration::from_secs(secs), "{args:?} took {took:?}");
    err
}

#[cfg(unix)]
#[test]
fn dev_zero_and_over_cap_files_are_refused_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let s = small(d, 0.2);
    let s = s.to_str().unwrap();
    // The scenario itself.
    fails_with(
        &["check", "/dev/zero"],
        d,
        &["/dev/zero", "larger than 64 MiB"],
        10,
    );
    // A sparse file of 3 GiB: refused without being read.
    let big = d.join("big.toml");
    fs::File::create(&big).unwrap().set_len(3 << 30).unwrap();
    fails_with(
        &["check", big.to_str().unwrap()],
        d,
        &["larger than 64 MiB"],
        2,
    );
    // A drag table.
    let with_drag = d.join("drag.toml");
    let text =
        common::SMALL_SCENARIO.replace("area = 0.05\n", "area = 0.05\ndrag = \"/dev/zero\"\n");
    fs::write(&with_drag, text).unwrap();
    fails_with(
        &["check", with_drag.to_str().unwrap()],
        d,
        &["drag table '/dev/zero'", "larger than 64 MiB"],
        10,
    );
    // A limits file.
    fails_with(
        &[
            "optimize",
            s,
            "--law",
            "line-out",
            "--limits",
            "/dev/zero",
            "--out",
            "o",
        ],
        d,
        &["/dev/zero", "larger than 64 MiB"],
        10,
    );
    // Inputs of `tether plot`: an MCAP and an envelope.csv.
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.mcap")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.csv")).unwrap();
    fails_with(
        &["plot", "zero.mcap"],
        d,
        &["unreadable MCAP: not an MCAP file"],
        5,
    );
    fails_with(&["plot", "zero.csv"], d, &["larger than 64 MiB"], 10);
}

#[test]
fn invalid_utf8_is_located() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let mut bytes = b"units = \"si\"\n# a comment\nname = \"caf".to_vec();
    bytes.extend_from_slice(&[0xe9, b'"', b'\n']);
    let bad = d.join("bad.toml");
    fs::write(&bad, &bytes).unwrap();
    let err = fails_with(
        &["check", "bad.toml"],
        d,
        &["bad.toml:3:12: invalid UTF-8: byte 0xe9"],
        10,
    );
    assert!(err.contains("\n 3 | name = \"caf\u{fffd}\""), "{err}");
    // In a drag table: the table's file, line and column.
    fs::write(d.join("cd.csv"), b"mach,cd\n0.5,0.3\n0.9,0.\xff4\n").unwrap();
    let text = common::SMALL_SCENARIO.replace("area = 0.05\n", "area = 0.05\ndrag = \"cd.csv\"\n");
    fs::write(d.join("drag.toml"), text).unwrap();
    fails_with(
        &["check", "drag.toml"],
        d,
        &["cd.csv:3:7:", "lead.drag", "invalid UTF-8: byte 0xff"],
        10,
    );
}

#[test]
fn toml_syntax_errors_name_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let write = |name: &str, text: String| {
        fs::write(d.join(name), text).unwrap();
        name.to_string()
    };
    let dup = write(
        "dup.toml",
        common::SMALL_SCENARIO.replace("beads = 10\n", "beads = 10\nlength = 50\n"),
    );
    let line = common::SMALL_SCENARIO
        .lines()
        .position(|l| l.starts_with("length = 100"))
        .unwrap()
        + 1;
    fails_with(
        &["check", &dup],
        d,
        &[
            ":1: tether.length: invalid TOML: duplicate key",
            &format!("(first defined at line {line})"),
        ],
        10,
    );
    let ovf = write(
        "ovf.toml",
        common::SMALL_SCENARIO.replace("beads = 10", "beads = 99999999999999999999"),
    );
    fails_with(
        &["check", &ovf],
        d,
        &[":9: tether.beads: invalid TOML: integer number overflowed"],
        10,
    );
    let table = write(
        "table.toml",
        format!("{}\n[reel]\nmass = 2\n", common::SMALL_SCENARIO),
    );
    fails_with(
        &["check", &table],
        d,
        &[": reel: invalid TOML: duplicate key"],
        10,
    );
}

#[test]
fn sweep_and_convergence_arguments_are_bounded() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let s = small(d, 0.2);
    let s = s.to_str().unwrap();
    for steps in ["18446744073709551615", "1000000000000", "100001"] {
        fails_with(
            &[
                "envelope",
                s,
                "--param",
                "stiffness",
                "--from",
                "1e4",
                "--to",
                "2e4",
                "--steps",
                steps,
            ],
            d,
            &[&format!("--steps {steps}"), "from 1 to 100000"],
            10,
        );
    }
    // Every value invalid: a usage error before any run; a fractional bead
    // count is rejected as `--set tether.beads=2.5` is.
    let err = fails_with(
        &[
            "envelope", s, "--param", "beads", "--values", "2.5", "--out", "e",
        ],
        d,
        &[
            "no value of --param beads is valid",
            "tether.beads",
            "whole number",
        ],
        10,
    );
    assert!(!d.join("e").exists(), "{err}");
    let set = tether(&["check", s, "--set", "tether.beads=2.5"], d);
    assert_eq!(set.status.code(), Some(2));
    fails_with(
        &[
            "envelope",
            s,
            "--param",
            "stiffness",
            "--values",
            "-1,-2",
            "--out",
            "e",
        ],
        d,
        &["no value of --param stiffness is valid"],
        10,
    );
    // A leading negative value parses; a fractional bead count is its
    // row's error, not a rounded run.
    let o = tether(
        &[
            "envelope", s, "--param", "beads", "--values", "-3,2.5,4", "--out", "e", "--quiet",
        ],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let t = common::Table::read(&d.join("e/envelope.csv"));
    let err_col = t.col("error");
    assert_eq!(t.rows.len(), 3);
    assert!(
        !t.rows[0][err_col].is_empty() && !t.rows[1][err_col].is_empty(),
        "{:?}",
        t.rows
    );
    assert!(
        t.rows[1][err_col].contains("whole number"),
        "{}",
        t.rows[1][err_col]
    );
    assert!(t.rows[2][err_col].is_empty(), "{:?}", t.rows[2]);
    // The scenario's bead limit holds for converge.
    fails_with(
        &["converge", s, "--beads", "10,1000000", "--out", "c"],
        d,
        &["--beads 1000000", "tether.beads", "from 1 to 100000"],
        10,
    );
    assert!(!d.join("c").exists());
}

#[test]
fn output_size_is_bounded_and_checked() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let s = small(d, 10.0);
    let s = s.to_str().unwrap();
    let err = fails_with(
        &[
            "run",
            s,
            "--set",
            "simulation.output_rate=1e7",
            "--out",
            "o",
        ],
        d,
        &[
            "simulation.output_rate",
            "1e7 Hz",
            "at most",
            "more than the 4 GiB",
        ],
        10,
    );
    assert!(!d.join("o").exists(), "{err}");
    // In the file: the error points at the key.
    let text = common::SMALL_SCENARIO.replace("output_rate = 1000", "output_rate = 1e7");
    fs::write(d.join("fast.toml"), text).unwrap();
    let line = common::SMALL_SCENARIO
        .lines()
        .position(|l| l.starts_with("output_rate"))
        .unwrap()
        + 1;
    fails_with(
        &["check", "fast.toml"],
        d,
        &[
            &format!("fast.toml:{line}:15: simulation.output_rate: "),
            "Hz: expected at most",
        ],
        10,
    );
    // Under the limit but large: `tether check` warns; small: no warning.
    let o = tether(&["check", s, "--set", "simulation.output_rate=1e5"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: the outputs will be large"),
        "{}",
        stderr(&o)
    );
    let o = tether(&["check", s], d);
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("outputs: 10001 samples at 1000 Hz, up to about"),
        "{out}"
    );
}

/// Each command, with its arguments, in `d` (a run's outputs in `d/run`,
/// an envelope in `d/env`).
fn commands(d: &Path) -> Vec<Vec<String>> {
    let s = small(d, 0.3);
    let s = s.to_str().unwrap();
    let o = tether(&["run", s, "--out", "run", "--quiet"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = tether(
        &[
            "envelope",
            s,
            "--param",
            "stiffness",
            "--values",
            "2e4,5e4",
            "--out",
            "env",
            "--quiet",
        ],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v = |a: &[&str]| a.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    vec![
        v(&["check", s]),
        v(&["check", s, "--json"]),
        v(&["atmosphere", "--altitude", "0,1000,2000,3000,4000,5000"]),
        v(&["atmosphere", "--altitude", "0,1000", "--json"]),
        v(&["run", s, "--out", "r2"]),
        v(&["run", s, "--out", "r3", "--json"]),
        v(&[
            "envelope",
            s,
            "--param",
            "stiffness",
            "--values",
            "2e4,5e4",
            "--out",
            "e2",
        ]),
        v(&[
            "converge",
            s,
            "--beads",
            "3,4",
            "--deployment",
            "pop-out",
            "--out",
            "c2",
        ]),
        v(&[
            "optimize",
            s,
            "--law",
            "line-out",
            "--starts",
            "1",
            "--max-iters",
            "2",
            "--out",
            "o2",
        ]),
        v(&["plot", "run/run.mcap", "--out", "p2"]),
        v(&["plot", "env/envelope.csv", "--out", "p3"]),
    ]
}

/// Standard output a closed pipe (`| head -0`): status 0, no error message
/// and no panic on standard error. On main `check` and `atmosphere`
/// panicked (status 101).
#[test]
fn every_command_is_quiet_on_a_closed_pipe() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for args in commands(d) {
        let mut child = Command::new(BIN)
            .args(&args)
            .current_dir(d)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Close the reading end before the command writes.
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
        // Only the progress notes of the long commands (`running 2 cases
        // ...`), no error and no panic.
        assert!(
            !err.contains("error") && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
}

/// Standard output a full disk (`> /dev/full`): status 1 and one clear
/// message, no panic.
#[cfg(target_os = "linux")]
#[test]
fn every_command_reports_a_full_standard_output() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for args in commands(d) {
        let full = fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = Command::new(BIN)
            .args(&args)
            .current_dir(d)
            .stdout(full)
            .output()
            .unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        // The one error line, last (after any progress notes).
        assert_eq!(
            err.lines().last(),
            Some("error: cannot write standard output: No space left on device (os error 28)"),
            "{args:?}: {err}"
        );
        assert_eq!(err.matches("error:").count(), 1, "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}
