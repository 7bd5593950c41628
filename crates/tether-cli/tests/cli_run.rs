//! End-to-end tests of `tether run`, `tether check` and `tether atmosphere`:
//! the binary is run on a small scenario and its outputs are checked against
//! each other.

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_tether");

/// A small SI scenario: 100 m of line with 10 beads, pop-out, released at
/// 1000 m and 50 m/s. The line is fully out after about 5.5 s and snatches
/// before 10 s; nothing reaches the ground.
const SMALL: &str = common::SMALL_SCENARIO;

const TETHER_LENGTH_M: f64 = 100.0;
const END_TIME_S: f64 = 10.0;
const OUTPUT_RATE_HZ: f64 = 1000.0;

fn write_small(dir: &Path) -> PathBuf {
    let p = dir.join("small.toml");
    fs::write(&p, SMALL).unwrap();
    p
}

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

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = match fs::read_dir(dir) {
        Ok(rd) => rd
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect(),
        Err(_) => Vec::new(),
    };
    v.sort();
    v
}

const OUTPUTS: [&str; 3] = ["run.mcap", "summary.json", "timeseries.csv"];

/// The summary metrics `summary.json` must hold at its top level.
const METRICS: [&str; 21] = [
    "line_fully_out_time_s",
    "snatch_time_s",
    "snatch_load_n",
    "max_tension_n",
    "max_tension_time_s",
    "max_tension_element",
    "max_follower_accel_g",
    "max_line_out_rate_m_s",
    "time_to_steady_state_s",
    "lead_impact_time_s",
    "follower_impact_time_s",
    "lead_range_m",
    "follower_range_m",
    "untethered_lead_range_m",
    "lead_impact_deviation_m",
    "beads_released",
    "end_time_s",
    "steps_accepted",
    "steps_rejected",
    "rhs_evals",
    "wall_time_s",
];

struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    fn read(path: &Path) -> Csv {
        let mut r = csv::Reader::from_path(path).unwrap();
        let header = r.headers().unwrap().iter().map(str::to_string).collect();
        let rows = r
            .records()
            .map(|rec| {
                rec.unwrap()
                    .iter()
                    .map(|x| x.parse::<f64>().unwrap())
                    .collect()
            })
            .collect();
        Csv { header, rows }
    }
    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    }
    fn column(&self, name: &str) -> Vec<f64> {
        let i = self.col(name);
        self.rows.iter().map(|r| r[i]).collect()
    }
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} = {}", v[key]))
}

