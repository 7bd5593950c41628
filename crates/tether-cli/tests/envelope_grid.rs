//! `tether envelope` over a grid of two parameters (`--param2`, contour
//! figures) and over both deployment methods (`--deployment`): the file
//! layout, each row against a run of the same point made without the grid
//! or the method option, the redraw from the CSV, and the errors of bad
//! grids.

use std::path::{Path, PathBuf};
use std::process::Command;

use tether_app::scenario::{apply_sets, Scenario};
use tether_app::sweep::{apply_param, run_point_transient, SweepParam};

fn nominal() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/frost1999/nominal.toml")
}

/// The nominal scenario's path as text (lives for the whole test run).
fn nominal_str() -> &'static str {
    Box::leak(nominal().to_str().unwrap().to_string().into_boxed_str())
}

fn tether(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tether"))
        .args(args)
        .output()
        .unwrap()
}

const SMALL: [&str; 4] = ["--set", "tether.beads=3", "--set", "simulation.end_time=7"];

fn table(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(str::to_string).collect())
        .collect();
    (h, rows)
}

#[test]
fn grid_sweep_rows_are_the_points_and_contours_are_drawn() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("grid");
    let mut args = vec![
        "envelope",
        nominal_str(),
        "--param",
        "drag-ratio",
        "--values",
        "1.5,3",
        "--param2",
        "mass-ratio",
        "--values2",
        "0.01,0.05,0.1",
        "--limits",
        "maximum",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(SMALL);
    let o = tether(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (h, rows) = table(&out.join("envelope.csv"));
    assert_eq!(&h[..4], ["index", "drag-ratio", "mass-ratio", "units"]);
    assert_eq!(h.last().unwrap(), "error");
    assert_eq!(rows.len(), 6);
    // The first parameter varies fastest.
    let keys: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r[1].as_str(), r[2].as_str()))
        .collect();
    assert_eq!(
        keys,
        [
            ("1.5", "0.01"),
            ("3", "0.01"),
            ("1.5", "0.05"),
            ("3", "0.05"),
            ("1.5", "0.1"),
            ("3", "0.1")
        ]
    );
    // Each row is the run of its point, made here without the grid.
    let mut base = Scenario::from_path(&nominal()).unwrap();
    apply_sets(
        &mut base,
        &["tether.beads=3".into(), "simulation.end_time=7".into()],
    )
    .unwrap();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    for r in &rows {
        let (dr, mr): (f64, f64) = (r[1].parse().unwrap(), r[2].parse().unwrap());
        let mut s = base.clone();
        apply_param(&mut s, &SweepParam::MassRatio, mr).unwrap();
        let (sum, transient) =
            run_point_transient(&s, &SweepParam::DragRatio, dr, &|_| {}).unwrap();
        assert_eq!(r[col("max_tension_n")], format!("{}", sum.max_tension_n));
        assert_eq!(r[col("transient_max_tension_n")], format!("{transient}"));
        assert_eq!(r[col("units")], "us");
    }
    let figures = [
        "contour_max_tension_lbf.png",
        "contour_max_follower_accel_g.png",
        "contour_time_to_steady_state_s.png",
        "contour_lead_range_ft.png",
        "contour_line_fully_out_time_s.png",
        "contour_transient_max_tension_lbf.png",
    ];
    for f in figures {
        assert_eq!(&std::fs::read(out.join(f)).unwrap()[1..4], b"PNG", "{f}");
    }
    // The file reads back as a grid, and the contours redraw from it.
    let t = tether_cli::plot::read_envelope_csv(&out.join("envelope.csv")).unwrap();
    assert_eq!(t.param, SweepParam::DragRatio);
    assert_eq!(t.param2, Some(SweepParam::MassRatio));
    assert_eq!(t.curves.len(), 3);
    assert_eq!(t.curves[2].value2, Some(0.1));
    assert_eq!(t.curves[2].rows[1].value, 3.0);
    let replot = d.path().join("replot");
    let o = tether(&[
        "plot",
        out.join("envelope.csv").to_str().unwrap(),
        "--out",
        replot.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in figures {
        assert!(replot.join(f).exists(), "{f}");
    }
}

#[test]
fn deployment_methods_are_curves_of_one_sweep() {
    let d = tempfile::tempdir().unwrap();
    let run = |dir: &Path, extra: &[&str]| {
        let mut args = vec![
            "envelope",
            nominal_str(),
            "--param",
            "stiffness",
            "--values",
            "25000,75000",
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ];
        args.extend(SMALL);
        args.extend_from_slice(extra);
        let o = tether(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        table(&dir.join("envelope.csv"))
    };
    let (h, both) = run(
        &d.path().join("both"),
        &[
            "--deployment",
            "pop-out,all-out",
            "--initial-line-out",
            "10",
        ],
    );
    assert_eq!(&h[..4], ["index", "deployment", "stiffness", "units"]);
    let methods: Vec<&str> = both.iter().map(|r| r[1].as_str()).collect();
    assert_eq!(methods, ["pop-out", "pop-out", "all-out", "all-out"]);
    // The pop-out rows are the plain sweep's (a scenario that is pop-out);
    // the all-out rows the sweep of the scenario set to all-out with 10 ft
    // out. Every column but the key and the wall time agrees.
    let (hp, plain) = run(&d.path().join("plain"), &[]);
    let (_, all) = run(
        &d.path().join("all"),
        &[
            "--set",
            "deployment.method=all-out",
            "--set",
            "deployment.initial_line_out=10",
        ],
    );
    let wall = h.iter().position(|c| c == "wall_time_s").unwrap();
    let strip = |r: &[String], skip: usize| -> Vec<String> {
        r.iter()
            .enumerate()
            .filter(|(i, _)| *i != 0 && *i != skip && *i != wall)
            .map(|(_, v)| v.clone())
            .collect()
    };
    let wall_p = hp.iter().position(|c| c == "wall_time_s").unwrap();
    let strip_plain = |r: &[String]| -> Vec<String> {
        r.iter()
            .enumerate()
            .filter(|(i, _)| *i != 0 && *i != wall_p)
            .map(|(_, v)| v.clone())
            .collect()
    };
    for i in 0..2 {
        assert_eq!(
            strip(&both[i], 1),
            strip_plain(&plain[i]),
            "pop-out row {i}"
        );
        assert_eq!(
            strip(&both[2 + i], 1),
            strip_plain(&all[i]),
            "all-out row {i}"
        );
    }
    assert_ne!(
        both[0][h.iter().position(|c| c == "max_tension_n").unwrap()],
        both[2][h.iter().position(|c| c == "max_tension_n").unwrap()]
    );
    // One figure per metric, one curve per method; redrawn from the CSV.
    let t = tether_cli::plot::read_envelope_csv(&d.path().join("both/envelope.csv")).unwrap();
    let labels: Vec<&str> = t.curves.iter().map(|c| c.label.as_str()).collect();
    assert_eq!(labels, ["pop-out", "all-out"]);
    assert!(d.path().join("both/max_tension_lbf.png").exists());
}

#[test]
fn bad_grids_are_usage_errors_before_any_run() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("bad");
    let fails = |extra: &[&str], text: &str| {
        let mut args = vec![
            "envelope",
            nominal_str(),
            "--param",
            "drag-ratio",
            "--values",
            "1.5,2",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = tether(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(text), "{extra:?}: {err}");
        assert!(!out.join("envelope.csv").exists(), "{extra:?}");
    };
    fails(
        &["--param2", "drag-ratio", "--values2", "1,2"],
        "must differ from --param",
    );
    fails(&["--param2", "mass-ratio"], "give the values of --param2");
    fails(&["--values2", "1,2"], "--param2");
    fails(
        &[
            "--param2",
            "mass-ratio",
            "--from2",
            "0.01",
            "--to2",
            "0.1",
            "--steps2",
            "0",
        ],
        "--steps2 0",
    );
    fails(
        &["--param2", "mass-ratio", "--values2", "0.01,inf"],
        "finite",
    );
    fails(
        &["--param2", "tether.stifness", "--values2", "1"],
        "stifness",
    );
    fails(
        &["--param2", "beads", "--values2", "2.5"],
        "no value of --param2 beads is valid",
    );
    fails(
        &[
            "--param2",
            "mass-ratio",
            "--from2",
            "0",
            "--to2",
            "1",
            "--steps2",
            "60000",
        ],
        "at most 100000 runs",
    );
    fails(&["--deployment", "pop-out,pop-out"], "given twice");
    fails(&["--deployment", "sideways"], "sideways");
    fails(
        &["--deployment", "all-out", "--initial-line-out", "-1"],
        "--initial-line-out -1",
    );
    fails(
        &[
            "--deployment",
            "all-out",
            "--optimize-at",
            "2",
            "--law",
            "line-out",
        ],
        "--optimize-at",
    );
    fails(
        &[
            "--param2",
            "mass-ratio",
            "--values2",
            "0.1",
            "--optimize-at",
            "2",
        ],
        "--optimize-at",
    );
}
