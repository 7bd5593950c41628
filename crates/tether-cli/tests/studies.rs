//! The study commands on small runs: envelope, optimiser, convergence and
//! plot (debug builds in CI: few beads, short end times).

use std::path::{Path, PathBuf};
use std::process::Command;

use tether_app::optimize::{
    cost::barrier, initial_simplex, nelder_mead, optimize_config, FnCost, Law, Limits,
    NelderMeadOptions, OptimizeOptions,
};
use tether_app::scenario::{apply_sets, Scenario};
use tether_app::sweep::{metric_values, run_sweep, SweepParam, SweepRow, METRIC_COLUMNS};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn nominal() -> PathBuf {
    repo().join("scenarios/frost1999/nominal.toml")
}

/// The nominal scenario with few beads and a short end time (the snatch is
/// at about 5.8 s).
fn small(beads: usize, end_time: f64) -> Scenario {
    let mut s = Scenario::from_path(&nominal()).unwrap();
    apply_sets(
        &mut s,
        &[
            format!("tether.beads={beads}"),
            format!("simulation.end_time={end_time}"),
        ],
    )
    .unwrap();
    s
}

fn tether(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tether"))
        .args(args)
        .output()
        .unwrap()
}

fn without_wall_time(rows: &[SweepRow]) -> Vec<SweepRow> {
    rows.iter()
        .map(|r| {
            let mut r = r.clone();
            if let Ok(s) = &mut r.result {
                s.wall_time_s = 0.0;
            }
            r
        })
        .collect()
}

#[test]
fn stiffness_raises_tension_but_not_range() {
    let s = small(4, 8.0);
    let rows = run_sweep(
        &s,
        &SweepParam::Stiffness,
        &[10_000.0, 40_000.0, 75_000.0],
        Some(2),
        &|_| {},
    );
    let ok: Vec<_> = rows.iter().map(|r| r.result.as_ref().unwrap()).collect();
    assert!(
        ok[0].max_tension_n < ok[1].max_tension_n && ok[1].max_tension_n < ok[2].max_tension_n,
        "{ok:?}"
    );
    let ranges: Vec<f64> = ok.iter().map(|s| s.lead_range_m).collect();
    let spread = ranges.iter().cloned().fold(f64::MIN, f64::max)
        - ranges.iter().cloned().fold(f64::MAX, f64::min);
    assert!(
        spread < 0.005 * ranges[0],
        "lead range moved by {spread} m of {}",
        ranges[0]
    );
}

#[test]
fn sweep_is_the_same_for_any_job_count() {
    let s = small(3, 2.0);
    let values = [0.5, 1.0, 2.0, 5.0];
    let one = run_sweep(&s, &SweepParam::DragRatio, &values, Some(1), &|_| {});
    let two = run_sweep(&s, &SweepParam::DragRatio, &values, Some(2), &|_| {});
    assert_eq!(without_wall_time(&one), without_wall_time(&two));
    assert_eq!(
        one.iter().map(|r| r.index).collect::<Vec<_>>(),
        vec![0, 1, 2, 3]
    );
    assert_eq!(
        metric_values(one[0].result.as_ref().unwrap()).len(),
        METRIC_COLUMNS.len()
    );
}

#[test]
fn failing_runs_are_error_rows() {
    let s = small(3, 2.0);
    let seen = std::sync::Mutex::new(0);
    let rows = run_sweep(
        &s,
        &SweepParam::Stiffness,
        &[20_000.0, -5.0],
        Some(2),
        &|_| {
            *seen.lock().unwrap() += 1;
        },
    );
    assert_eq!(*seen.lock().unwrap(), 2);
    assert!(rows[0].result.is_ok());
    let e = rows[1].result.as_ref().unwrap_err();
    assert!(e.contains("tether.stiffness"), "{e}");
    // A run that fails while integrating.
    let rows = run_sweep(
        &s,
        &"simulation.max_steps".parse().unwrap(),
        &[5.0],
        None,
        &|_| {},
    );
    let e = rows[0].result.as_ref().unwrap_err();
    assert!(e.starts_with("simulation failed"), "{e}");
}

