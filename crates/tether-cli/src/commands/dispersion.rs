//! `tether dispersion SCENARIO --spec SPEC.toml --runs N [--jobs J] [--out DIR] [--set ...] [--quiet]`
//!
//! A Monte Carlo dispersion (or, with `sampling = "saltelli"`, a Sobol'
//! sensitivity study) of the scenario: the uncertain inputs of the spec
//! ([`tether_app::dispersion::spec`]) drawn N times, every run streamed to
//! `dispersion.csv` and `dispersion.parquet`, then `statistics.csv`,
//! `sensitivity.csv`, `statistics.json` and the figures (histogram and CDF
//! of each metric, each metric against each input, the sensitivity bars)
//! written into DIR (default `./<scenario name>-dispersion/`), all
//! committed together at the end. A table of the statistics is printed.
//!
//! The same spec, seed and N give the same files bit for bit whatever
//! `--jobs` is. To run the study on a Dask cluster, use the Python package:
//! `tether.dispersion(scenario, spec, runs, client=Client(ADDRESS))`
//! (docs/dispersion.md).

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;

use super::progress::progress_bar;
use super::run::default_out_dir;
use super::{load_scenario, print_out, ScenarioArgs};
use crate::exit::CliError;
use crate::plot::figures::{
    write_chart, write_panels, write_stacked, Chart, HLine, Series, SeriesKind,
};
use crate::plot::Display;
use tether_app::control::Control;
use tether_app::dispersion::stats::quantile_sorted;
use tether_app::dispersion::table::run_study_with;
use tether_app::dispersion::{Collector, Method, Report, Spec, Study};
use tether_app::output::atomic::AtomicOutputs;
use tether_app::scenario::Units;

/// Arguments of `tether dispersion`.
#[derive(Debug, Clone, Args)]
pub struct DispersionArgs {
    /// Scenario and overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// The dispersion spec (TOML): inputs and distributions, correlation,
    /// sampling, seed, metrics, line strength (docs/dispersion.md).
    #[arg(long, value_name = "SPEC")]
    pub spec: PathBuf,
    /// Number of samples (for sampling = "saltelli" the base samples: the
    /// study then runs N × (inputs + 2) times).
    #[arg(long, value_name = "N")]
    pub runs: usize,
    /// Worker threads (default: every core). The results do not depend on
    /// it.
    #[arg(long, short)]
    pub jobs: Option<usize>,
    /// Output directory (default `./<scenario name>-dispersion/`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No figures.
    #[arg(long)]
    pub no_figures: bool,
    /// No progress bar and no table.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs `tether dispersion`.
pub fn dispersion(a: &DispersionArgs) -> Result<(), CliError> {
    let s = load_scenario(&a.scenario)?;
    let spec = Spec::from_path(&a.spec, &s)?;
    let units = s.units();
    let name = s.name().to_string();
    let study = Study::new(s, spec, a.runs)?;
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| default_out_dir(&format!("{name}-dispersion")));
    let total = study.runs();
    let bar = progress_bar(total as u64, a.quiet, "runs");
    let report = |done: usize, _total: usize| bar.set_position(done as u64);
    let ctl = Control::new().with_progress(&report);
    let figures = !a.no_figures;
    let names = study.input_names();
    let written = run_study_with(&study, &dir, a.jobs, &ctl, &mut |out, acc, r| {
        if figures {
            draw_figures(out, acc, r, &names, units)
        } else {
            Ok(())
        }
    })?;
    bar.finish_and_clear();
    if a.quiet {
        return Ok(());
    }
    let r = &written.report;
    let d = Display(units);
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{} runs ({} sampling, seed {}), {} failed; {:.0} % intervals",
        r.runs,
        r.sampling,
        r.seed,
        r.failed,
        r.confidence * 100.0
    );
    if let Some(e) = &r.first_error {
        let _ = writeln!(t, "first failure: {e}");
    }
    let _ = writeln!(
        t,
        "{:<26} {:>7} {:>12} {:>12} {:>12} {:>12} {:>12}",
        "metric", "n", "mean", "std", "p1", "p50", "p99"
    );
    for m in &r.statistics {
        // Forces and lengths in the scenario's units.
        let (f, unit): (Box<dyn Fn(f64) -> f64>, String) = if m.metric.ends_with("_n") {
            (Box::new(move |x| d.force(x)), d.force_unit().to_string())
        } else if m.metric.ends_with("_m") {
            (Box::new(move |x| d.length(x)), d.length_unit().to_string())
        } else {
            (Box::new(|x| x), String::new())
        };
        let label = if unit.is_empty() {
            m.metric.clone()
        } else {
            format!("{} ({unit})", m.metric)
        };
        let _ = writeln!(
            t,
            "{:<26} {:>7} {:>12.4} {:>12.4} {:>12.4} {:>12.4} {:>12.4}",
            label,
            m.n,
            f(m.mean.value),
            f(m.std.value),
            f(m.percentiles[0].value),
            f(m.percentiles[49].value),
            f(m.percentiles[98].value)
        );
    }
    if let Some(x) = &r.exceedance {
        let _ = writeln!(
            t,
            "P(snatch_load_n > {:.1} {}) = {:.4} ({} of {} runs; {:.0} % Wilson interval [{:.4}, {:.4}])",
            d.force(x.threshold),
            d.force_unit(),
            x.probability.value,
            x.exceeded,
            x.runs,
            r.confidence * 100.0,
            x.probability.ci_low,
            x.probability.ci_high
        );
    }
    if study.spec().method == Method::Saltelli {
        let _ = writeln!(t, "Sobol' indices (first order S, total ST):");
        for s in &r.sensitivity {
            if let Some(i) = &s.sobol {
                let _ = writeln!(
                    t,
                    "  {:<24} {:<22} S = {:>7.3}  ST = {:>7.3}",
                    s.metric, s.input, i.first.value, i.total.value
                );
            }
        }
    }
    let _ = writeln!(t, "wrote {}", dir.display());
    print_out(t)
}

