//! Scenario files: the shipped scenarios, US → SI conversion, every error
//! class with its exact position, `--set`, round trips, and a no-panic fuzz.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use tether_app::scenario::{apply_sets, ErrorKind, Scenario, ScenarioError, Units};
use tether_core::units::{FOOT_M, POUND_FORCE_N};
use tether_core::SystemConfig;

/// The repository root (the workspace holding `scenarios/`).
fn root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let up = manifest.join("../..");
    if up.join("scenarios").is_dir() {
        return up;
    }
    // Built from a copy of the crate elsewhere: go up from this file.
    Path::new(file!())
        .ancestors()
        .nth(4)
        .map(Path::to_path_buf)
        .unwrap_or(up)
}

fn scenario_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            // `studies/` holds study specs (dispersion), not scenarios.
            if p.file_name().is_some_and(|n| n == "out" || n == "studies") {
                continue;
            }
            scenario_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "toml") {
            out.push(p);
        }
    }
}

fn nominal_path() -> PathBuf {
    root().join("scenarios/frost1999/nominal.toml")
}

fn nominal_text() -> String {
    std::fs::read_to_string(nominal_path()).unwrap()
}

/// A small valid SI scenario, one key per line (line numbers in comments).
const BASE: &str = "\
name = \"t\"
[release]
altitude = 1000
velocity = [100, 0, 0]
[lead]
mass = 100
area = 0.03
[follower]
mass = 5
area = 0.2
[tether]
length = 100
linear_density = 0.01
diameter = 0.003
stiffness = 50000
beads = 10
[reel]
radius = 0.05
";

/// BASE with line `n` (1-based) replaced by `with` (which may span lines).
fn edit(n: usize, with: &str) -> String {
    let mut lines: Vec<&str> = BASE.lines().collect();
    lines[n - 1] = with;
    lines.join("\n") + "\n"
}

fn err(text: &str) -> ScenarioError {
    match Scenario::from_str(text, "t.toml", Path::new(".")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

fn assert_at(e: &ScenarioError, file: &str, line: usize, column: usize, key: &str) {
    assert_eq!(e.file, file, "{e}");
    assert_eq!(e.line, Some(line), "{e}");
    assert_eq!(e.column, Some(column), "{e}");
    assert_eq!(e.key.as_deref(), Some(key), "{e}");
    let text = e.to_string();
    let head = text.lines().next().unwrap();
    assert!(
        head.starts_with(&format!("{file}:{line}:{column}: {key}: ")),
        "{text}"
    );
}

/// Compares two JSON trees; numbers within `rel` relative.
fn close(a: &serde_json::Value, b: &serde_json::Value, rel: f64, path: &str) {
    use serde_json::Value as J;
    match (a, b) {
        (J::Number(x), J::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            let tol = rel * x.abs().max(y.abs());
            assert!((x - y).abs() <= tol, "{path}: {x} vs {y}");
        }
        (J::Object(x), J::Object(y)) => {
            let mut kx: Vec<_> = x.keys().collect();
            let mut ky: Vec<_> = y.keys().collect();
            kx.sort();
            ky.sort();
            assert_eq!(kx, ky, "{path}");
            for k in kx {
                close(&x[k], &y[k], rel, &format!("{path}.{k}"));
            }
        }
        (J::Array(x), J::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}");
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                close(p, q, rel, &format!("{path}[{i}]"));
            }
        }
        _ => assert_eq!(a, b, "{path}"),
    }
}

fn same_config(a: &SystemConfig, b: &SystemConfig) {
    close(
        &serde_json::to_value(a).unwrap(),
        &serde_json::to_value(b).unwrap(),
        1e-12,
        "config",
    );
}

// ---------------------------------------------------------------- shipped files

#[test]
fn every_shipped_scenario_loads_and_validates() {
    let mut files = Vec::new();
    scenario_files(&root().join("scenarios"), &mut files);
    assert!(files.len() >= 9, "{files:?}");
    for f in &files {
        let s = Scenario::from_path(f).unwrap_or_else(|e| panic!("{}:\n{e}", f.display()));
        s.config().validate().unwrap();
        assert!(
            s.warnings().is_empty(),
            "{}: {:?}",
            f.display(),
            s.warnings()
        );
        assert_eq!(s.path(), Some(f.as_path()));
        assert!(!s.name().is_empty());
        // The resolved document reads back to the same configuration.
        let again = Scenario::from_str(&s.to_toml(), "again.toml", f.parent().unwrap()).unwrap();
        assert_eq!(again.config(), s.config(), "{}", f.display());
    }
}

#[test]
fn nominal_matches_the_engine_nominal_field_by_field() {
    let s = Scenario::from_path(&nominal_path()).unwrap();
    assert_eq!(s.units(), Units::Us);
    assert_eq!(s.name(), "frost1999-nominal");
    assert_eq!(s.output_rate_hz(), 100.0);
    same_config(s.config(), &SystemConfig::frost1999_nominal());
    // A few fields spelled out, as an independent check of the factors.
    let c = s.config();
    assert!((c.lead.mass_kg - 1962.0 * 0.453_592_37).abs() < 1e-9);
    assert!((c.tether.length_m - 304.8).abs() < 1e-12);
    assert!((c.tether.axial_stiffness_n - 62_500.0 * POUND_FORCE_N).abs() < 1e-6);
    assert!((c.initial.lead_position_m[2] - 25_000.0 * FOOT_M).abs() < 1e-9);
    assert!((c.initial.lead_velocity_m_s[0] - 152.4).abs() < 1e-12);
}