#[test]
fn run_writes_three_consistent_files() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write_small(tmp.path());
    let out = tmp.path().join("out");
    let o = tether(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // Exactly the three outputs, no temporaries.
    assert_eq!(names_in(&out), OUTPUTS);

    // The table names the metrics and shows "—" for those that did not occur.
    let table = stdout(&o);
    for label in [
        "max tension",
        "snatch time",
        "lead impact time",
        "steps accepted",
    ] {
        assert!(table.contains(label), "{label} missing from\n{table}");
    }
    assert!(table.contains('—'), "{table}");

    let s: Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["program"], "tether");
    assert_eq!(s["version"], env!("CARGO_PKG_VERSION"));
    assert!(s["scenario"].is_object());
    assert_eq!(s["scenario"]["tether"]["beads"], 10);
    for key in METRICS {
        assert!(s.get(key).is_some(), "summary.json lacks {key}");
    }
    // Nothing hits the ground in 10 s from 1000 m.
    assert!(s["lead_impact_time_s"].is_null());
    assert!(s["lead_impact_deviation_m"].is_null());

    let csv = Csv::read(&out.join("timeseries.csv"));
    assert_eq!(
        csv.header,
        [
            "time_s",
            "lead_x_m",
            "lead_y_m",
            "lead_z_m",
            "lead_speed_m_s",
            "follower_x_m",
            "follower_y_m",
            "follower_z_m",
            "follower_speed_m_s",
            "line_out_m",
            "line_out_rate_m_s",
            "reel_resistance_n",
            "tension_lead_end_n",
            "tension_follower_end_n",
            "max_tension_n",
            "max_tension_element",
        ]
    );
    // One row per sample from 0 to the end time.
    let t = csv.column("time_s");
    assert_eq!(t.len(), (END_TIME_S * OUTPUT_RATE_HZ) as usize + 1);
    assert_eq!(t[0], 0.0);
    assert!((t[t.len() - 1] - num(&s, "end_time_s")).abs() < 1e-9);
    assert!(t.windows(2).all(|w| w[1] > w[0]));

    // The sampled tension never exceeds the run's maximum (taken at every
    // step) by more than interpolation, and comes within a few % of it at
    // 1 kHz.
    let max_t = num(&s, "max_tension_n");
    let csv_max = csv.column("max_tension_n").into_iter().fold(0.0, f64::max);
    assert!(max_t > 0.0);
    assert!(csv_max <= max_t * 1.01, "csv {csv_max} > summary {max_t}");
    assert!(csv_max >= max_t * 0.95, "csv {csv_max} << summary {max_t}");
    let rate_max = csv
        .column("line_out_rate_m_s")
        .into_iter()
        .fold(0.0, f64::max);
    let s_rate = num(&s, "max_line_out_rate_m_s");
    assert!(
        rate_max <= s_rate * 1.001 && rate_max >= s_rate * 0.99,
        "{rate_max} vs {s_rate}"
    );
    // max_tension_n is the largest of the element tensions at each sample.
    let (lead_end, follower_end, row_max) = (
        csv.column("tension_lead_end_n"),
        csv.column("tension_follower_end_n"),
        csv.column("max_tension_n"),
    );
    for i in 0..t.len() {
        assert!(
            row_max[i] >= lead_end[i] && row_max[i] >= follower_end[i],
            "row {i}"
        );
    }

    // The line is all out from line_fully_out_time on, and not before.
    let t_out = num(&s, "line_fully_out_time_s");
    let line = csv.column("line_out_m");
    let rate = csv.column("line_out_rate_m_s");
    for i in 0..t.len() {
        if t[i] >= t_out {
            assert!(
                (line[i] - TETHER_LENGTH_M).abs() < 1e-9,
                "t = {}: {}",
                t[i],
                line[i]
            );
            assert_eq!(rate[i], 0.0);
        } else {
            assert!(line[i] < TETHER_LENGTH_M, "t = {}: {}", t[i], line[i]);
        }
    }
    let snatch = num(&s, "snatch_time_s");
    assert!(snatch > t_out && snatch < END_TIME_S);

    // Without an impact, the ranges are the horizontal distances from the
    // release point (0, 0) at the end of the run, i.e. the last row.
    let last = csv.rows.last().unwrap();
    let horiz = |x: &str, y: &str| last[csv.col(x)].hypot(last[csv.col(y)]);
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
    assert!(rel(horiz("lead_x_m", "lead_y_m"), num(&s, "lead_range_m")) < 1e-9);
    assert!(
        rel(
            horiz("follower_x_m", "follower_y_m"),
            num(&s, "follower_range_m")
        ) < 1e-9
    );

    // Events: separation at 0, then the line fully out at its time.
    let events = s["events"].as_array().unwrap();
    assert_eq!(events[0]["kind"], "separation");
    assert_eq!(events[0]["time_s"], 0.0);
    let full = events
        .iter()
        .find(|e| e["kind"] == "line-fully-out")
        .unwrap();
    assert_eq!(full["time_s"].as_f64().unwrap(), t_out);
    let releases = events
        .iter()
        .filter(|e| e["kind"] == "bead-release")
        .count();
    assert_eq!(releases as u64, s["beads_released"].as_u64().unwrap());
}

#[test]
fn json_flag_prints_the_summary_document_only() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write_small(tmp.path());
    let out = tmp.path().join("o");
    let o = tether(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--json",
            "--set",
            "simulation.end_time=2",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let printed: Value = serde_json::from_slice(&o.stdout).expect("stdout is one JSON document");
    for key in METRICS
        .iter()
        .chain(&["program", "version", "scenario", "events"])
    {
        assert!(printed.get(*key).is_some(), "--json output lacks {key}");
    }
    let file: Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(printed, file);
    // The override is in the resolved scenario.
    assert_eq!(printed["scenario"]["simulation"]["end_time"], 2);
    assert_eq!(printed["end_time_s"], 2.0);
}

#[test]
fn default_output_directory_is_named_after_the_scenario() {
    let tmp = tempfile::tempdir().unwrap();
    write_small(tmp.path());
    let o = tether(
        &[
            "run",
            "small.toml",
            "--quiet",
            "--set",
            "simulation.end_time=0.5",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty(), "--quiet printed {}", stdout(&o));
    assert_eq!(names_in(&tmp.path().join("small")), OUTPUTS);
}

#[test]
fn quickstart_scenario_runs() {
    let quickstart = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/quickstart.toml");
    assert!(quickstart.exists(), "{} is shipped", quickstart.display());
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("q");
    let o = tether(
        &[
            "run",
            quickstart.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--json",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(names_in(&out), OUTPUTS);
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    let csv = Csv::read(&out.join("timeseries.csv"));
    assert!(!csv.rows.is_empty());
    let csv_max = csv.column("max_tension_n").into_iter().fold(0.0, f64::max);
    assert!(csv_max <= num(&s, "max_tension_n") * 1.01);
}

#[test]
fn simulation_failure_exits_1_and_leaves_no_output() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write_small(tmp.path());
    // A directory that does not exist yet is not left behind either.
    let fresh = tmp.path().join("fresh/out");
    let o = tether(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            fresh.to_str().unwrap(),
            "--set",
            "simulation.max_steps=10",
        ],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.starts_with("error: "), "{err}");
    assert!(
        err.contains("maximum number of steps (10)") && err.contains("at t = "),
        "{err}"
    );
    assert!(o.stdout.is_empty());
    assert!(!tmp.path().join("fresh").exists());

    // An existing directory keeps a previous run's files untouched and gets
    // no file (not even a temporary) from the failed run.
    let out = tmp.path().join("out");
    let ok = tether(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--set",
            "simulation.end_time=0.5",
        ],
        tmp.path(),
    );
    assert!(ok.status.success(), "{}", stderr(&ok));
    let before: Vec<Vec<u8>> = OUTPUTS
        .iter()
        .map(|f| fs::read(out.join(f)).unwrap())
        .collect();
    let o = tether(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--set",
            "simulation.max_steps=10",
        ],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(names_in(&out), OUTPUTS);
    let after: Vec<Vec<u8>> = OUTPUTS
        .iter()
        .map(|f| fs::read(out.join(f)).unwrap())
        .collect();
    assert_eq!(before, after);
}

