//! The figures of runs read back from their MCAP files: a drop run's
//! ([`RUN_FIGURES`]), a space-tether run's ([`SPACE_FIGURES`]) and several
//! drop runs overlaid ([`OVERLAY_FIGURES`]: `tether plot A/run.mcap
//! B/run.mcap … --labels …`). Each set is built as data ([`Figure`]s of
//! [`Chart`]s, in display units) and written by [`write_figures`], so the
//! drawn series can be checked against the records.

use std::path::{Path, PathBuf};

use tether_app::scenario::Units;
use tether_app::sweep::transient_max_tension;
use tether_core::Summary;

use super::figures::{write_chart, write_panels, write_stacked, Chart, Series, SeriesKind};
use super::mcap_read::{BodyTrack, RunRecord, TensionSample};
use super::Display;

/// The file names `tether plot` writes.
pub const RUN_FIGURES: [&str; 5] = [
    "shape_sequence.png",
    "trajectory.png",
    "line_out.png",
    "speeds.png",
    "tension_ends.png",
];

/// The sample indices of the shape-sequence frames (about 12): two during
/// pay-out, the snatch, seven every 0.5 s after it, one midway and the
/// last sample; 12 evenly spaced samples when there is no snatch.
pub fn frame_indices(times: &[f64], full_out_s: Option<f64>, snatch_s: Option<f64>) -> Vec<usize> {
    let Some(&t_end) = times.last() else {
        return Vec::new();
    };
    let wanted: Vec<f64> = match snatch_s {
        Some(ts) => {
            let full = full_out_s.unwrap_or(ts);
            let mut w = vec![0.4 * full, 0.97 * full, ts];
            w.extend((1..=7).map(|k| ts + 0.5 * k as f64));
            let after = ts + 3.5;
            w.push(after + 0.5 * (t_end - after));
            w.push(t_end);
            w
        }
        None => (0..12).map(|k| t_end * k as f64 / 11.0).collect(),
    };
    let mut out: Vec<usize> = Vec::new();
    for t in wanted {
        let t = t.clamp(times[0], t_end);
        let i = nearest(times, t);
        if !out.contains(&i) {
            out.push(i);
        }
    }
    out.sort_unstable();
    out
}

/// The index of the sample nearest to `t` (`times` sorted, not empty).
fn nearest(times: &[f64], t: f64) -> usize {
    match times.binary_search_by(|x| x.total_cmp(&t)) {
        Ok(i) => i,
        Err(0) => 0,
        Err(i) if i >= times.len() => times.len() - 1,
        Err(i) => {
            if (times[i] - t).abs() < (t - times[i - 1]).abs() {
                i
            } else {
                i - 1
            }
        }
    }
}

/// Node positions of a sample: lead, beads (one on the reel sits at the
/// lead), follower.
fn nodes(lead: [f64; 3], beads: &[Option<[f64; 3]>], follower: [f64; 3]) -> Vec<[f64; 3]> {
    let mut v = vec![lead];
    v.extend(beads.iter().map(|b| b.unwrap_or(lead)));
    v.push(follower);
    v
}

/// The file names `tether plot` writes for a space-tether run
/// ([`RunRecord::is_space`]).
pub const SPACE_FIGURES: [&str; 6] = [
    "shape_sequence.png",
    "shape_sequence_xy.png",
    "contacts.png",
    "contact_positions.png",
    "line_out.png",
    "tension_ends.png",
];

/// The file names `tether plot A/run.mcap B/run.mcap …` writes (several
/// runs overlaid; `maxima.png` only when every run has its `summary.json`
/// beside its `run.mcap`).
pub const OVERLAY_FIGURES: [&str; 5] = [
    "trajectory.png",
    "line_out.png",
    "speeds.png",
    "tension_ends.png",
    "maxima.png",
];

/// A figure to write: one chart, charts stacked vertically, or a grid of
/// small panels under a title (`cols` columns).
#[derive(Debug, Clone, PartialEq)]
pub enum Figure {
    /// One chart of [`CHART_SIZE`](super::figures::CHART_SIZE).
    Single(Chart),
    /// Charts stacked vertically.
    Stacked(Vec<Chart>),
    /// Small panels in a grid.
    Panels {
        /// The title above the grid.
        title: String,
        /// The panels, row by row.
        panels: Vec<Chart>,
        /// Columns of the grid.
        cols: usize,
    },
}