#[test]
fn nelder_mead_finds_the_minimum_of_a_bowl_with_a_barrier() {
    // min (x-3)^2 + 2 (y-1)^2 + B(x/2): the barrier keeps x below 2. The
    // minimum solves 2 (x - 3) + (mu/2) / (1 - x/2) = 0 (mu = 0.1), y = 1.
    let f = FnCost(|p: &[f64]| {
        (p[0] - 3.0).powi(2) + 2.0 * (p[1] - 1.0).powi(2) + barrier(Some(p[0] / 2.0))
    });
    let g = |x: f64| 2.0 * (x - 3.0) + 0.05 / (1.0 - x / 2.0);
    let (mut lo, mut hi) = (0.0, 2.0 - 1e-12);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let x_star = 0.5 * (lo + hi);
    assert!(x_star > 1.9 && x_star < 2.0, "{x_star}");
    let opts = NelderMeadOptions {
        max_iters: 500,
        sd_tolerance: 1e-15,
    };
    // Start infeasible (x > 2): the penalty's slope leads back inside.
    let r = nelder_mead(&f, initial_simplex(&[4.0, -2.0], 0.5), &opts).unwrap();
    assert!(
        (r.param[0] - x_star).abs() < 1e-4,
        "{:?} vs {x_star}",
        r.param
    );
    assert!((r.param[1] - 1.0).abs() < 1e-4, "{:?}", r.param);
    assert!(r.evaluations[0].cost > 1e3, "the start is infeasible");
    assert!(r.evaluations.iter().any(|e| e.iteration > 10));
}

#[test]
fn optimiser_is_deterministic_and_keeps_parameters_non_negative() {
    let s = small(3, 7.0);
    let opts = OptimizeOptions {
        nelder_mead: NelderMeadOptions {
            max_iters: 2,
            sd_tolerance: 1e-12,
        },
        ..Default::default()
    };
    let limits = Limits::maximum(Law::LineOutRate);
    let a = optimize_config(
        s.config(),
        Law::LineOutRate,
        &limits,
        [1.0; 4],
        2,
        Some(1),
        &opts,
    )
    .unwrap();
    let b = optimize_config(
        s.config(),
        Law::LineOutRate,
        &limits,
        [1.0; 4],
        2,
        Some(2),
        &opts,
    )
    .unwrap();
    assert_eq!((a.r1, a.r2, a.cost), (b.r1, b.r2, b.cost));
    assert_eq!(a.history.len(), b.history.len());
    assert!(a.r1 >= 0.0 && a.r2 >= 0.0);
    assert!(a.history.iter().all(|h| h.r1 >= 0.0 && h.r2 >= 0.0));
    assert_eq!(a.starts.len(), 2);
}

