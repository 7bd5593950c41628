//! `tether plot A/run.mcap B/run.mcap … --labels … --untethered`: several
//! runs overlaid. The figures' series are checked against the records they
//! come from (converted to US units with the definitions of the foot and the
//! pound-force, not the program's constants), the untethered lead against
//! `summary.json`, and the bars of `maxima.png` against each `summary.json`.

use std::path::{Path, PathBuf};
use std::process::Command;

use tether_cli::plot::{overlay_figures, read_run, Figure, LabelledRun, OVERLAY_FIGURES};

/// The international foot, m, and the pound-force, N (exact definitions).
const FT: f64 = 0.3048;
const LBF: f64 = 0.453_592_37 * 9.806_65;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tether(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tether"))
        .args(args)
        .output()
        .unwrap()
}

/// Runs a frost1999 scenario at 3 beads to 7 s (the snatch is at about
/// 5.8 s), 20 samples per second, into `dir`.
fn small_run(scenario: &str, dir: &Path, extra: &[&str]) {
    let path = repo().join("scenarios/frost1999").join(scenario);
    let mut args = vec![
        "run",
        path.to_str().unwrap(),
        "--set",
        "tether.beads=3",
        "--set",
        "simulation.end_time=7",
        "--set",
        "simulation.output_rate=20",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = tether(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-9)
}

#[test]
fn val_overlay_draws_the_records_of_the_three_reel_cases() {
    let d = tempfile::tempdir().unwrap();
    let names = ["nominal", "reel-line-out-rate", "reel-line-out"];
    let dirs: Vec<PathBuf> = names.iter().map(|n| d.path().join(n)).collect();
    for (n, dir) in names.iter().zip(&dirs) {
        small_run(&format!("{n}.toml"), dir, &[]);
    }
    let mcaps: Vec<String> = dirs
        .iter()
        .map(|p| p.join("run.mcap").to_str().unwrap().to_string())
        .collect();
    let figs = d.path().join("figs");
    let mut args: Vec<&str> = vec!["plot"];
    args.extend(mcaps.iter().map(String::as_str));
    args.extend([
        "--labels",
        "none,rate,line out",
        "--untethered",
        "--quiet",
        "--out",
        figs.to_str().unwrap(),
    ]);
    let o = tether(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in OVERLAY_FIGURES {
        let png = std::fs::read(figs.join(f)).unwrap();
        assert_eq!(&png[1..4], b"PNG", "{f}");
    }

    // The series drawn are the records, in ft, ft/s and lbf.
    let recs: Vec<_> = dirs
        .iter()
        .map(|p| read_run(&p.join("run.mcap")).unwrap())
        .collect();
    let labels = ["none", "rate", "line out"];
    let runs: Vec<LabelledRun<'_>> = labels
        .iter()
        .zip(&recs)
        .map(|(label, rec)| LabelledRun { label, rec })
        .collect();
    let free = tether_cli::plot::untethered_lead(&recs[0], &dirs[0]).unwrap();
    let sums: Vec<tether_core::Summary> = dirs
        .iter()
        .map(|p| {
            let s = summary(p);
            let v: Vec<Option<f64>> = tether_app::sweep::METRIC_COLUMNS
                .iter()
                .map(|k| s[*k].as_f64())
                .collect();
            tether_app::sweep::summary_from_metrics(&v)
        })
        .collect();
    let set = overlay_figures(
        &runs,
        std::slice::from_ref(&free),
        Some(&sums),
        tether_app::scenario::Units::Us,
    );
    let names: Vec<&str> = set.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, OVERLAY_FIGURES);
    let fig = |name: &str| -> &Figure { &set.iter().find(|(n, _)| n == name).unwrap().1 };
    let series = |name: &str, chart: usize, label: &str| -> Vec<(f64, f64)> {
        fig(name).charts()[chart]
            .series
            .iter()
            .find(|s| s.label == label)
            .unwrap_or_else(|| panic!("{name}: no series {label:?}"))
            .points
            .clone()
    };
    for (k, rec) in recs.iter().enumerate() {
        let n = rec.samples();
        assert!(n > 100, "{n} samples");
        let label = labels[k];
        let p0 = rec.lead.position_m[0];
        // Trajectory: range from the lead's release point, altitude, ft.
        for (body, track) in [("lead", &rec.lead), ("follower", &rec.follower)] {
            let pts = series("trajectory.png", 0, &format!("{label}: {body}"));
            assert_eq!(pts.len(), n);
            for (p, q) in pts.iter().zip(&track.position_m) {
                let range = ((q[0] - p0[0]).powi(2) + (q[1] - p0[1]).powi(2)).sqrt() / FT;
                assert!(close(p.0, range, 1e-12) && close(p.1, q[2] / FT, 1e-12));
            }
        }
        // Line out (ft) and its rate (ft/s) against time.
        let lo = series("line_out.png", 0, label);
        let rate = series("line_out.png", 1, label);
        for (i, r) in rec.reel[..n].iter().enumerate() {
            assert_eq!(lo[i].0, r.0);
            assert!(close(lo[i].1, r.1 / FT, 1e-12) && close(rate[i].1, r.2 / FT, 1e-12));
        }
        // Speeds: the leads on top, the followers below, ft/s.
        for (chart, track) in [(0, &rec.lead), (1, &rec.follower)] {
            let pts = series("speeds.png", chart, label);
            assert_eq!(pts.len(), n);
            for (i, p) in pts.iter().enumerate() {
                assert_eq!(p.0, track.time_s[i]);
                assert!(close(p.1, track.speed_m_s[i] / FT, 1e-12));
            }
        }
        // Tension of the end elements, lbf.
        let lead_end = series("tension_ends.png", 0, label);
        let follower_end = series("tension_ends.png", 1, label);
        for (i, t) in rec.tension[..n].iter().enumerate() {
            assert_eq!(lead_end[i].0, t.time_s);
            assert!(close(lead_end[i].1, t.lead_end_n / LBF, 1e-12));
            assert!(close(follower_end[i].1, t.follower_end_n / LBF, 1e-12));
        }
        // The bars are the summary's values: transient load (the larger of
        // the deployment and snatch loads; the largest tension of a run
        // whose line neither pays out nor snatches), acceleration, time to
        // steady state.
        let s = summary(&dirs[k]);
        let (dep, snatch) = (
            s["deployment_max_tension_n"].as_f64(),
            s["snatch_load_n"].as_f64(),
        );
        let transient = match (dep, snatch) {
            (None, None) => s["max_tension_n"].as_f64().unwrap(),
            _ => dep.unwrap_or(0.0).max(snatch.unwrap_or(0.0)),
        };
        let bar = |chart: usize| fig("maxima.png").charts()[chart].series[k].clone();
        assert_eq!(bar(0).points, vec![((k + 1) as f64, transient / LBF)]);
        assert_eq!(
            bar(1).points,
            vec![((k + 1) as f64, s["max_follower_accel_g"].as_f64().unwrap())]
        );
        match s["time_to_steady_state_s"].as_f64() {
            Some(t) => assert_eq!(bar(2).points, vec![((k + 1) as f64, t)]),
            None => assert_eq!(bar(2).kind, tether_cli::plot::SeriesKind::Cross),
        }
    }
    // The reel laws lower the transient load against no resistance.
    let t = |k: usize| fig("maxima.png").charts()[0].series[k].points[0].1;
    assert!(t(1) < t(0) && t(2) < t(0), "{} {} {}", t(0), t(1), t(2));

    // The untethered lead: from the release to the ground (z = 0), its
    // range that of summary.json (flown by the engine), longer than the
    // tethered lead's, on the trajectory and the lead speeds.
    let s0 = summary(&dirs[0]);
    let end = *free.position_m.last().unwrap();
    assert_eq!(end[2], 0.0);
    assert_eq!(free.position_m[0], recs[0].lead.position_m[0]);
    let range_m = ((end[0] - free.position_m[0][0]).powi(2)
        + (end[1] - free.position_m[0][1]).powi(2))
    .sqrt();
    let want = s0["untethered_lead_range_m"].as_f64().unwrap();
    assert!(close(range_m, want, 1e-5), "{range_m} vs {want}");
    let t_land = *free.time_s.last().unwrap();
    assert!(close(
        t_land,
        s0["untethered_lead_impact_time_s"].as_f64().unwrap(),
        1e-5
    ));
    let drawn = series("trajectory.png", 0, "untethered lead");
    assert!(close(drawn.last().unwrap().0, want / FT, 1e-5));
    assert!(drawn.last().unwrap().0 > series("trajectory.png", 0, "none: lead").last().unwrap().0);
    // Sampled at the run's interval (0.05 s) up to the landing.
    assert!(free
        .time_s
        .windows(2)
        .all(|w| w[1] > w[0] && w[1] - w[0] <= 0.05 + 1e-9));
    assert_eq!(
        series("speeds.png", 0, "untethered lead").len(),
        free.time_s.len()
    );
    // The three reel cases share their release: one untethered lead.
    assert_eq!(
        fig("trajectory.png").charts()[0]
            .series
            .iter()
            .filter(|s| s.label.starts_with("untethered"))
            .count(),
        1
    );
}

#[test]
fn overlay_errors_are_clear() {
    let d = tempfile::tempdir().unwrap();
    let (a, b) = (d.path().join("a"), d.path().join("b"));
    small_run("nominal.toml", &a, &["--set", "simulation.end_time=1"]);
    small_run(
        "nominal.toml",
        &b,
        &[
            "--set",
            "simulation.end_time=1",
            "--set",
            "follower.drag_ratio=5",
        ],
    );
    let (ma, mb) = (a.join("run.mcap"), b.join("run.mcap"));
    let (ma, mb) = (ma.to_str().unwrap(), mb.to_str().unwrap());
    let out = d.path().join("o");
    let out = out.to_str().unwrap();
    let fails = |args: &[&str], text: &str| {
        let o = tether(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(text), "{args:?}: {err}");
    };
    fails(
        &["plot", ma, mb, "--labels", "x", "--out", out],
        "--labels gives 1 names for 2 runs",
    );
    fails(&["plot", ma, mb], "give --out DIR");
    fails(&["plot", ma, "--labels", "x"], "two or more run.mcap files");
    let csv = d.path().join("envelope.csv");
    std::fs::write(&csv, "x").unwrap();
    fails(
        &["plot", ma, csv.to_str().unwrap(), "--out", out],
        "drawn alone",
    );
    assert!(!Path::new(out).exists(), "nothing written on an error");
    // Default labels: the directories' names; without summary.json no
    // maxima figure, and a note saying why.
    std::fs::remove_file(b.join("summary.json")).unwrap();
    let o = tether(&["plot", ma, mb, "--out", out]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("maxima.png not drawn"));
    assert!(Path::new(out).join("trajectory.png").exists());
    assert!(!Path::new(out).join("maxima.png").exists());
}