impl Figure {
    /// Its charts, top to bottom (row by row for panels).
    pub fn charts(&self) -> &[Chart] {
        match self {
            Figure::Single(c) => std::slice::from_ref(c),
            Figure::Stacked(v) => v,
            Figure::Panels { panels, .. } => panels,
        }
    }
}

/// Writes each named figure into `dir` (created if needed); returns the
/// paths written, in order. The one routine every figure set of a run
/// (single, space or overlaid) is written through.
pub fn write_figures(dir: &Path, figures: &[(String, Figure)]) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let mut written = Vec::new();
    for (name, f) in figures {
        let path = dir.join(name);
        match f {
            Figure::Single(c) => write_chart(&path, c)?,
            Figure::Stacked(v) => write_stacked(&path, v)?,
            Figure::Panels {
                title,
                panels,
                cols,
            } => {
                let cols = (*cols).max(1);
                let rows = panels.len().div_ceil(cols).max(1);
                write_panels(&path, title, panels, rows, cols)?
            }
        }
        written.push(path);
    }
    Ok(written)
}

/// One run of a figure set: its legend label and its record.
#[derive(Debug, Clone, Copy)]
pub struct LabelledRun<'a> {
    /// Legend text (the run's name in an overlay).
    pub label: &'a str,
    /// The run.
    pub rec: &'a RunRecord,
}

/// The colour of run `k` of `n` for one of its two bodies (`body` 0 = lead,
/// 1 = follower): a single run's bodies get two colours, overlaid runs one
/// colour each (the follower dashed where both are drawn).
fn run_color(k: usize, n: usize, body: usize) -> usize {
    if n == 1 {
        body
    } else {
        k
    }
}

/// A legend label: `what` alone for a single run, `label: what` (or
/// `label` when `what` is empty) for overlaid runs.
fn run_label(run: &LabelledRun<'_>, n: usize, what: &str) -> String {
    match (n, what.is_empty()) {
        (1, _) => what.to_string(),
        (_, true) => run.label.to_string(),
        (_, false) => format!("{}: {what}", run.label),
    }
}

/// Horizontal distance from the lead's release point and altitude of a
/// track, display units (`origin`: the lead's first position, m).
fn range_altitude(d: Display, origin: [f64; 3], pos: &[[f64; 3]]) -> Vec<(f64, f64)> {
    pos.iter()
        .map(|p| {
            (
                d.length(((p[0] - origin[0]).powi(2) + (p[1] - origin[1]).powi(2)).sqrt()),
                d.length(p[2]),
            )
        })
        .collect()
}