/// A metric's values in the display units, and its axis label.
fn display_metric(metric: &str, units: Units) -> (Box<dyn Fn(f64) -> f64>, String) {
    let d = Display(units);
    if metric.ends_with("_n") {
        (
            Box::new(move |x| d.force(x)),
            format!("{metric} ({})", d.force_unit()),
        )
    } else if metric.ends_with("_m") {
        (
            Box::new(move |x| d.length(x)),
            format!("{metric} ({})", d.length_unit()),
        )
    } else {
        (Box::new(|x| x), metric.to_string())
    }
}

/// The most points drawn in a scatter panel (the first runs).
const SCATTER_POINTS: usize = 5000;

/// The figures of a study, registered with `out` so that they are
/// committed with the tables:
/// - `dist_<metric>.png`: histogram (40 bins) above the empirical CDF,
///   with the 1st, 50th and 99th percentiles;
/// - `scatter_<metric>.png`: the metric against each input (first 5000
///   runs);
/// - `sensitivity.png`: per metric, the Spearman rank correlation with
///   each input (and the Sobol' first-order and total indices with
///   `sampling = "saltelli"`), inputs numbered in spec order.
fn draw_figures(
    out: &mut AtomicOutputs,
    acc: &Collector,
    r: &Report,
    inputs: &[String],
    units: Units,
) -> Result<(), CliError> {
    let fig_err =
        |path: &std::path::Path, e: String| CliError::output(path, std::io::Error::other(e));
    let draw = |out: &mut AtomicOutputs,
                name: &str,
                f: &dyn Fn(&std::path::Path) -> Result<(), String>| {
        // Registered first (an empty file), then drawn over it.
        drop(out.create(name)?);
        let path = out.staging_dir().join(name);
        f(&path).map_err(|e| fig_err(&out.dir().join(name), e))
    };
    for (k, m) in acc.metrics.iter().enumerate() {
        let (conv, label) = display_metric(m, units);
        let mut v: Vec<f64> = acc.values[k]
            .iter()
            .filter(|x| x.is_finite())
            .map(|x| conv(*x))
            .collect();
        if v.is_empty() {
            continue;
        }
        v.sort_by(f64::total_cmp);
        let (lo, hi) = (v[0], v[v.len() - 1]);
        let bins = 40;
        let width = if hi > lo {
            (hi - lo) / bins as f64
        } else {
            1.0
        };
        let mut counts = vec![0usize; bins];
        for x in &v {
            let b = (((x - lo) / width) as usize).min(bins - 1);
            counts[b] += 1;
        }
        let n = v.len() as f64;
        let mut hist = Vec::new();
        for (b, c) in counts.iter().enumerate() {
            let (x0, x1) = (lo + b as f64 * width, lo + (b + 1) as f64 * width);
            let dens = *c as f64 / n / width;
            hist.extend([(x0, 0.0), (x0, dens), (x1, dens), (x1, 0.0)]);
        }
        let cdf: Vec<(f64, f64)> = (0..=400)
            .map(|i| {
                let p = i as f64 / 400.0;
                (quantile_sorted(&v, p), p)
            })
            .collect();
        let pct = |p: f64| quantile_sorted(&v, p);
        let marks: Vec<Series> = [(0.01, "p1"), (0.5, "p50"), (0.99, "p99")]
            .iter()
            .enumerate()
            .map(|(i, (p, l))| {
                Series::line(
                    format!("{l} = {:.4}", pct(*p)),
                    vec![(pct(*p), 0.0), (pct(*p), 1.0)],
                    i + 1,
                )
                .with_kind(SeriesKind::Dashed)
            })
            .collect();
        let mut cdf_series = vec![Series::line("empirical CDF", cdf, 0)];
        cdf_series.extend(marks);
        let charts = [
            Chart {
                title: format!("{m}: {} runs", v.len()),
                x_label: label.clone(),
                y_label: "probability density".into(),
                series: vec![Series::line("", hist, 0)],
                y_from_zero: true,
                ..Default::default()
            },
            Chart {
                title: String::new(),
                x_label: label.clone(),
                y_label: "P(X ≤ x)".into(),
                series: cdf_series,
                y_range: Some((0.0, 1.0)),
                legend: true,
                ..Default::default()
            },
        ];
        draw(out, &format!("dist_{m}.png"), &|p| {
            write_stacked(p, &charts)
        })?;

        let panels: Vec<Chart> = inputs
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let pts: Vec<(f64, f64)> = acc.inputs[i]
                    .iter()
                    .zip(&acc.values[k])
                    .take(SCATTER_POINTS)
                    .filter(|(_, y)| y.is_finite())
                    .map(|(x, y)| (*x, conv(*y)))
                    .collect();
                Chart {
                    title: name.clone(),
                    x_label: name.clone(),
                    y_label: label.clone(),
                    series: vec![Series::line("", pts, 0).with_kind(SeriesKind::Markers)],
                    ..Default::default()
                }
            })
            .collect();
        let cols = panels.len().min(3);
        let rows = panels.len().div_ceil(cols);
        draw(out, &format!("scatter_{m}.png"), &|p| {
            write_panels(
                p,
                &format!("{m} against each input (scenario units)"),
                &panels,
                rows,
                cols,
            )
        })?;
    }
    // Impact footprint: both bodies with their 50/90/99 % ellipses.
    if acc.impacts.iter().any(|v| v.len() >= 3) {
        let d = Display(units);
        let mut series = Vec::new();
        for (k, (pts, body)) in acc.impacts.iter().zip(["lead", "follower"]).enumerate() {
            if pts.is_empty() {
                continue;
            }
            let shown: Vec<(f64, f64)> = pts
                .iter()
                .take(SCATTER_POINTS)
                .map(|p| (d.length(p[0]), d.length(p[1])))
                .collect();
            let kind = if k == 0 {
                SeriesKind::Square
            } else {
                SeriesKind::Markers
            };
            series.push(
                Series::line(format!("{body} ({} impacts)", pts.len()), shown, k).with_kind(kind),
            );
            for (j, p) in [0.5, 0.9, 0.99].iter().enumerate() {
                if let Some(e) = ellipse(pts, *p) {
                    let e = e
                        .into_iter()
                        .map(|(x, y)| (d.length(x), d.length(y)))
                        .collect();
                    let label = format!("{body} {:.0} %", p * 100.0);
                    series.push(Series::line(label, e, k).with_kind(if j == 1 {
                        SeriesKind::Line
                    } else {
                        SeriesKind::Dashed
                    }));
                }
            }
        }
        let chart = Chart {
            title: "impact footprint (normal-fit ellipses of 50, 90 and 99 %)".into(),
            x_label: format!("downrange x from the release point ({})", d.length_unit()),
            y_label: format!("crossrange y ({})", d.length_unit()),
            series,
            legend: true,
            ..Default::default()
        };
        draw(out, "footprint.png", &|p| write_chart(p, &chart))?;
    }
    // Sensitivity: one panel per metric, x = input number.
    let panels: Vec<Chart> = acc
        .metrics
        .iter()
        .map(|m| {
            let rows: Vec<_> = r.sensitivity.iter().filter(|s| &s.metric == m).collect();
            let at = |f: &dyn Fn(&tether_app::dispersion::Sensitivity) -> Option<f64>| -> Vec<(f64, f64)> {
                rows.iter()
                    .enumerate()
                    .filter_map(|(i, s)| f(s).map(|y| ((i + 1) as f64, y)))
                    .collect()
            };
            let mut series = vec![Series::line("Spearman", at(&|s| Some(s.spearman)), 0)
                .with_kind(SeriesKind::Markers)];
            if rows.iter().any(|s| s.sobol.is_some()) {
                series.push(
                    Series::line("S (first)", at(&|s| s.sobol.as_ref().map(|i| i.first.value)), 1)
                        .with_kind(SeriesKind::Square),
                );
                series.push(
                    Series::line("ST (total)", at(&|s| s.sobol.as_ref().map(|i| i.total.value)), 2)
                        .with_kind(SeriesKind::Diamond),
                );
            }
            Chart {
                title: m.clone(),
                x_label: "input".into(),
                y_label: "index".into(),
                series,
                hlines: vec![HLine {
                    label: String::new(),
                    y: 0.0,
                }],
                x_range: Some((0.5, rows.len() as f64 + 0.5)),
                y_range: Some((-1.05, 1.05)),
                legend: true,
                ..Default::default()
            }
        })
        .collect();
    if !panels.is_empty() {
        let legend: Vec<String> = inputs
            .iter()
            .enumerate()
            .map(|(i, n)| format!("{} = {n}", i + 1))
            .collect();
        let cols = panels.len().min(3);
        let rows = panels.len().div_ceil(cols);
        let title = format!("sensitivity; inputs: {}", legend.join(", "));
        draw(out, "sensitivity.png", &|p| {
            write_panels(p, &title, &panels, rows, cols)
        })?;
    }
    Ok(())
}