#[test]
fn study_files_differ_from_nominal_only_where_they_say() {
    let load = |f: &str| {
        Scenario::from_path(&root().join("scenarios/frost1999").join(f))
            .unwrap()
            .config()
            .clone()
    };
    let nominal = SystemConfig::frost1999_nominal();
    for f in [
        "drag-ratio-mass1pct.toml",
        "stiffness.toml",
        "convergence.toml",
    ] {
        same_config(&load(f), &nominal);
    }
    let mut heavy = nominal.clone();
    heavy.follower.mass_kg = nominal.lead.mass_kg;
    same_config(&load("drag-ratio-mass100pct.toml"), &heavy);

    let c = load("reel-line-out.toml");
    match c.reel.resistance {
        tether_core::reel::ResistanceLaw::LineOut {
            gain_n_per_m,
            threshold_m,
        } => {
            assert!((gain_n_per_m - 0.2511 * POUND_FORCE_N / FOOT_M).abs() < 1e-12);
            assert!((threshold_m - 314.83 * FOOT_M).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
    let c = load("reel-line-out-rate.toml");
    match c.reel.resistance {
        tether_core::reel::ResistanceLaw::LineOutRate {
            gain_n_s2_per_m2,
            threshold_m_s,
        } => {
            assert!((gain_n_s2_per_m2 - 1697.26 * POUND_FORCE_N / (FOOT_M * FOOT_M)).abs() < 1e-9);
            assert!((threshold_m_s - 42.62 * FOOT_M).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        load("all-out.toml").deployment,
        tether_core::config::Deployment::AllOut { .. }
    ));
}

#[test]
fn quickstart_is_small_and_si() {
    let s = Scenario::from_path(&root().join("scenarios/quickstart.toml")).unwrap();
    assert_eq!(s.units(), Units::Si);
    let c = s.config();
    assert_eq!(c.tether.beads, 20);
    assert_eq!(c.solver.end_time_s, 10.0);
    assert_eq!(c.lead.mass_kg, 100.0);
    assert_eq!(c.follower.mass_kg, 5.0);
    assert_eq!(c.tether.length_m, 100.0);
}

// ---------------------------------------------------------------- error classes

#[test]
fn malformed_toml() {
    let e = err(&edit(5, "[lead"));
    assert_eq!(e.kind, ErrorKind::Syntax);
    assert_eq!((e.line, e.column), (Some(5), Some(6)), "{e}");
    assert!(
        e.to_string().starts_with("t.toml:5:6: invalid TOML: "),
        "{e}"
    );
    let e = err(&edit(6, "mass = 100\nmass = 2"));
    assert_eq!(e.kind, ErrorKind::Syntax);
    assert_eq!(e.line, Some(7), "{e}");
}

#[test]
fn unknown_key_names_it_suggests_and_lists() {
    let e = err(&edit(15, "stifness = 50000"));
    assert_eq!(e.kind, ErrorKind::UnknownKey);
    assert_at(&e, "t.toml", 15, 1, "tether.stifness");
    assert!(
        e.message.contains("unknown key `stifness` in [tether]"),
        "{e}"
    );
    assert!(e.message.contains("(did you mean `stiffness`?)"), "{e}");
    assert!(
        e.message.contains("allowed keys: length, linear_density"),
        "{e}"
    );
    // Caret under the key.
    let text = e.to_string();
    assert!(
        text.contains("\n 15 | stifness = 50000\n    | ^^^^^^^^"),
        "{text}"
    );
    // An unknown table.
    let e = err(&format!("{BASE}[tehter]\nx = 1\n"));
    assert_at(&e, "t.toml", 19, 2, "tehter");
    assert!(e.message.contains("did you mean `tether`"), "{e}");
    // Inside an inline drag table.
    let e = err(&edit(7, "area = 0.03\ndrag = { mach = [0], cdd = [1] }"));
    assert_at(&e, "t.toml", 8, 22, "lead.drag.cdd");
    assert!(e.message.contains("did you mean `cd`"), "{e}");
}

#[test]
fn wrong_type() {
    let e = err(&edit(16, "beads = \"ten\""));
    assert_eq!(e.kind, ErrorKind::Type);
    assert_at(&e, "t.toml", 16, 9, "tether.beads");
    assert_eq!(e.message, "expected an integer, found string \"ten\"");
    let e = err(&edit(4, "velocity = 100"));
    assert_at(&e, "t.toml", 4, 12, "release.velocity");
    assert_eq!(
        e.message,
        "expected an array of 3 numbers, found integer 100"
    );
    let e = err(&edit(4, "velocity = [100, \"a\", 0]"));
    assert_at(&e, "t.toml", 4, 18, "release.velocity[1]");
    let text = BASE
        .replace("[lead]\nmass = 100\narea = 0.03\n", "")
        .replace("name = \"t\"", "name = \"t\"\nlead = 3");
    let e = err(&text);
    assert_at(&e, "t.toml", 2, 8, "lead");
    assert!(e.message.starts_with("expected a table"), "{e}");
}

#[test]
fn out_of_range_reports_user_text_and_si_value() {
    let e = err(&edit(15, "stiffness = -5"));
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert_at(&e, "t.toml", 15, 13, "tether.stiffness");
    assert_eq!(e.message, "-5 N: expected a finite value > 0");
    // US units: the user's value and unit, then the engine's SI value.
    let text = nominal_text().replace("stiffness = 62500", "stiffness = -5");
    let e = Scenario::from_str(&text, "nominal.toml", Path::new(".")).unwrap_err();
    assert_at(&e, "nominal.toml", 49, 13, "tether.stiffness");
    assert_eq!(
        e.message,
        "-5 lbf (= -22.2411080763025 N): expected a finite value > 0"
    );
    // A weight is reported against the engine's mass.
    let e = err(&edit(9, "weight = -1"));
    assert_at(&e, "t.toml", 9, 10, "follower.weight");
    assert!(e.message.starts_with("-1 N (= -0.10197"), "{e}");
    // Negative beads, and too many.
    let e = err(&edit(16, "beads = -3"));
    assert_at(&e, "t.toml", 16, 9, "tether.beads");
    let e = err(&edit(16, "beads = 0"));
    assert_at(&e, "t.toml", 16, 9, "tether.beads");
    // A negative altitude is the engine's release.position[2].
    let e = err(&edit(3, "altitude = -1"));
    assert_at(&e, "t.toml", 3, 12, "release.altitude");
    // The constant atmosphere's keys are the environment's.
    let e = err(&format!(
        "{BASE}[environment]\natmosphere = \"constant\"\ndensity = -1\nspeed_of_sound = 340\n"
    ));
    assert_at(&e, "t.toml", 21, 11, "environment.density");
    // Output rate, checked here.
    let e = err(&format!("{BASE}[simulation]\noutput_rate = 0\n"));
    assert_at(&e, "t.toml", 20, 15, "simulation.output_rate");
}

#[test]
fn non_finite_values_are_rejected() {
    for (v, found) in [
        ("nan", "float nan"),
        ("inf", "float inf"),
        ("-inf", "float -inf"),
    ] {
        let e = err(&edit(3, &format!("altitude = {v}")));
        assert_eq!(e.kind, ErrorKind::Invalid);
        assert_at(&e, "t.toml", 3, 12, "release.altitude");
        assert_eq!(
            e.message,
            format!("expected a finite number, found {found}")
        );
    }
    let e = err(&edit(4, "velocity = [100, nan, 0]"));
    assert_at(&e, "t.toml", 4, 18, "release.velocity[1]");
}

#[test]
fn missing_required_key_points_at_its_table() {
    let e = err(&edit(3, "# no altitude"));
    assert_eq!(e.kind, ErrorKind::Missing);
    assert_at(&e, "t.toml", 2, 1, "release.altitude");
    assert_eq!(e.message, "missing required key `altitude` in [release]");
    // A missing table: line 1.
    let text: String = BASE.replace("[reel]\nradius = 0.05\n", "");
    let e = err(&text);
    assert_at(&e, "t.toml", 1, 1, "reel.radius");
    assert!(
        e.message.contains("the scenario has no [reel] table"),
        "{e}"
    );
    // Neither of an exactly-one pair.
    let e = err(&edit(6, "# no mass"));
    assert_eq!(e.kind, ErrorKind::Missing);
    assert_at(&e, "t.toml", 5, 1, "lead.mass");
    assert!(
        e.message.contains("exactly one of `mass` or `weight`"),
        "{e}"
    );
    // Both of an exclusive pair: points at the second.
    let e = err(&edit(13, "linear_density = 0.01\nlinear_weight = 0.1"));
    assert_eq!(e.kind, ErrorKind::Conflict);
    assert_at(&e, "t.toml", 14, 1, "tether.linear_weight");
    // Required by a choice.
    let e = err(&format!("{BASE}law = \"line-out-rate\"\nr1 = 1\n"));
    assert_at(&e, "t.toml", 17, 1, "reel.r2");
    assert!(
        e.message
            .contains("(required when law = \"line-out-rate\")"),
        "{e}"
    );
}

#[test]
fn drag_table_errors_name_index_and_values() {
    let e = err(&edit(
        7,
        "area = 0.03\ndrag = { mach = [0, 0.5, 1.0, 0.9], cd = [0.2, 0.2, 0.3, 0.3] }",
    ));
    assert_at(&e, "t.toml", 8, 31, "lead.drag.mach[3]");
    assert_eq!(
        e.message,
        "0.9: expected strictly increasing (previous value 1)"
    );
    let e = err(&edit(
        7,
        "area = 0.03\ndrag = { mach = [0, 0.5, 1.0], cd = [0.2, 0.2] }",
    ));
    assert_at(&e, "t.toml", 8, 37, "lead.drag.cd");
    assert_eq!(e.message, "2 values: expected as many values as mach (3)");
    let e = err(&edit(
        7,
        "area = 0.03\ndrag = { mach = [0, 1], cd = [0.2, -0.1] }",
    ));
    assert_at(&e, "t.toml", 8, 36, "lead.drag.cd[1]");
    assert_eq!(e.message, "-0.1: expected a drag coefficient >= 0");
    let e = err(&edit(7, "area = 0.03\ndrag = { mach = [0, 1] }"));
    assert_eq!(e.kind, ErrorKind::Missing);
    assert_at(&e, "t.toml", 8, 8, "lead.drag.cd");
    // A [lead.drag] sub-table works as well as an inline table.
    let ok = format!("{BASE}[lead.drag]\nmach = [0, 1]\ncd = [0.3, 0.5]\n");
    let s = Scenario::from_str(&ok, "t.toml", Path::new(".")).unwrap();
    assert_eq!(s.config().lead.drag.cd(0.5), 0.4);
    assert_eq!(s.config().follower.drag, s.config().lead.drag);
}

#[test]
fn csv_tables_and_their_errors() {
    let dir = tempfile::tempdir().unwrap();
    let base = dir.path();
    std::fs::write(
        base.join("good.csv"),
        "# Cd of a test shape\nmach,cd\n0,0.3\n1,0.5\n",
    )
    .unwrap();
    std::fs::write(base.join("bad.csv"), "mach,cd\n0,0.2\n0.5,0.2\n0.4,0.3\n").unwrap();
    std::fs::write(base.join("nan.csv"), "mach,cd\n0,0.2\n0.5, abc\n").unwrap();
    std::fs::write(base.join("head.csv"), "m,c\n0,0.2\n").unwrap();
    let with = |drag: &str| edit(7, &format!("area = 0.03\ndrag = \"{drag}\""));
    let s = Scenario::from_str(&with("good.csv"), "t.toml", base).unwrap();
    assert_eq!(s.config().lead.drag.cd(0.5), 0.4);

    let e = Scenario::from_str(&with("missing.csv"), "t.toml", base).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Io);
    assert_at(&e, "t.toml", 8, 8, "lead.drag");
    let resolved = base.join("missing.csv").display().to_string();
    assert_eq!(
        e.message,
        format!("cannot read drag table '{resolved}': No such file or directory")
    );

    let e = Scenario::from_str(&with("bad.csv"), "t.toml", base).unwrap_err();
    let file = base.join("bad.csv").display().to_string();
    assert_at(&e, &file, 4, 1, "lead.drag.mach[2]");
    assert_eq!(
        e.message,
        "0.4: expected strictly increasing (previous value 0.5)"
    );

    let e = Scenario::from_str(&with("nan.csv"), "t.toml", base).unwrap_err();
    let file = base.join("nan.csv").display().to_string();
    assert_at(&e, &file, 3, 6, "lead.drag.cd[1]");

    let e = Scenario::from_str(&with("head.csv"), "t.toml", base).unwrap_err();
    let file = base.join("head.csv").display().to_string();
    assert_at(&e, &file, 1, 1, "lead.drag");
    assert!(e.message.contains("mach,cd"), "{e}");

    // A reel table from a file, in US units; its errors point at its rows.
    std::fs::write(base.join("reel.csv"), "x,resistance\n0,0\n500,10\n400,20\n").unwrap();
    let text = nominal_text().replace(
        "law = \"none\"",
        "law = \"table\"\ntable = \"reel.csv\"\ntable_against = \"line-out\"",
    );
    let e = Scenario::from_str(&text, "n.toml", base).unwrap_err();
    let file = base.join("reel.csv").display().to_string();
    assert_at(&e, &file, 4, 1, "reel.table.x[2]");
    assert!(e.message.starts_with("400 ft (= 121.92"), "{e}");
    std::fs::write(base.join("reel.csv"), "x,resistance\n0,0\n500,-10\n").unwrap();
    let e = Scenario::from_str(&text, "n.toml", base).unwrap_err();
    assert_at(&e, &file, 3, 5, "reel.table.resistance[1]");
    std::fs::write(base.join("reel.csv"), "x,resistance\n0,0\n500,10\n").unwrap();
    let s = Scenario::from_str(&text, "n.toml", base).unwrap();
    match &s.config().reel.resistance {
        tether_core::reel::ResistanceLaw::TableLineOut { table } => {
            assert!((table.x()[1] - 500.0 * FOOT_M).abs() < 1e-12);
            assert!((table.y()[1] - 10.0 * POUND_FORCE_N).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn missing_scenario_file() {
    let e = Scenario::from_path(Path::new("no/such/x.toml")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Io);
    assert_eq!(
        e.to_string(),
        "cannot read scenario 'no/such/x.toml': No such file or directory"
    );
}

// ---------------------------------------------------------------- --set

fn nominal() -> Scenario {
    Scenario::from_path(&nominal_path()).unwrap()
}

#[test]
fn set_converts_in_the_scenario_units_and_round_trips() {
    let mut s = nominal();
    s.set("tether.stiffness=1e4").unwrap();
    assert!((s.config().tether.axial_stiffness_n - 1e4 * POUND_FORCE_N).abs() < 1e-9);
    assert_eq!(s.get_f64("tether.stiffness"), Some(1e4));
    s.set("deployment.method=all-out").unwrap();
    s.set("release.velocity[0]=650").unwrap();
    assert!((s.config().initial.lead_velocity_m_s[0] - 650.0 * FOOT_M).abs() < 1e-12);
    // One of an exclusive pair replaces the other.
    s.set("follower.mass=3").unwrap();
    assert!((s.config().follower.mass_kg - 3.0 * tether_core::units::SLUG_KG).abs() < 1e-12);
    assert_eq!(s.get_f64("follower.weight"), None);
    // Defaults are reported for absent keys.
    assert_eq!(s.get_f64("simulation.rtol"), Some(1e-6));
    assert_eq!(s.get_f64("lead.drag_ratio"), Some(1.0));
    assert_eq!(s.get_f64("environment.wind[1]"), Some(0.0));
    assert_eq!(s.get_f64("release.velocity[0]"), Some(650.0));
    assert_eq!(s.get_f64("deployment.method"), None);
    assert_eq!(s.get_f64("no.such"), None);
    // to_toml reads back to the same configuration.
    let text = s.to_toml();
    assert!(text.contains("--set tether.stiffness=1e4"), "{text}");
    let again = Scenario::from_str(&text, "again.toml", nominal_path().parent().unwrap()).unwrap();
    assert_eq!(again.config(), s.config());
    // And JSON.
    let j = s.to_json();
    assert_eq!(j["tether"]["stiffness"], serde_json::json!(1e4));
    assert_eq!(j["deployment"]["method"], "all-out");
}

#[test]
fn apply_sets_validates_once_at_the_end() {
    let mut s = nominal();
    let sets: Vec<String> = ["reel.law=line-out", "reel.r1=0.2511", "reel.r2=314.83"]
        .iter()
        .map(|x| x.to_string())
        .collect();
    apply_sets(&mut s, &sets).unwrap();
    assert!(matches!(
        s.config().reel.resistance,
        tether_core::reel::ResistanceLaw::LineOut { .. }
    ));
    // set_value with a TOML value.
    s.set_value("tether.beads", toml_edit::Value::from(20))
        .unwrap();
    assert_eq!(s.config().tether.beads, 20);
    let e = s
        .set_value("tether.beads", toml_edit::Value::from("x"))
        .unwrap_err();
    assert_eq!(e.file, "--set");
    assert_eq!(e.key.as_deref(), Some("tether.beads"));
    assert_eq!(s.config().tether.beads, 20, "unchanged after an error");
}

fn set_err(assignment: &str) -> ScenarioError {
    let mut s = nominal();
    let before = s.config().clone();
    let e = s.set(assignment).unwrap_err();
    assert_eq!(s.config(), &before, "unchanged after an error");
    e
}

#[test]
fn set_errors_point_into_the_assignment() {
    let e = set_err("tether.beads");
    assert_eq!(e.kind, ErrorKind::Assignment);
    assert_eq!(
        (e.file.as_str(), e.line, e.column),
        ("--set", Some(1), Some(1))
    );
    assert!(e.message.contains("expected key.path=value"), "{e}");

    let e = set_err("tether.stifness=1");
    assert_eq!(e.kind, ErrorKind::UnknownKey);
    assert_at(&e, "--set", 1, 8, "tether.stifness");
    assert!(e.message.contains("did you mean `stiffness`"), "{e}");

    let e = set_err("tehter.beads=1");
    assert_at(&e, "--set", 1, 1, "tehter.beads");

    let e = set_err("tether.beads=ten");
    assert_eq!(e.kind, ErrorKind::Type);
    assert_at(&e, "--set", 1, 14, "tether.beads");
    assert_eq!(e.message, "expected an integer, found string \"ten\"");
    assert!(
        e.to_string()
            .ends_with(" 1 | tether.beads=ten\n   |              ^^^"),
        "{e}"
    );

    let e = set_err("tether.stiffness=-1");
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert_at(&e, "--set", 1, 18, "tether.stiffness");
    assert!(e.message.starts_with("-1 lbf (= -4.44822"), "{e}");

    let e = set_err("tether.beads=1e4x");
    assert_at(&e, "--set", 1, 14, "tether.beads");

    let e = set_err("release.velocity[3]=1");
    assert_at(&e, "--set", 1, 17, "release.velocity[3]");

    let e = set_err("release.altitude=nan");
    assert_at(&e, "--set", 1, 18, "release.altitude");

    let e = set_err("tether.beads=");
    assert_at(&e, "--set", 1, 14, "tether.beads");

    // An element inside an inline-table value.
    let e = set_err("lead.drag={ mach = [0, 1, 0.5], cd = [1, 1, 1] }");
    assert_at(&e, "--set", 1, 27, "lead.drag.mach[2]");
}

#[test]
fn later_file_errors_still_point_into_the_file() {
    // An override that makes a file value relevant: the error is in the file.
    let text = nominal_text().replace(
        "method = \"pop-out\"",
        "method = \"pop-out\"\ninitial_line_out = 2000",
    );
    let mut s = Scenario::from_str(&text, "n.toml", Path::new(".")).unwrap();
    assert_eq!(s.warnings().len(), 1, "{:?}", s.warnings());
    let e = s.set("deployment.method=all-out").unwrap_err();
    assert_at(&e, "n.toml", 63, 20, "deployment.initial_line_out");
}

// ---------------------------------------------------------------- fuzz

/// A small deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn floor_boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn mutate(text: &str, rng: &mut Rng) -> String {
    const WORDS: &[&str] = &[
        "nan",
        "inf",
        "-inf",
        "-1",
        "0",
        "1e400",
        "1e-320",
        "\"x\"",
        "[]",
        "{}",
        "true",
        "-0",
        "99999999999999999999",
        "[1,2",
        "'",
        "[1, 2, 3, 4]",
        "{ mach = [0], cd = [1] }",
        "\"nothere.csv\"",
        "100000",
        "4294967296",
        "1e7",
        "\"all-out\"",
        "\"fully-deployed\"",
        "\"constant\"",
        "\"prescribed\"",
        "\"fixed\"",
        "\"table\"",
        "\"line-out-rate\"",
    ];
    const CHARS: &[char] = &[
        '[', ']', '{', '}', '=', '"', '\'', '#', '.', ',', '\n', '\\', ' ', '0', 'a', '-', 'é',
    ];
    let lines: Vec<&str> = text.lines().collect();
    if lines.is_empty() {
        return "[".to_string();
    }
    match rng.below(7) {
        0 => text[..floor_boundary(text, rng.below(text.len()))].to_string(),
        1 => {
            let n = rng.below(lines.len());
            let mut l = lines.clone();
            l.remove(n);
            l.join("\n")
        }
        2 => {
            let n = rng.below(lines.len());
            let mut l = lines.clone();
            l.insert(n, lines[n]);
            l.join("\n")
        }
        3 => {
            // Replace the value of a random key line.
            let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
            let n = rng.below(l.len());
            if let Some(eq) = l[n].find('=') {
                let w = WORDS[rng.below(WORDS.len())];
                l[n] = format!("{}= {w}", &l[n][..eq]);
            }
            l.join("\n")
        }
        4 => {
            let i = floor_boundary(text, rng.below(text.len()));
            let j = floor_boundary(text, i + 1);
            let c = CHARS[rng.below(CHARS.len())];
            format!("{}{c}{}", &text[..i], &text[j..])
        }
        5 => {
            let (a, b) = (rng.below(lines.len()), rng.below(lines.len()));
            let mut l = lines.clone();
            l.swap(a, b);
            l.join("\n")
        }
        _ => {
            // Add a key to a random table.
            let keys = [
                "law = \"line-out\"",
                "r1 = 1",
                "weight = 3",
                "motion = \"prescribed\"",
                "velocity = [1, 2, 3]",
                "table = { against = \"rate\", x = [0], resistance = [1] }",
                "direction = [0, 0, 0]",
                "atmosphere = \"constant\"",
                "beads = 1",
                "drag = \"x.csv\"",
            ];
            let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
            let n = rng.below(l.len());
            l.insert(n, keys[rng.below(keys.len())].to_string());
            l.join("\n")
        }
    }
}

#[test]
fn mutated_scenarios_never_panic() {
    let text = nominal_text();
    let dir = nominal_path().parent().unwrap().to_path_buf();
    // TETHER_FUZZ_ROUNDS=100000 for a longer run.
    let rounds: usize = std::env::var("TETHER_FUZZ_ROUNDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(400);
    let seed: u64 = std::env::var("TETHER_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0x9E37_79B9_7F4A_7C15);
    let mut rng = Rng(seed);
    let mut accepted = 0;
    let mut rejected = 0;
    for round in 0..rounds {
        let mut t = mutate(&text, &mut rng);
        if round % 3 == 0 {
            t = mutate(&t, &mut rng);
        }
        let result = catch_unwind(AssertUnwindSafe(|| {
            match Scenario::from_str(&t, "fuzz.toml", &dir) {
                Ok(s) => {
                    let again = Scenario::from_str(&s.to_toml(), "fuzz.toml", &dir);
                    assert!(again.is_ok(), "to_toml did not read back:\n{}", s.to_toml());
                    let _ = s.to_json();
                    true
                }
                Err(e) => {
                    let shown = e.to_string();
                    assert!(!shown.is_empty());
                    assert!(e.key.is_some() || e.kind == ErrorKind::Syntax, "{shown}");
                    false
                }
            }
        }));
        match result {
            Ok(true) => accepted += 1,
            Ok(false) => rejected += 1,
            Err(_) => panic!("panicked on mutation {round}:\n{t}"),
        }
    }
    assert!(
        accepted > rounds / 20 && rejected > rounds / 4,
        "{accepted} accepted, {rejected} rejected"
    );

    // Mutated assignments.
    let base = nominal();
    let keys = [
        "tether.beads",
        "tether.stiffness",
        "release.velocity[1]",
        "lead.drag",
        "reel.law",
        "deployment.method",
        "follower.mass",
        "units",
        "lead",
        "x",
        "reel.table.x[0]",
        "release.velocity[9]",
    ];
    let values = [
        "1",
        "-1",
        "nan",
        "\"s\"",
        "[1,2,3]",
        "{ mach = [0], cd = [1] }",
        "all-out",
        "",
        "[",
        "1e999",
        "us",
        "table",
        "{against=\"rate\",x=[0,1],resistance=[0,1]}",
    ];
    for _ in 0..300 {
        let a = match rng.below(4) {
            0 => keys[rng.below(keys.len())].to_string(),
            _ => format!(
                "{}={}",
                keys[rng.below(keys.len())],
                values[rng.below(values.len())]
            ),
        };
        let r = catch_unwind(AssertUnwindSafe(|| {
            let mut s = base.clone();
            let _ = s.set(&a).map_err(|e| e.to_string());
        }));
        assert!(r.is_ok(), "panicked on --set {a}");
    }
}

#[test]
fn inline_reel_table_in_us_units() {
    let text = nominal_text().replace(
        "law = \"none\"",
        "law = \"table\"\ntable = { against = \"rate\", x = [0, 40, 45], resistance = [0, 0, 500] }",
    );
    let s = Scenario::from_str(&text, "n.toml", Path::new(".")).unwrap();
    match &s.config().reel.resistance {
        tether_core::reel::ResistanceLaw::TableRate { table } => {
            assert!((table.x()[2] - 45.0 * FOOT_M).abs() < 1e-12);
            assert!((table.y()[2] - 500.0 * POUND_FORCE_N).abs() < 1e-9);
        }
        other => panic!("{other:?}"),
    }
    let bad = text.replace("\"rate\"", "\"speed\"");
    let e = Scenario::from_str(&bad, "n.toml", Path::new(".")).unwrap_err();
    assert_at(&e, "n.toml", 60, 21, "reel.table.against");
    let bad = text.replace("resistance = [0, 0, 500]", "resistance = [0, -1, 500]");
    let e = Scenario::from_str(&bad, "n.toml", Path::new(".")).unwrap_err();
    assert_at(&e, "n.toml", 60, 63, "reel.table.resistance[1]");
    assert!(e.message.starts_with("-1 lbf (= -4.44822"), "{e}");
    let bad = nominal_text().replace("law = \"none\"", "law = \"table\"");
    let e = Scenario::from_str(&bad, "n.toml", Path::new(".")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Missing);
    assert_at(&e, "n.toml", 56, 1, "reel.table");
}

#[test]
fn choices_defaults_and_warnings() {
    use tether_core::config::{Deployment, EndMotion};
    // Fully deployed needs no reel; a prescribed lead starts at its velocity.
    let text = BASE.replace("[reel]\nradius = 0.05\n", "").replace(
        "[lead]\n",
        "[lead]\nmotion = \"prescribed\"\nvelocity = [50, 0, 0]\n",
    ) + "[deployment]\nmethod = \"fully-deployed\"\n";
    let text = text.replace("velocity = [100, 0, 0]\n", "");
    let s = Scenario::from_str(&text, "t.toml", Path::new(".")).unwrap();
    let c = s.config();
    assert!(matches!(
        c.deployment,
        Deployment::FullyDeployed { direction: None }
    ));
    assert_eq!(
        c.lead.motion,
        EndMotion::PrescribedVelocity {
            velocity_m_s: [50.0, 0.0, 0.0]
        }
    );
    assert_eq!(c.initial.lead_velocity_m_s, [50.0, 0.0, 0.0]);
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
    // A prescribed lead whose release velocity differs.
    let e = err(&BASE.replace(
        "[lead]\n",
        "[lead]\nmotion = \"prescribed\"\nvelocity = [50, 0, 0]\n",
    ));
    assert_eq!(e.kind, ErrorKind::Conflict);
    assert_at(&e, "t.toml", 4, 12, "release.velocity");
    // A fixed follower is at rest.
    let s = Scenario::from_str(
        &BASE.replace("[follower]\n", "[follower]\nmotion = \"fixed\"\n"),
        "t.toml",
        Path::new("."),
    )
    .unwrap();
    assert_eq!(s.config().follower.motion, EndMotion::Fixed);
    assert_eq!(s.config().initial.follower_velocity_m_s, Some([0.0; 3]));
    // Irrelevant keys are ignored with a warning.
    let text = format!(
        "{BASE}r1 = 3\n[environment]\natmosphere = \"vacuum\"\ndensity = 1\n[deployment]\ndirection = [0, 0, 1]\n"
    );
    let s = Scenario::from_str(&text, "t.toml", Path::new(".")).unwrap();
    let w = s.warnings().join("\n");
    assert!(w.contains("reel.r1 is ignored"), "{w}");
    assert!(w.contains("environment.density is ignored"), "{w}");
    assert!(w.contains("deployment.direction is ignored"), "{w}");
    // Defaults: damping ratio 0.30, standard gravity, us1976, no wind.
    let c = Scenario::from_str(BASE, "t.toml", Path::new("."))
        .unwrap()
        .config()
        .clone();
    assert_eq!(
        c.tether.damping,
        tether_core::config::Damping::Ratio { ratio: 0.30 }
    );
    assert_eq!(c.environment.gravity_m_s2, 9.80665);
    assert_eq!(
        c.environment.atmosphere,
        tether_core::atmosphere::Atmosphere::Us1976
    );
    assert_eq!(c.solver, tether_core::config::SolverConfig::default());
    assert_eq!(
        c.steady_state,
        tether_core::config::SteadyStateConfig::default()
    );
    assert_eq!(c.reel.mass_kg, 0.0);
    // The name defaults to the file stem.
    let s = Scenario::from_str(
        &BASE.replace("name = \"t\"\n", ""),
        "dir/my-run.toml",
        Path::new("."),
    )
    .unwrap();
    assert_eq!(s.name(), "my-run");
}

const ORBITAL: &str = r#"
[simulation]
end_time = 600
[environment]
frame = "orbital"
mean_motion = 1.1e-3
atmosphere = "vacuum"
[release]
altitude = -20
[lead]
mass = 400000
area = 0
motion = "fixed"
velocity = [0, 0, 0]
[follower]
mass = 50
area = 0
[tether]
length = 100
linear_density = 0.01
diameter = 0.002
stiffness = 1e4
beads = 5
[deployment]
method = "fully-deployed"
direction = [0, 0, -1]
"#;

#[test]
fn orbital_frame_loads_without_ground_and_runs() {
    let s = Scenario::from_str(ORBITAL, "orbit.toml", Path::new(".")).unwrap();
    let env = &s.config().environment;
    assert_eq!(
        env.frame,
        tether_core::config::Frame::Orbital {
            mean_motion_rad_s: 1.1e-3
        }
    );
    assert!(!env.ground, "the orbital frame has no ground by default");
    // A sub-satellite hanging 100 m below a station is pulled down by the
    // gravity gradient 3n²z: the line stays taut and carries about
    // m·3n²·|z| (z ≈ −120 m).
    let sim = tether_core::Simulation::new(s.config()).unwrap();
    let summary = sim.run_summary().unwrap();
    let expected = 50.0 * 3.0 * 1.1e-3f64.powi(2) * 120.0;
    assert!(
        summary.max_tension_n > 0.5 * expected && summary.max_tension_n < 3.0 * expected,
        "max tension {} N, gravity-gradient estimate {expected} N",
        summary.max_tension_n
    );
}

#[test]
fn orbital_frame_needs_mean_motion_and_no_us1976() {
    let e = err(&ORBITAL.replace("mean_motion = 1.1e-3\n", ""));
    assert!(e.to_string().contains("mean_motion"), "{e}");
    let e = err(&ORBITAL.replace("atmosphere = \"vacuum\"\n", ""));
    assert!(e.to_string().contains("environment.atmosphere"), "{e}");
}

#[test]
fn controller_beta_and_method_are_checked_and_used() {
    // Out of range: the key, its position, the value and the range.
    let e = err(&format!("{BASE}[simulation]\ncontroller_beta = 0.3\n"));
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert_at(&e, "t.toml", 20, 19, "simulation.controller_beta");
    assert!(
        e.message
            .starts_with("0.3: expected a PI step-size controller weight from 0 to 0.2"),
        "{e}"
    );
    let e = err(&format!("{BASE}[simulation]\ncontroller_beta = -0.01\n"));
    assert_at(&e, "t.toml", 20, 19, "simulation.controller_beta");
    // An unknown method is named with the choices.
    let e = err(&format!("{BASE}[simulation]\nmethod = \"rk4\"\n"));
    assert_at(&e, "t.toml", 20, 10, "simulation.method");
    assert!(e.to_string().contains("dopri5"), "{e}");
    // Used: it reaches the engine's configuration and changes the steps.
    let run = |extra: &str| {
        let text = format!("{BASE}[simulation]\nend_time = 3\n{extra}");
        let s = Scenario::from_str(&text, "t.toml", Path::new(".")).unwrap();
        let sim = tether_core::Simulation::new(s.config()).unwrap();
        (s.config().solver.clone(), sim.run_summary().unwrap())
    };
    let (default, a) = run("");
    assert_eq!(default.controller_beta, 0.04);
    assert_eq!(default.method, tether_core::integrator::MethodKind::Auto);
    let (zero, b) = run("method = \"dopri5\"\ncontroller_beta = 0\n");
    assert_eq!(zero.controller_beta, 0.0);
    assert_ne!(
        (a.steps_accepted, a.steps_rejected),
        (b.steps_accepted, b.steps_rejected)
    );
    // --set reaches it too.
    let mut s = nominal();
    apply_sets(&mut s, &["simulation.controller_beta=0.1".to_string()]).unwrap();
    assert_eq!(s.config().solver.controller_beta, 0.1);
}

#[test]
fn integrator_key_chooses_the_method_and_reaches_the_summary() {
    use tether_core::integrator::MethodKind;
    // An unknown integrator is named with the choices.
    let e = err(&format!("{BASE}[simulation]\nintegrator = \"rk4\"\n"));
    assert_eq!(e.key.as_deref(), Some("simulation.integrator"), "{e}");
    assert_eq!(e.line, Some(20), "{e}");
    for choice in ["auto", "dopri5", "rosenbrock", "ros34pw2", "rodas4p"] {
        assert!(e.to_string().contains(choice), "{choice}: {e}");
    }
    for (name, kind) in [
        ("auto", MethodKind::Auto),
        ("dopri5", MethodKind::Dopri5),
        ("rosenbrock", MethodKind::Rosenbrock),
        ("ros34pw2", MethodKind::Rosenbrock),
        ("rodas4p", MethodKind::Rodas4p),
    ] {
        let text = format!("{BASE}[simulation]\nend_time = 3\nintegrator = \"{name}\"\n");
        let s = Scenario::from_str(&text, "t.toml", Path::new(".")).unwrap();
        assert_eq!(s.config().solver.method, kind, "{name}");
        let summary = tether_core::Simulation::new(s.config())
            .unwrap()
            .run_summary()
            .unwrap();
        assert_eq!(summary.integrator.method, kind.as_str(), "{name}");
        let ig = &summary.integrator;
        // The methods' shares add up to the run's totals.
        assert_eq!(
            ig.dopri5.steps_accepted + ig.rosenbrock.steps_accepted,
            summary.steps_accepted,
            "{name}"
        );
        assert_eq!(
            ig.dopri5.rhs_evals + ig.rosenbrock.rhs_evals,
            summary.rhs_evals,
            "{name}"
        );
        match kind {
            MethodKind::Dopri5 => assert_eq!(ig.rosenbrock.steps_accepted, 0),
            MethodKind::Rosenbrock | MethodKind::Rodas4p => {
                assert_eq!(ig.dopri5.steps_accepted, 0);
                assert_eq!(ig.rosenbrock.jacobian_evals, ig.rosenbrock.steps_accepted);
                // One solve per stage: 4 for ROS34PW2, 6 for RODAS4P.
                let stages = if kind == MethodKind::Rodas4p { 6 } else { 4 };
                assert_eq!(
                    ig.rosenbrock.linear_solves,
                    stages * (ig.rosenbrock.steps_accepted + ig.rosenbrock.steps_rejected),
                    "{name}"
                );
            }
            MethodKind::Auto => {}
        }
    }
    // The older key still works.
    let text = format!("{BASE}[simulation]\nmethod = \"rosenbrock\"\n");
    let s = Scenario::from_str(&text, "t.toml", Path::new(".")).unwrap();
    assert_eq!(s.config().solver.method, MethodKind::Rosenbrock);
}

/// Tolerances too loose to resolve the line's elements at the release
/// point are warned about (the nominal drop at 1e-3 allows 7.6 m of
/// position error against 3.0 m elements, and its deployment load comes
/// out 15× too high); the shipped scenarios' own tolerances are not.
#[test]
fn loose_tolerances_that_cannot_resolve_the_line_are_warned() {
    let warned = |s: &Scenario| {
        s.warnings()
            .iter()
            .any(|w| w.contains("position error") && w.contains("simulation.rtol"))
    };
    let mut s = Scenario::from_path(&nominal_path()).unwrap();
    assert!(!warned(&s), "{:?}", s.warnings());
    s.set("simulation.rtol=1e-3").unwrap();
    s.set("simulation.atol=1e-3").unwrap();
    assert!(warned(&s), "{:?}", s.warnings());
    let w = s
        .warnings()
        .iter()
        .find(|w| w.contains("position error"))
        .unwrap();
    assert!(w.contains("7.621 m") && w.contains("3.018 m"), "{w}");
    s.set("simulation.rtol=1e-5").unwrap();
    s.set("simulation.atol=1e-5").unwrap();
    assert!(!warned(&s), "{:?}", s.warnings());
}

/// `tether.law`: a tabulated strain–tension curve inline (tensions in the
/// scenario's force unit; EA defaults to the table's steepest slope), its
/// errors at the offending point, and the viscoelastic law's coefficient.
#[test]
fn tether_law_table_and_viscoelastic() {
    use tether_core::config::AxialLaw;
    // Line 15 of BASE is `stiffness = 50000`.
    let text = edit(
        15,
        "law = \"table\"\ntension_table = { strain = [0, 0.01, 0.03], tension = [0, 50, 300] }",
    );
    let s = Scenario::from_str(&text, "t.toml", Path::new(".")).unwrap();
    let t = &s.config().tether;
    assert_eq!(
        t.axial_law,
        AxialLaw::Table {
            strain: vec![0.0, 0.01, 0.03],
            tension_n: vec![0.0, 50.0, 300.0]
        }
    );
    assert!(
        (t.axial_stiffness_n - 12_500.0).abs() < 1e-9,
        "{}",
        t.axial_stiffness_n
    );
    // In US units the tensions are in lbf.
    let us = nominal_text().replace(
        "stiffness = 62500",
        "law = \"table\"\ntension_table = { strain = [0, 0.01], tension = [0, 625] }",
    );
    let s = Scenario::from_str(&us, "n.toml", Path::new(".")).unwrap();
    match &s.config().tether.axial_law {
        AxialLaw::Table { tension_n, .. } => {
            assert!((tension_n[1] - 625.0 * POUND_FORCE_N).abs() < 1e-9)
        }
        other => panic!("{other:?}"),
    }
    let bad = text.replace("tension = [0, 50, 300]", "tension = [0, 50, 40]");
    let e = err(&bad);
    assert_at(&e, "t.toml", 16, 63, "tether.tension_table.tension[2]");
    assert!(e.message.contains("monotone"), "{e}");
    let bad = text.replace("strain = [0, 0.01, 0.03]", "strain = [0, 0.03, 0.01]");
    assert_at(
        &err(&bad),
        "t.toml",
        16,
        38,
        "tether.tension_table.strain[2]",
    );
    let e = err(&edit(15, "stiffness = 50000\nlaw = \"table\""));
    assert_eq!(e.kind, ErrorKind::Missing, "{e}");
    assert!(e.to_string().contains("tension_table"), "{e}");
    let e = err(&edit(15, "stiffness = 50000\nlaw = \"cubic\""));
    assert_eq!(e.key.as_deref(), Some("tether.law"), "{e}");
    let s = Scenario::from_str(
        &edit(
            15,
            "stiffness = 50000\nlaw = \"viscoelastic\"\nstiffening = 2.5",
        ),
        "t.toml",
        Path::new("."),
    )
    .unwrap();
    assert_eq!(
        s.config().tether.axial_law,
        AxialLaw::Viscoelastic { stiffening: 2.5 }
    );
    let e = err(&edit(
        15,
        "stiffness = 50000\nlaw = \"viscoelastic\"\nstiffening = -2",
    ));
    assert_eq!(e.key.as_deref(), Some("tether.stiffening"), "{e}");
}

/// `tether.bending_stiffness` (N·m², lbf·ft² in US units) and the clamp
/// tangents: read, converted, and refused where they cannot act.
#[test]
fn tether_bending_keys() {
    let fixed = BASE
        .replace(
            "[lead]\nmass = 100",
            "[lead]\nmass = 100\nmotion = \"fixed\"",
        )
        .replace("velocity = [100, 0, 0]", "velocity = [0, 0, 0]")
        + "[deployment]\nmethod = \"fully-deployed\"\ndirection = [1, 0, 0]\n";
    let text = fixed.replace(
        "beads = 10",
        "beads = 10\nbending_stiffness = 20\nlead_tangent = [2, 0, 0]",
    );
    let s = Scenario::from_str(&text, "t.toml", Path::new(".")).unwrap();
    let t = &s.config().tether;
    assert_eq!(t.bending_stiffness_n_m2, 20.0);
    assert_eq!(t.lead_tangent, Some([2.0, 0.0, 0.0]));
    let us = nominal_text().replace(
        "stiffness = 62500",
        "stiffness = 62500\nbending_stiffness = 3",
    );
    let e = Scenario::from_str(&us, "n.toml", Path::new(".")).unwrap_err();
    // The nominal case deploys by pop-out: no bending there.
    assert_eq!(e.key.as_deref(), Some("tether.bending_stiffness"), "{e}");
    assert!(e.message.contains("fully-deployed"), "{e}");
    let e = err(&text.replace("lead_tangent", "follower_tangent"));
    assert_eq!(e.key.as_deref(), Some("tether.follower_tangent"), "{e}");
    let e = err(&text.replace("[2, 0, 0]", "[0, 0, 0]"));
    assert_eq!(e.key.as_deref(), Some("tether.lead_tangent"), "{e}");
    let e = err(&text.replace("bending_stiffness = 20", "bending_stiffness = -1"));
    assert_eq!(e.key.as_deref(), Some("tether.bending_stiffness"), "{e}");
    // lbf·ft² in US units.
    let s =
        Scenario::from_str(&format!("units = \"us\"\n{text}"), "t.toml", Path::new(".")).unwrap();
    let want = 20.0 * POUND_FORCE_N * FOOT_M * FOOT_M;
    assert!((s.config().tether.bending_stiffness_n_m2 - want).abs() < 1e-12 * want);
}

/// `environment.ground_contact = "contact"` and its coefficients (US units
/// convert the slip speed); "stop" (the default) warns about them; a
/// contact without a ground is refused.
#[test]
fn environment_ground_contact_keys() {
    let text = format!(
        "{BASE}[environment]\nground_contact = \"contact\"\nground_friction = 0.3\n\
         ground_slip_speed = 0.02\n"
    );
    let s = Scenario::from_str(&text, "t.toml", Path::new(".")).unwrap();
    let g = s.config().environment.ground_contact.unwrap();
    assert_eq!((g.friction, g.slip_speed_m_s), (0.3, 0.02));
    assert_eq!((g.frequency_hz, g.damping_ratio), (50.0, 1.0));
    let s =
        Scenario::from_str(&format!("units = \"us\"\n{text}"), "t.toml", Path::new(".")).unwrap();
    let g = s.config().environment.ground_contact.unwrap();
    assert!((g.slip_speed_m_s - 0.02 * FOOT_M).abs() < 1e-15);
    let stop = text.replace("\"contact\"", "\"stop\"");
    let s = Scenario::from_str(&stop, "t.toml", Path::new(".")).unwrap();
    assert_eq!(s.config().environment.ground_contact, None);
    let e = err(&text.replace("ground_friction = 0.3", "ground_friction = -0.3"));
    assert_eq!(e.key.as_deref(), Some("environment.ground_friction"), "{e}");
    let e = err(&format!("{text}ground = false\n"));
    assert_eq!(e.key.as_deref(), Some("environment.ground_contact"), "{e}");
    let e = err(&text.replace("\"contact\"", "\"sticky\""));
    assert_eq!(e.key.as_deref(), Some("environment.ground_contact"), "{e}");
}