#[test]
fn check_prints_the_wave_speed() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write_small(tmp.path());
    let c = (5e4_f64 / 0.01).sqrt();
    let o = tether(&["check", scenario.to_str().unwrap()], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let line = text
        .lines()
        .find(|l| l.starts_with("wave speed"))
        .unwrap_or_else(|| panic!("{text}"));
    let value: f64 = line
        .split_whitespace()
        .rev()
        .nth(1)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("{line}"));
    assert!((value - c).abs() / c < 1e-5, "{value} vs {c}");
    assert!(line.trim_end().ends_with("m/s"), "{line}");
    assert!(text.contains("elements") && text.contains("11"), "{text}");

    let o = tether(&["check", scenario.to_str().unwrap(), "--json"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((num(&v, "wave_speed_m_s") - c).abs() / c < 1e-12);
    assert_eq!(v["elements"], 11);
    assert!((num(&v, "bead_mass_kg") - 0.1).abs() < 1e-12);
    assert!((num(&v, "element_stiffness_n_m") - 5e3).abs() < 1e-9);
    let omega = 2.0 * (5e3_f64 / 0.1).sqrt();
    assert!((num(&v, "omega_max_rad_s") - omega).abs() / omega < 1e-12);
    let h = num(&v, "stable_step_s");
    assert!((h * omega - num(&v, "stability_radius")).abs() < 1e-12);
    assert!((3.0..3.5).contains(&num(&v, "stability_radius")));

    // An invalid scenario: exit 2 and the error.
    let o = tether(
        &[
            "check",
            scenario.to_str().unwrap(),
            "--set",
            "tether.beads=0",
        ],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("tether.beads"), "{}", stderr(&o));
}

#[test]
fn atmosphere_json_is_si() {
    let tmp = tempfile::tempdir().unwrap();
    let o = tether(
        &["atmosphere", "--altitude", "0,11000", "--json"],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(num(&rows[0], "altitude_m"), 0.0);
    assert!((num(&rows[0], "density_kg_m3") - 1.225).abs() < 1e-3);
    assert!((num(&rows[0], "pressure_pa") - 101_325.0).abs() < 0.5);
    assert!((num(&rows[0], "temperature_k") - 288.15).abs() < 1e-9);
    assert!((num(&rows[0], "speed_of_sound_m_s") - 340.294).abs() < 1e-3);
    assert_eq!(num(&rows[1], "altitude_m"), 11000.0);
    assert!((num(&rows[1], "temperature_k") - 216.65).abs() < 0.2);

    // US input: feet in, SI out in JSON; US units in the table.
    let o = tether(
        &[
            "atmosphere",
            "--altitude",
            "1000",
            "--units",
            "us",
            "--json",
        ],
        tmp.path(),
    );
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((num(&v[0], "altitude_m") - 304.8).abs() < 1e-9);
    let o = tether(
        &["atmosphere", "--altitude", "-1000,0", "--units", "us"],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("slug/ft^3") && stdout(&o).contains("518.67"),
        "{}",
        stdout(&o)
    );

    // Out of range: exit 2, the message names the altitude.
    let o = tether(&["atmosphere", "--altitude", "0,90000"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).starts_with("error: ") && stderr(&o).contains("altitude"),
        "{}",
        stderr(&o)
    );
    assert!(o.stdout.is_empty());
}

#[test]
fn version_and_help() {
    let tmp = tempfile::tempdir().unwrap();
    let o = tether(&["--version"], tmp.path());
    assert!(o.status.success());
    assert_eq!(
        stdout(&o).trim(),
        format!("tether {}", env!("CARGO_PKG_VERSION"))
    );
    let o = tether(&["help"], tmp.path());
    assert!(o.status.success());
    for cmd in ["run", "check", "atmosphere"] {
        assert!(stdout(&o).contains(cmd), "{}", stdout(&o));
    }
    let o = tether(&["help", "run"], tmp.path());
    assert!(o.status.success());
    assert!(stdout(&o).contains("--out") && stdout(&o).contains("--set"));
}