#[test]
fn envelope_command_streams_csv_and_figures() {
    let d = tempfile::tempdir().unwrap();
    let out = |name: &str| d.path().join(name);
    let run = |dir: &Path, jobs: &str| {
        let o = tether(&[
            "envelope",
            nominal().to_str().unwrap(),
            "--param",
            "stiffness",
            "--values",
            "20000,-1,60000",
            "--set",
            "tether.beads=3",
            "--set",
            "simulation.end_time=2",
            "--limits",
            "maximum",
            "--jobs",
            jobs,
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(dir.join("envelope.csv")).unwrap()
    };
    let one = run(&out("j1"), "1");
    let two = run(&out("j2"), "2");
    let strip = |text: &str| -> Vec<Vec<String>> {
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let h = r.headers().unwrap().clone();
        let wall = h.iter().position(|c| c == "wall_time_s").unwrap();
        r.records()
            .map(|x| {
                x.unwrap()
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != wall)
                    .map(|(_, v)| v.to_string())
                    .collect()
            })
            .collect()
    };
    assert_eq!(strip(&one), strip(&two));
    let rows = strip(&one);
    assert_eq!(rows.len(), 3);
    assert!(
        rows[1].last().unwrap().contains("tether.stiffness"),
        "{:?}",
        rows[1]
    );
    assert!(rows[0].last().unwrap().is_empty());
    // A US sweep: the file records its units, the figures are drawn in
    // them and named after their axes (lbf, ft), not the SI metric names.
    let units_col = csv::Reader::from_reader(one.as_bytes())
        .headers()
        .unwrap()
        .iter()
        .position(|c| c == "units")
        .expect("a units column");
    for r in csv::Reader::from_reader(one.as_bytes()).records() {
        assert_eq!(&r.unwrap()[units_col], "us");
    }
    for m in [
        "max_tension_lbf",
        "max_follower_accel_g",
        "time_to_steady_state_s",
        "lead_range_ft",
        "line_fully_out_time_s",
        "transient_max_tension_lbf",
    ] {
        let png = std::fs::read(out("j1").join(format!("{m}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG", "{m}");
    }
    assert!(!out("j1").join("max_tension_n.png").exists());
    // The figures can be redrawn from the CSV.
    let replot = out("replot");
    let o = tether(&[
        "plot",
        out("j1").join("envelope.csv").to_str().unwrap(),
        "--limits",
        "conservative",
        "--out",
        replot.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // By default in the recorded (US) units.
    assert!(replot.join("transient_max_tension_lbf.png").exists());
    assert!(replot.join("max_tension_lbf.png").exists());
    // SI figures of a US parameter column would mislabel the parameter.
    let o = tether(&[
        "plot",
        out("j1").join("envelope.csv").to_str().unwrap(),
        "--units",
        "si",
        "--out",
        replot.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("us units"));
    let t = tether_cli::plot::read_envelope_csv(&out("j1").join("envelope.csv")).unwrap();
    assert_eq!(t.units, Some(tether_app::scenario::Units::Us));
    assert_eq!(t.param, SweepParam::Stiffness);
    assert_eq!(t.curves.len(), 1);
    assert_eq!(t.curves[0].rows.len(), 3);
    assert!(t.curves[0].rows[1].result.is_err());
    assert_eq!(t.curves[0].transient.len(), 3);
    // A file from before the space-tether metrics (without their columns)
    // still reads, with the same rows.
    let text = std::fs::read_to_string(out("j1").join("envelope.csv")).unwrap();
    let space = [
        "units",
        "snatch_load_time_s",
        "snatch_load_element",
        "snatches",
        "deployment_max_tension_n",
        "untethered_lead_impact_time_s",
        "contacts",
        "first_contact_time_s",
        "max_contact_force_n",
        "time_in_contact_s",
        "face_impacts",
        "severance_time_s",
        "beads_absorbed",
    ];
    let mut rows = csv::Reader::from_reader(text.as_bytes());
    let header = rows.headers().unwrap().clone();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| !space.contains(&&header[i]))
        .collect();
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(keep.iter().map(|&i| &header[i])).unwrap();
    for r in rows.records() {
        let r = r.unwrap();
        w.write_record(keep.iter().map(|&i| &r[i])).unwrap();
    }
    let old = d.path().join("old-envelope.csv");
    std::fs::write(&old, w.into_inner().unwrap()).unwrap();
    let t_old = tether_cli::plot::read_envelope_csv(&old).unwrap();
    assert_eq!(t_old.curves[0].rows.len(), 3);
    assert_eq!(
        t_old.curves[0].rows[0]
            .result
            .as_ref()
            .unwrap()
            .max_tension_n,
        t.curves[0].rows[0].result.as_ref().unwrap().max_tension_n
    );
    // An unknown key is refused before any run.
    let o = tether(&[
        "envelope",
        nominal().to_str().unwrap(),
        "--param",
        "tether.stifness",
        "--values",
        "1",
        "--out",
        out("bad").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("stifness"));
}

#[test]
fn converge_has_one_row_per_bead_count_and_method() {
    let d = tempfile::tempdir().unwrap();
    let o = tether(&[
        "converge",
        nominal().to_str().unwrap(),
        "--beads",
        "2,3",
        "--deployment",
        "pop-out,all-out",
        "--set",
        "simulation.end_time=1.5",
        "--quiet",
        "--out",
        d.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut r = csv::Reader::from_path(d.path().join("converge.csv")).unwrap();
    let recs: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    let keys: Vec<(String, String)> = recs
        .iter()
        .map(|x| (x[0].to_string(), x[1].to_string()))
        .collect();
    assert_eq!(
        keys,
        [
            ("2", "pop-out"),
            ("3", "pop-out"),
            ("2", "all-out"),
            ("3", "all-out")
        ]
        .map(|(a, b)| (a.to_string(), b.to_string()))
    );
    for x in &recs {
        assert!(x[8].is_empty(), "{x:?}");
        assert!(x[2].parse::<f64>().unwrap() >= 0.0);
    }
    for f in [
        "converge_position_error.png",
        "converge_max_load.png",
        "converge_steps.png",
        "step_density_pop-out.png",
        "step_density_all-out.png",
        "step_density.csv",
    ] {
        assert!(d.path().join(f).exists(), "{f}");
    }
}

#[test]
fn plot_draws_the_figures_of_a_run() {
    let d = tempfile::tempdir().unwrap();
    let run_dir = d.path().join("run");
    let o = tether(&[
        "run",
        nominal().to_str().unwrap(),
        "--set",
        "tether.beads=3",
        "--set",
        "simulation.end_time=7",
        "--set",
        "simulation.output_rate=20",
        "--quiet",
        "--out",
        run_dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let figs = d.path().join("figs");
    let o = tether(&[
        "plot",
        run_dir.join("run.mcap").to_str().unwrap(),
        "--out",
        figs.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in tether_cli::plot::RUN_FIGURES {
        let png = std::fs::read(figs.join(f)).unwrap();
        assert_eq!(&png[1..4], b"PNG", "{f}");
    }
    let rec = tether_cli::plot::read_run(&run_dir.join("run.mcap")).unwrap();
    assert_eq!(rec.samples(), 141);
    assert!(rec.event("line-fully-out").is_some());
    assert_eq!(rec.units(), "us");
    // Not an MCAP file: a clear error.
    let o = tether(&[
        "plot",
        nominal().to_str().unwrap(),
        "--out",
        figs.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
}