/// Altitude against range of every run's lead (solid) and follower
/// (dashed), each from its own lead's release point, and of each untethered
/// lead given (dashed grey).
pub fn trajectory_chart(runs: &[LabelledRun<'_>], untethered: &[BodyTrack], d: Display) -> Chart {
    let n = runs.len();
    let lu = d.length_unit();
    let mut series = Vec::new();
    for (k, r) in runs.iter().enumerate() {
        let m = r.rec.samples();
        let origin = r.rec.lead.position_m[0];
        series.push(Series::line(
            run_label(r, n, "lead"),
            range_altitude(d, origin, &r.rec.lead.position_m[..m]),
            run_color(k, n, 0),
        ));
        series.push(
            Series::line(
                run_label(r, n, "follower"),
                range_altitude(d, origin, &r.rec.follower.position_m[..m]),
                run_color(k, n, 1),
            )
            .with_kind(SeriesKind::Dashed),
        );
    }
    for (j, u) in untethered.iter().enumerate() {
        let label = if untethered.len() == 1 {
            "untethered lead".to_string()
        } else {
            format!("untethered lead {}", j + 1)
        };
        let origin = u.position_m.first().copied().unwrap_or([0.0; 3]);
        series.push(
            Series::line(label, range_altitude(d, origin, &u.position_m), 7)
                .with_kind(SeriesKind::Dashed),
        );
    }
    Chart {
        title: "Altitude against range".into(),
        x_label: format!("range ({lu})"),
        y_label: format!("altitude ({lu})"),
        series,
        y_from_zero: true,
        legend: true,
        ..Default::default()
    }
}

/// Speed against time of a track, display units.
fn speed_of(d: Display, b: &BodyTrack, m: usize) -> Vec<(f64, f64)> {
    (0..m.min(b.time_s.len()).min(b.speed_m_s.len()))
        .map(|i| (b.time_s[i], d.length(b.speed_m_s[i])))
        .collect()
}

/// The speeds: for one run both bodies on one chart, for several runs the
/// leads (thesis figs. 12, 19, 23, 28) above the followers (figs. 13, 20,
/// 24, 29); the untethered leads given with the leads.
pub fn speeds_figure(runs: &[LabelledRun<'_>], untethered: &[BodyTrack], d: Display) -> Figure {
    let n = runs.len();
    let su = d.speed_unit();
    let free: Vec<Series> = untethered
        .iter()
        .enumerate()
        .map(|(j, u)| {
            let label = if untethered.len() == 1 {
                "untethered lead".to_string()
            } else {
                format!("untethered lead {}", j + 1)
            };
            Series::line(label, speed_of(d, u, u.time_s.len()), 7).with_kind(SeriesKind::Dashed)
        })
        .collect();
    let chart = |title: &str, series: Vec<Series>| Chart {
        title: title.into(),
        x_label: "time (s)".into(),
        y_label: format!("speed ({su})"),
        series,
        y_from_zero: true,
        legend: true,
        ..Default::default()
    };
    if n == 1 {
        let r = &runs[0];
        let m = r.rec.samples();
        let mut s = vec![
            Series::line("lead", speed_of(d, &r.rec.lead, m), 0),
            Series::line("follower", speed_of(d, &r.rec.follower, m), 1),
        ];
        s.extend(free);
        return Figure::Single(chart("Speed of the lead and the follower", s));
    }
    let per_run = |f: &dyn Fn(&RunRecord) -> &BodyTrack| -> Vec<Series> {
        runs.iter()
            .enumerate()
            .map(|(k, r)| Series::line(r.label, speed_of(d, f(r.rec), r.rec.samples()), k))
            .collect()
    };
    let mut leads = per_run(&|r| &r.lead);
    leads.extend(free);
    Figure::Stacked(vec![
        chart("Speed of the lead", leads),
        chart("Speed of the follower", per_run(&|r| &r.follower)),
    ])
}

/// Line out above line-out rate against time, one curve per run (thesis
/// figs. 10, 17, 22, 33 and 34); `rate_from_zero`: the rate axis starts at
/// 0 (a retrieval's rate is negative).
pub fn line_out_figure(runs: &[LabelledRun<'_>], d: Display, rate_from_zero: bool) -> Figure {
    let n = runs.len();
    let (lu, su) = (d.length_unit(), d.speed_unit());
    let per_run = |col: usize, f: fn(&(f64, f64, f64)) -> f64| -> Vec<Series> {
        runs.iter()
            .enumerate()
            .map(|(k, r)| {
                let pts = r.rec.reel[..r.rec.samples()]
                    .iter()
                    .map(|x| (x.0, d.length(f(x))))
                    .collect();
                Series::line(run_label(r, n, ""), pts, if n == 1 { col } else { k })
            })
            .collect()
    };
    Figure::Stacked(vec![
        Chart {
            title: "Line out".into(),
            x_label: "time (s)".into(),
            y_label: format!("line out ({lu})"),
            series: per_run(0, |x| x.1),
            y_from_zero: true,
            legend: n > 1,
            ..Default::default()
        },
        Chart {
            title: "Line-out rate".into(),
            x_label: "time (s)".into(),
            y_label: format!("line-out rate ({su})"),
            series: per_run(1, |x| x.2),
            y_from_zero: rate_from_zero,
            legend: n > 1,
            ..Default::default()
        },
    ])
}

/// The tension of the elements at both ends of the line: one chart for one
/// run, the lead end above the follower end (thesis figs. 30–32) for
/// several.
pub fn tension_ends_figure(runs: &[LabelledRun<'_>], d: Display) -> Figure {
    let n = runs.len();
    let fu = d.force_unit();
    let end = |r: &LabelledRun<'_>, f: fn(&TensionSample) -> f64| -> Vec<(f64, f64)> {
        r.rec.tension[..r.rec.samples()]
            .iter()
            .map(|t| (t.time_s, d.force(f(t))))
            .collect()
    };
    let chart = |title: &str, series: Vec<Series>| Chart {
        title: title.into(),
        x_label: "time (s)".into(),
        y_label: format!("tension ({fu})"),
        series,
        y_from_zero: true,
        legend: true,
        ..Default::default()
    };
    if n == 1 {
        let r = &runs[0];
        return Figure::Single(chart(
            "Tension at both ends of the line",
            vec![
                Series::line("element at the lead", end(r, |t| t.lead_end_n), 0),
                Series::line("element at the follower", end(r, |t| t.follower_end_n), 1),
            ],
        ));
    }
    let per_run = |f: fn(&TensionSample) -> f64| -> Vec<Series> {
        runs.iter()
            .enumerate()
            .map(|(k, r)| Series::line(r.label, end(r, f), k))
            .collect()
    };
    Figure::Stacked(vec![
        chart(
            "Tension of the element at the lead",
            per_run(|t| t.lead_end_n),
        ),
        chart(
            "Tension of the element at the follower",
            per_run(|t| t.follower_end_n),
        ),
    ])
}

/// Bar charts of each run's transient line load (the thesis' maximum
/// snatch load, fig. 35: [`transient_max_tension`]), largest follower
/// acceleration (fig. 36) and time to steady state (fig. 37; a run that
/// never settles has no bar and a cross at 0), one bar per run, from the
/// runs' summaries.
pub fn maxima_figure(labels: &[&str], summaries: &[Summary], d: Display) -> Figure {
    let cats: Vec<String> = labels.iter().map(|l| l.to_string()).collect();
    let bars = |f: &dyn Fn(&Summary) -> Option<f64>| -> Vec<Series> {
        let mut out = Vec::new();
        for (k, (l, s)) in labels.iter().zip(summaries).enumerate() {
            let x = (k + 1) as f64;
            match f(s) {
                Some(v) => out.push(Series::line(*l, vec![(x, v)], k).with_kind(SeriesKind::Bars)),
                None => out.push(
                    Series::line(format!("{l}: no value"), vec![(x, 0.0)], k)
                        .with_kind(SeriesKind::Cross),
                ),
            }
        }
        out
    };
    let chart = |title: &str, y_label: String, series: Vec<Series>| Chart {
        title: title.into(),
        x_label: String::new(),
        y_label,
        series,
        y_from_zero: true,
        x_categories: cats.clone(),
        ..Default::default()
    };
    Figure::Stacked(vec![
        chart(
            "Transient line load (the larger of the deployment and snatch loads)",
            format!("transient load ({})", d.force_unit()),
            bars(&|s| Some(d.force(transient_max_tension(s)))),
        ),
        chart(
            "Maximum acceleration of the follower",
            "maximum follower acceleration (g)".into(),
            bars(&|s| Some(s.max_follower_accel_g)),
        ),
        chart(
            "Time to reach steady state",
            "time to steady state (s)".into(),
            bars(&|s| s.time_to_steady_state_s),
        ),
    ])
}

/// The tether shape sequence of a drop run (thesis figs. 11 and 18): about
/// 12 frames relative to the lead, the element of maximum tension marked.
fn shape_sequence(rec: &RunRecord, d: Display) -> Figure {
    let n = rec.samples();
    let lu = d.length_unit();
    let times: Vec<f64> = rec.lead.time_s[..n].to_vec();
    let snatch = rec.event("snatch");
    let full = rec.event("line-fully-out");
    // Frames while the bodies fly: up to the last sample before the first
    // ground impact (after it the line lies on the ground, an empty frame).
    let flying = rec
        .event("ground-impact")
        .map_or(times.len(), |ti| times.partition_point(|&t| t < ti))
        .max(1)
        .min(times.len());
    let frames = frame_indices(&times[..flying], full, snatch);
    let mut panels = Vec::new();
    let (mut xs, mut zs) = (Vec::new(), Vec::new());
    let mut shapes = Vec::new();
    for &i in &frames {
        let lead = rec.lead.position_m[i];
        let nd = nodes(lead, &rec.beads[i].1, rec.follower.position_m[i]);
        let rel: Vec<(f64, f64)> = nd
            .iter()
            .map(|p| (d.length(p[0] - lead[0]), d.length(p[2] - lead[2])))
            .collect();
        xs.extend(rel.iter().map(|p| p.0));
        zs.extend(rel.iter().map(|p| p.1));
        let e = rec.tension[i]
            .max_tension_element
            .min(rel.len().saturating_sub(2));
        let diamond = if rec.tension[i].max_tension_n > 0.0 && rel.len() >= 2 {
            vec![(
                (rel[e].0 + rel[e + 1].0) / 2.0,
                (rel[e].1 + rel[e + 1].1) / 2.0,
            )]
        } else {
            Vec::new()
        };
        shapes.push((i, rel, diamond));
    }
    let range = |v: &[f64]| {
        let lo = v
            .iter()
            .copied()
            .filter(|x| x.is_finite())
            .fold(f64::INFINITY, f64::min);
        let hi = v
            .iter()
            .copied()
            .filter(|x| x.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
        let pad = 0.06 * (hi - lo).max(1.0);
        (lo - pad, hi + pad)
    };
    let (xr, zr) = (range(&xs), range(&zs));
    for (k, (i, rel, diamond)) in shapes.into_iter().enumerate() {
        let t = times[i];
        let mark = if snatch.map(|ts| nearest(&times, ts)) == Some(i) {
            " - snatch"
        } else {
            ""
        };
        let lead_pt = vec![rel[0]];
        let follower_pt = vec![*rel.last().expect("two nodes at least")];
        panels.push(Chart {
            title: format!("frame {}: t = {t:.2} s{mark}", k + 1),
            x_label: format!("x - x_lead ({lu})"),
            y_label: format!("z - z_lead ({lu})"),
            series: vec![
                Series::line("line", rel, 0),
                Series::line("lead", lead_pt, 6).with_kind(SeriesKind::Square),
                Series::line("follower", follower_pt, 4).with_kind(SeriesKind::Markers),
                Series::line("max tension", diamond, 1).with_kind(SeriesKind::Diamond),
            ],
            x_range: Some(xr),
            y_range: Some(zr),
            equal_aspect: true,
            legend: k == 0,
            ..Default::default()
        });
    }
    Figure::Panels {
        title: "Tether shape sequence (lead at the origin, equal scales; diamond: maximum tension)"
            .into(),
        panels,
        cols: 4,
    }
}

/// The figures of a drop run ([`RUN_FIGURES`], in that order), with the
/// untethered lead on the trajectory and the speeds when given.
pub fn run_figures(
    rec: &RunRecord,
    units: Units,
    untethered: Option<&BodyTrack>,
) -> Vec<(String, Figure)> {
    let d = Display(units);
    let one = [LabelledRun { label: "", rec }];
    let free: Vec<BodyTrack> = untethered.into_iter().cloned().collect();
    vec![
        (RUN_FIGURES[0].into(), shape_sequence(rec, d)),
        (
            RUN_FIGURES[1].into(),
            Figure::Single(trajectory_chart(&one, &free, d)),
        ),
        (RUN_FIGURES[2].into(), line_out_figure(&one, d, true)),
        (RUN_FIGURES[3].into(), speeds_figure(&one, &free, d)),
        (RUN_FIGURES[4].into(), tension_ends_figure(&one, d)),
    ]
}

/// The figures of several drop runs overlaid (the first four of
/// [`OVERLAY_FIGURES`], and `maxima.png` when `summaries` has one summary
/// per run), with the untethered leads given on the trajectory and speed
/// figures.
pub fn overlay_figures(
    runs: &[LabelledRun<'_>],
    untethered: &[BodyTrack],
    summaries: Option<&[Summary]>,
    units: Units,
) -> Vec<(String, Figure)> {
    let d = Display(units);
    let mut out = vec![
        (
            OVERLAY_FIGURES[0].into(),
            Figure::Single(trajectory_chart(runs, untethered, d)),
        ),
        (OVERLAY_FIGURES[1].into(), line_out_figure(runs, d, true)),
        (
            OVERLAY_FIGURES[2].into(),
            speeds_figure(runs, untethered, d),
        ),
        (OVERLAY_FIGURES[3].into(), tension_ends_figure(runs, d)),
    ];
    if let Some(s) = summaries.filter(|s| s.len() == runs.len()) {
        let labels: Vec<&str> = runs.iter().map(|r| r.label).collect();
        out.push((OVERLAY_FIGURES[4].into(), maxima_figure(&labels, s, d)));
    }
    out
}

/// Writes the figures of a run into `dir`; returns their paths. A space
/// run ([`RunRecord::is_space`]) gets [`SPACE_FIGURES`], a drop
/// [`RUN_FIGURES`].
pub fn plot_run(rec: &RunRecord, dir: &Path, units: Units) -> Result<Vec<PathBuf>, String> {
    plot_run_with(rec, dir, units, None)
}

/// As [`plot_run`], with the untethered lead (of a drop run) on the
/// trajectory and speed figures.
pub fn plot_run_with(
    rec: &RunRecord,
    dir: &Path,
    units: Units,
    untethered: Option<&BodyTrack>,
) -> Result<Vec<PathBuf>, String> {
    if rec.is_space() {
        return write_figures(dir, &space_figures(rec, units));
    }
    write_figures(dir, &run_figures(rec, units, untethered))
}

/// Writes the overlay figures of several runs ([`overlay_figures`]) into
/// `dir`; returns their paths.
pub fn plot_overlay(
    runs: &[LabelledRun<'_>],
    untethered: &[BodyTrack],
    summaries: Option<&[Summary]>,
    dir: &Path,
    units: Units,
) -> Result<Vec<PathBuf>, String> {
    write_figures(dir, &overlay_figures(runs, untethered, summaries, units))
}

/// The figures of a space-tether run ([`SPACE_FIGURES`], in that order).
pub fn space_figures(rec: &RunRecord, units: Units) -> Vec<(String, Figure)> {
    let d = Display(units);
    let lu = d.length_unit();
    let fu = d.force_unit();
    let one = [LabelledRun { label: "", rec }];
    let mut out = vec![
        (
            SPACE_FIGURES[0].into(),
            space_shapes(
                rec,
                d,
                (0, 2),
                "Line and panels in the orbit plane (x along-track, z radial; equal scales)",
            ),
        ),
        (
            SPACE_FIGURES[1].into(),
            space_shapes(
                rec,
                d,
                (0, 1),
                "Line and panels seen from above (x along-track, y cross-track; equal scales)",
            ),
        ),
    ];
    // Contact force and the number of active contacts.
    let force: Vec<(f64, f64)> = rec
        .contacts
        .iter()
        .map(|c| (c.time_s, d.force(c.contact_force_n)))
        .collect();
    let active: Vec<(f64, f64)> = rec
        .contacts
        .iter()
        .map(|c| (c.time_s, c.contacts.len() as f64))
        .collect();
    out.push((
        SPACE_FIGURES[2].into(),
        Figure::Stacked(vec![
            Chart {
                title: "Contact force (sum of the magnitudes)".into(),
                x_label: "time (s)".into(),
                y_label: format!("contact force ({fu})"),
                series: vec![Series::line("", force, 0)],
                y_from_zero: true,
                ..Default::default()
            },
            Chart {
                title: "Active edge contacts".into(),
                x_label: "time (s)".into(),
                y_label: "contacts".into(),
                series: vec![Series::line("", active, 1)],
                y_from_zero: true,
                ..Default::default()
            },
        ]),
    ));
    // Where each contact is along its edge: distance from the edge's first
    // corner, one colour per (quad, edge).
    let quads = rec.quads();
    type EdgeTrack = ((usize, usize), Vec<(f64, f64)>);
    let mut by_edge: Vec<EdgeTrack> = Vec::new();
    for c in &rec.contacts {
        for &(q, e, p) in &c.contacts {
            let Some((_, corners)) = quads.get(q) else {
                continue;
            };
            let Some(a) = corners.get(e) else {
                continue;
            };
            let s = ((p[0] - a[0]).powi(2) + (p[1] - a[1]).powi(2) + (p[2] - a[2]).powi(2)).sqrt();
            match by_edge.iter_mut().find(|(k, _)| *k == (q, e)) {
                Some((_, v)) => v.push((c.time_s, d.length(s))),
                None => by_edge.push(((q, e), vec![(c.time_s, d.length(s))])),
            }
        }
    }
    let series = by_edge
        .into_iter()
        .enumerate()
        .map(|(k, ((q, e), pts))| {
            let name = quads.get(q).map_or("", |x| x.0.as_str());
            Series::line(format!("{name} (quad {q}), edge {e}"), pts, k)
                .with_kind(SeriesKind::Markers)
        })
        .collect::<Vec<_>>();
    let any = !series.is_empty();
    out.push((
        SPACE_FIGURES[3].into(),
        Figure::Single(Chart {
            title: if any {
                "Contact positions along the edges".into()
            } else {
                "Contact positions along the edges (no contact)".into()
            },
            x_label: "time (s)".into(),
            y_label: format!("distance from the edge's first corner ({lu})"),
            series,
            y_from_zero: true,
            legend: any,
            ..Default::default()
        }),
    ));
    out.push((SPACE_FIGURES[4].into(), line_out_figure(&one, d, false)));
    out.push((SPACE_FIGURES[5].into(), tension_ends_figure(&one, d)));
    out
}

/// The line and the panels at about 12 times in one view (`axes`: the two
/// coordinates drawn, 0 = x, 1 = y, 2 = z), absolute positions at equal
/// scale.
fn space_shapes(rec: &RunRecord, d: Display, axes: (usize, usize), title: &str) -> Figure {
    let n = rec.samples();
    let times: Vec<f64> = rec.lead.time_s[..n].to_vec();
    let frames = frame_indices(&times, None, None);
    let names = ["x", "y", "z"];
    let lu = d.length_unit();
    let quads = rec.quads();
    let pr = |p: &[f64; 3]| (d.length(p[axes.0]), d.length(p[axes.1]));
    let mut all: Vec<(f64, f64)> = Vec::new();
    for q in &quads {
        all.extend(q.1.iter().map(pr));
    }
    let mut shapes = Vec::new();
    for &i in &frames {
        let nd = nodes(
            rec.lead.position_m[i],
            &rec.beads[i].1,
            rec.follower.position_m[i],
        );
        let pts: Vec<(f64, f64)> = nd.iter().map(pr).collect();
        all.extend(pts.iter().copied());
        shapes.push((i, pts));
    }
    let span = |v: Vec<f64>| {
        let lo = v
            .iter()
            .copied()
            .filter(|x| x.is_finite())
            .fold(f64::INFINITY, f64::min);
        let hi = v
            .iter()
            .copied()
            .filter(|x| x.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
        let pad = 0.06 * (hi - lo).max(1e-3);
        (lo - pad, hi + pad)
    };
    let xr = span(all.iter().map(|p| p.0).collect());
    let yr = span(all.iter().map(|p| p.1).collect());
    let mut panels = Vec::new();
    for (k, (i, pts)) in shapes.into_iter().enumerate() {
        let mut series = Vec::new();
        for (qi, q) in quads.iter().enumerate() {
            let mut outline: Vec<(f64, f64)> = q.1.iter().map(pr).collect();
            outline.push(outline[0]);
            let label = if qi == 0 { "panels" } else { "" };
            series.push(Series::line(label, outline, 7));
        }
        let lead = vec![pts[0]];
        let follower = vec![*pts.last().expect("two nodes at least")];
        series.push(Series::line("line", pts, 0));
        series.push(Series::line("lead", lead, 6).with_kind(SeriesKind::Square));
        series.push(Series::line("follower", follower, 4).with_kind(SeriesKind::Markers));
        panels.push(Chart {
            title: format!("frame {}: t = {:.2} s", k + 1, times[i]),
            x_label: format!("{} ({lu})", names[axes.0]),
            y_label: format!("{} ({lu})", names[axes.1]),
            series,
            x_range: Some(xr),
            y_range: Some(yr),
            equal_aspect: true,
            legend: k == 0,
            ..Default::default()
        });
    }
    Figure::Panels {
        title: title.into(),
        panels,
        cols: 4,
    }
}