/// The ellipse holding probability `p` of the bivariate normal fitted to
/// `pts` (mean and sample covariance): mean + √(−2 ln(1 − p)) · L ·
/// (cos θ, sin θ), L the Cholesky factor of the covariance (a degenerate
/// covariance, e.g. no crossrange spread, gives a line segment).
fn ellipse(pts: &[[f64; 2]], p: f64) -> Option<Vec<(f64, f64)>> {
    let n = pts.len() as f64;
    if pts.len() < 3 {
        return None;
    }
    let mx = pts.iter().map(|q| q[0]).sum::<f64>() / n;
    let my = pts.iter().map(|q| q[1]).sum::<f64>() / n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for q in pts {
        let (dx, dy) = (q[0] - mx, q[1] - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    let (sxx, sxy, syy) = (sxx / (n - 1.0), sxy / (n - 1.0), syy / (n - 1.0));
    let l11 = sxx.sqrt();
    if l11 <= 0.0 || !l11.is_finite() {
        return None;
    }
    let l21 = sxy / l11;
    let l22 = (syy - l21 * l21).max(0.0).sqrt();
    let r = (-2.0 * (1.0 - p).ln()).sqrt();
    Some(
        (0..=120)
            .map(|i| {
                let t = i as f64 / 120.0 * std::f64::consts::TAU;
                let (c, s) = (r * t.cos(), r * t.sin());
                (mx + l11 * c, my + l21 * c + l22 * s)
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn val_ellipse_of_a_known_normal() {
        // Points of a centred normal with σx = 2, σy = 1 placed on its 50 %
        // contour: the fitted 50 % ellipse passes through (±2·r, 0) and
        // (0, ±r) with r = √(2 ln 2).
        let r = (2.0 * 2f64.ln()).sqrt();
        let pts: Vec<[f64; 2]> = (0..400)
            .map(|i| {
                let t = i as f64 / 400.0 * std::f64::consts::TAU;
                [2.0 * t.cos(), t.sin()]
            })
            .collect();
        // The sample covariance of points on the unit-σ ellipse is
        // diag(4, 1)/2 · n/(n-1): scale the expected radius by it.
        let k = (0.5f64 * 400.0 / 399.0).sqrt();
        let e = ellipse(&pts, 0.5).unwrap();
        let max_x = e.iter().map(|p| p.0).fold(f64::MIN, f64::max);
        let max_y = e.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert!((max_x - 2.0 * r * k).abs() < 1e-3, "{max_x}");
        assert!((max_y - r * k).abs() < 1e-3, "{max_y}");
    }
}
