//! Figures: PNG line charts drawn with plotters and an embedded font
//! ([`font`]), generic chart types ([`figures`]), a run read back from its
//! MCAP file ([`mcap_read`]), and the figure sets of `tether plot`,
//! `tether envelope` and `tether converge`.
//!
//! Figures use the scenario's units (US customary for a `units = "us"`
//! scenario: ft, ft/s, lbf), as the thesis' figures do.

pub mod figures;
pub mod font;
pub mod mcap_read;

use std::path::{Path, PathBuf};

pub use figures::{write_chart, write_panels, write_stacked, Chart, HLine, Series, SeriesKind};
pub use mcap_read::{read_run, RunRecord};

use tether_core::units::{FOOT_M, POUND_FORCE_N};

use tether_app::converge::ConvergeStudy;
use tether_app::optimize::Limits;
use tether_app::scenario::Units;
use tether_app::sweep::{metric, SweepParam, SweepRow, TRANSIENT_COLUMN};

/// Conversions from SI to the display units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Display(pub Units);

impl Display {
    /// Whether the display is in US customary units.
    pub fn us(self) -> bool {
        self.0 == Units::Us
    }
    /// A length in display units.
    pub fn length(self, m: f64) -> f64 {
        if self.us() {
            m / FOOT_M
        } else {
            m
        }
    }
    /// A force in display units.
    pub fn force(self, n: f64) -> f64 {
        if self.us() {
            n / POUND_FORCE_N
        } else {
            n
        }
    }
    /// Length unit symbol.
    pub fn length_unit(self) -> &'static str {
        if self.us() {
            "ft"
        } else {
            "m"
        }
    }
    /// Speed unit symbol.
    pub fn speed_unit(self) -> &'static str {
        if self.us() {
            "ft/s"
        } else {
            "m/s"
        }
    }
    /// Force unit symbol.
    pub fn force_unit(self) -> &'static str {
        if self.us() {
            "lbf"
        } else {
            "N"
        }
    }
}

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

/// Writes the figures of a run into `dir`; returns their paths. A space
/// run ([`RunRecord::is_space`]) gets [`SPACE_FIGURES`], a drop
/// [`RUN_FIGURES`].
pub fn plot_run(rec: &RunRecord, dir: &Path, units: Units) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    if rec.is_space() {
        return plot_space_run(rec, dir, units);
    }
    let d = Display(units);
    let n = rec.samples();
    let (lu, su, fu) = (d.length_unit(), d.speed_unit(), d.force_unit());
    let times: Vec<f64> = rec.lead.time_s[..n].to_vec();
    let mut written = Vec::new();
    let mut put = |name: &str, r: Result<(), String>| -> Result<(), String> {
        r?;
        written.push(dir.join(name));
        Ok(())
    };

    // Tether shape sequence, relative to the lead.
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
    let cols = 4;
    let rows = panels.len().div_ceil(cols).max(1);
    put(
        RUN_FIGURES[0],
        write_panels(
            &dir.join(RUN_FIGURES[0]),
            "Tether shape sequence (lead at the origin, equal scales; diamond: maximum tension)",
            &panels,
            rows,
            cols,
        ),
    )?;

    // Altitude against range.
    let track = |b: &mcap_read::BodyTrack| -> Vec<(f64, f64)> {
        let p0 = rec.lead.position_m[0];
        b.position_m[..n]
            .iter()
            .map(|p| {
                (
                    d.length(((p[0] - p0[0]).powi(2) + (p[1] - p0[1]).powi(2)).sqrt()),
                    d.length(p[2]),
                )
            })
            .collect()
    };
    put(
        RUN_FIGURES[1],
        write_chart(
            &dir.join(RUN_FIGURES[1]),
            &Chart {
                title: "Altitude against range".into(),
                x_label: format!("range ({lu})"),
                y_label: format!("altitude ({lu})"),
                series: vec![
                    Series::line("lead", track(&rec.lead), 0),
                    Series::line("follower", track(&rec.follower), 1).with_kind(SeriesKind::Dashed),
                ],
                y_from_zero: true,
                legend: true,
                ..Default::default()
            },
        ),
    )?;

    // Line out and line-out rate.
    let lo: Vec<(f64, f64)> = rec.reel[..n].iter().map(|r| (r.0, d.length(r.1))).collect();
    let rate: Vec<(f64, f64)> = rec.reel[..n].iter().map(|r| (r.0, d.length(r.2))).collect();
    put(
        RUN_FIGURES[2],
        write_stacked(
            &dir.join(RUN_FIGURES[2]),
            &[
                Chart {
                    title: "Line out".into(),
                    x_label: "time (s)".into(),
                    y_label: format!("line out ({lu})"),
                    series: vec![Series::line("", lo, 0)],
                    y_from_zero: true,
                    ..Default::default()
                },
                Chart {
                    title: "Line-out rate".into(),
                    x_label: "time (s)".into(),
                    y_label: format!("line-out rate ({su})"),
                    series: vec![Series::line("", rate, 1)],
                    y_from_zero: true,
                    ..Default::default()
                },
            ],
        ),
    )?;

    // Speeds.
    let speed = |b: &mcap_read::BodyTrack| -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| (b.time_s[i], d.length(b.speed_m_s[i])))
            .collect()
    };
    put(
        RUN_FIGURES[3],
        write_chart(
            &dir.join(RUN_FIGURES[3]),
            &Chart {
                title: "Speed of the lead and the follower".into(),
                x_label: "time (s)".into(),
                y_label: format!("speed ({su})"),
                series: vec![
                    Series::line("lead", speed(&rec.lead), 0),
                    Series::line("follower", speed(&rec.follower), 1),
                ],
                y_from_zero: true,
                legend: true,
                ..Default::default()
            },
        ),
    )?;

    // Tension at both ends.
    let ends = |f: fn(&mcap_read::TensionSample) -> f64| -> Vec<(f64, f64)> {
        rec.tension[..n]
            .iter()
            .map(|t| (t.time_s, d.force(f(t))))
            .collect()
    };
    put(
        RUN_FIGURES[4],
        write_chart(
            &dir.join(RUN_FIGURES[4]),
            &Chart {
                title: "Tension at both ends of the line".into(),
                x_label: "time (s)".into(),
                y_label: format!("tension ({fu})"),
                series: vec![
                    Series::line("element at the lead", ends(|t| t.lead_end_n), 0),
                    Series::line("element at the follower", ends(|t| t.follower_end_n), 1),
                ],
                y_from_zero: true,
                legend: true,
                ..Default::default()
            },
        ),
    )?;
    Ok(written)
}

/// The line and the panels at about 12 times in one view (`axes`: the two
/// coordinates drawn, 0 = x, 1 = y, 2 = z), absolute positions at equal
/// scale.
fn space_shapes(
    rec: &RunRecord,
    d: Display,
    axes: (usize, usize),
    title: &str,
    path: &Path,
) -> Result<(), String> {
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
    let cols = 4;
    let rows = panels.len().div_ceil(cols).max(1);
    write_panels(path, title, &panels, rows, cols)
}

/// The figures of a space-tether run ([`SPACE_FIGURES`]).
fn plot_space_run(rec: &RunRecord, dir: &Path, units: Units) -> Result<Vec<PathBuf>, String> {
    let d = Display(units);
    let n = rec.samples();
    let (lu, su, fu) = (d.length_unit(), d.speed_unit(), d.force_unit());
    let mut written = Vec::new();
    let mut put = |name: &str, r: Result<(), String>| -> Result<(), String> {
        r?;
        written.push(dir.join(name));
        Ok(())
    };
    put(
        SPACE_FIGURES[0],
        space_shapes(
            rec,
            d,
            (0, 2),
            "Line and panels in the orbit plane (x along-track, z radial; equal scales)",
            &dir.join(SPACE_FIGURES[0]),
        ),
    )?;
    put(
        SPACE_FIGURES[1],
        space_shapes(
            rec,
            d,
            (0, 1),
            "Line and panels seen from above (x along-track, y cross-track; equal scales)",
            &dir.join(SPACE_FIGURES[1]),
        ),
    )?;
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
    put(
        SPACE_FIGURES[2],
        write_stacked(
            &dir.join(SPACE_FIGURES[2]),
            &[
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
            ],
        ),
    )?;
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
            let a = corners[e % 4];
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
    put(
        SPACE_FIGURES[3],
        write_chart(
            &dir.join(SPACE_FIGURES[3]),
            &Chart {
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
            },
        ),
    )?;
    let lo: Vec<(f64, f64)> = rec.reel[..n].iter().map(|r| (r.0, d.length(r.1))).collect();
    let rate: Vec<(f64, f64)> = rec.reel[..n].iter().map(|r| (r.0, d.length(r.2))).collect();
    put(
        SPACE_FIGURES[4],
        write_stacked(
            &dir.join(SPACE_FIGURES[4]),
            &[
                Chart {
                    title: "Line out".into(),
                    x_label: "time (s)".into(),
                    y_label: format!("line out ({lu})"),
                    series: vec![Series::line("", lo, 0)],
                    y_from_zero: true,
                    ..Default::default()
                },
                Chart {
                    title: "Line-out rate".into(),
                    x_label: "time (s)".into(),
                    y_label: format!("line-out rate ({su})"),
                    series: vec![Series::line("", rate, 1)],
                    ..Default::default()
                },
            ],
        ),
    )?;
    let ends = |f: fn(&mcap_read::TensionSample) -> f64| -> Vec<(f64, f64)> {
        rec.tension[..n]
            .iter()
            .map(|t| (t.time_s, d.force(f(t))))
            .collect()
    };
    put(
        SPACE_FIGURES[5],
        write_chart(
            &dir.join(SPACE_FIGURES[5]),
            &Chart {
                title: "Tension at both ends of the line".into(),
                x_label: "time (s)".into(),
                y_label: format!("tension ({fu})"),
                series: vec![
                    Series::line("element at the lead", ends(|t| t.lead_end_n), 0),
                    Series::line("element at the follower", ends(|t| t.follower_end_n), 1),
                ],
                y_from_zero: true,
                legend: true,
                ..Default::default()
            },
        ),
    )?;
    Ok(written)
}

/// The metrics `tether envelope` draws, one figure each.
pub const HEADLINE_METRICS: [&str; 5] = [
    "max_tension_n",
    "max_follower_accel_g",
    "time_to_steady_state_s",
    "lead_range_m",
    "line_fully_out_time_s",
];

/// Title, axis label, SI-to-display conversion and limit (SI).
type MetricAxis = (String, String, Box<dyn Fn(f64) -> f64>, Option<f64>);

/// Title, axis label, SI-to-display conversion and limit (SI) of a
/// headline metric.
fn metric_axis(name: &str, d: Display, limits: Option<&Limits>) -> MetricAxis {
    match name {
        "max_tension_n" => (
            "Maximum line load".into(),
            format!("maximum tension ({})", d.force_unit()),
            Box::new(move |x| d.force(x)),
            limits.map(|l| l.max_tension_n),
        ),
        "max_follower_accel_g" => (
            "Maximum acceleration of the follower".into(),
            "maximum follower acceleration (g)".into(),
            Box::new(|x| x),
            limits.map(|l| l.max_accel_g),
        ),
        "time_to_steady_state_s" => (
            "Time to reach steady state".into(),
            "time to steady state (s)".into(),
            Box::new(|x| x),
            limits.map(|l| l.max_tss_s),
        ),
        TRANSIENT_COLUMN => (
            "Transient line load (the larger of the deployment and snatch loads)".into(),
            format!("transient load ({})", d.force_unit()),
            Box::new(move |x| d.force(x)),
            limits.map(|l| l.max_tension_n),
        ),
        "lead_range_m" => (
            "Range of the lead".into(),
            format!("lead range ({})", d.length_unit()),
            Box::new(move |x| d.length(x)),
            None,
        ),
        "line_fully_out_time_s" => (
            "Time the line is fully out".into(),
            "full-out time (s)".into(),
            Box::new(|x| x),
            None,
        ),
        other => (other.to_string(), other.to_string(), Box::new(|x| x), None),
    }
}

/// The file stem of a metric's envelope figure: the metric's name with its
/// SI unit suffix replaced by the unit the figure is drawn in
/// (`max_tension_lbf` for a US figure of `max_tension_n`; SI names are the
/// metrics' own).
pub fn figure_name(metric: &str, d: Display) -> String {
    if !d.us() {
        return metric.to_string();
    }
    for (si, us) in [("_n", "_lbf"), ("_m", "_ft"), ("_m_s", "_ft_s")] {
        if let Some(stem) = metric.strip_suffix(si) {
            if !stem.ends_with("_m") {
                return format!("{stem}{us}");
            }
        }
    }
    metric.to_string()
}

/// One curve of an envelope figure: a label and the sweep's rows.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeCurve {
    /// Legend text (empty for a single sweep).
    pub label: String,
    /// The rows (failed rows and missing metrics leave gaps).
    pub rows: Vec<SweepRow>,
    /// The transient line load of each row, N (empty: no such figure).
    pub transient: Vec<Option<f64>>,
}

/// Writes `<metric>.png` for each of [`HEADLINE_METRICS`] (and
/// `transient_max_tension_n.png` when the curves have it) against the
/// parameter, named after the axis units ([`figure_name`]:
/// `max_tension_lbf.png` in US units), one curve per entry of `curves`, the limit as a dashed line
/// when `limits` is given. `title_note` is added to each title.
pub fn envelope_figures(
    dir: &Path,
    param: &SweepParam,
    units: Units,
    curves: &[EnvelopeCurve],
    limits: Option<&Limits>,
    title_note: &str,
) -> Result<Vec<PathBuf>, String> {
    let d = Display(units);
    let mut out = Vec::new();
    let with_transient = curves
        .iter()
        .any(|c| c.transient.iter().any(|t| t.is_some()));
    let names = HEADLINE_METRICS
        .iter()
        .copied()
        .chain(with_transient.then_some(TRANSIENT_COLUMN));
    for name in names {
        let (title, y_label, conv, limit) = metric_axis(name, d, limits);
        let mut series: Vec<Series> = Vec::new();
        for (k, c) in curves.iter().enumerate() {
            let pts: Vec<(f64, f64)> = c
                .rows
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    let v = if name == TRANSIENT_COLUMN {
                        c.transient.get(i).copied().flatten()
                    } else {
                        r.result.as_ref().ok().and_then(|s| metric(s, name))
                    };
                    (r.value, v.map_or(f64::NAN, &conv))
                })
                .collect();
            // A point without a value (the metric did not occur, or the run
            // failed) is a cross on the zero line, not a silent gap.
            let missing: Vec<(f64, f64)> = pts
                .iter()
                .filter(|p| !p.1.is_finite())
                .map(|p| (p.0, 0.0))
                .collect();
            series.push(Series::line(c.label.clone(), pts, k).with_kind(SeriesKind::LineMarkers));
            if !missing.is_empty() {
                let label = if curves.len() > 1 {
                    format!("{}: no value", c.label)
                } else {
                    "no value (did not occur or run failed)".to_string()
                };
                series.push(Series::line(label, missing, k).with_kind(SeriesKind::Cross));
            }
        }
        let any_missing = series.iter().any(|s| s.kind == SeriesKind::Cross);
        let hlines = limit
            .map(|l| {
                vec![HLine {
                    label: "maximum allowable".into(),
                    y: conv(l),
                }]
            })
            .unwrap_or_default();
        let chart = Chart {
            title: if title_note.is_empty() {
                title
            } else {
                format!("{title} {title_note}")
            },
            x_label: param.label(units),
            y_label,
            series,
            hlines,
            y_from_zero: true,
            legend: curves.len() > 1 || limit.is_some() || any_missing,
            ..Default::default()
        };
        let path = dir.join(format!("{}.png", figure_name(name, d)));
        write_chart(&path, &chart)?;
        out.push(path);
    }
    Ok(out)
}

/// An `envelope.csv` read back: the parameter and one curve per design
/// value (one curve without `design_value`).
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeTable {
    /// The parameter (the third or second column's name).
    pub param: SweepParam,
    /// The unit system of the parameter column (the `units` column; `None`
    /// for a file written before it existed).
    pub units: Option<Units>,
    /// The curves, in file order.
    pub curves: Vec<EnvelopeCurve>,
}

/// Reads an `envelope.csv` written by `tether envelope`.
pub fn read_envelope_csv(path: &Path) -> Result<EnvelopeTable, String> {
    let shown = path.display().to_string();
    let bytes = tether_app::input::read_capped(path, tether_app::input::TEXT_LIMIT_BYTES)
        .map_err(|e| format!("cannot read {shown}: {e}"))?;
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    let h = r.headers().map_err(|e| format!("{shown}: {e}"))?.clone();
    let col = |name: &str| h.iter().position(|c| c == name);
    let design = col("design_value");
    let p_col = if design.is_some() { 2 } else { 1 };
    let param: SweepParam = h
        .get(p_col)
        .ok_or_else(|| format!("{shown}: not an envelope.csv (too few columns)"))?
        .parse()
        .map_err(|e| format!("{shown}: {e}"))?;
    let metric_cols: Vec<Option<usize>> = tether_app::sweep::METRIC_COLUMNS
        .iter()
        .map(|m| col(m))
        .collect();
    // Files written before the space-tether or the snatch-transient metrics
    // existed lack only those columns (read as absent).
    let missing = tether_app::sweep::METRIC_COLUMNS
        .iter()
        .zip(&metric_cols)
        .any(|(m, c)| {
            c.is_none()
                && !tether_app::sweep::SPACE_METRIC_COLUMNS.contains(m)
                && !tether_app::sweep::SNATCH_METRIC_COLUMNS.contains(m)
        });
    if missing || col("error").is_none() {
        return Err(format!(
            "{shown}: not an envelope.csv (metric columns missing)"
        ));
    }
    let transient = col(TRANSIENT_COLUMN);
    let units_col = col(tether_app::sweep::UNITS_COLUMN);
    let mut units: Option<Units> = None;
    let error = col("error").expect("checked");
    let mut curves: Vec<(Option<f64>, EnvelopeCurve)> = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| format!("{shown}: {e}"))?;
        let num = |i: usize| rec.get(i).and_then(|v| v.parse::<f64>().ok());
        let dv = design.and_then(num);
        if let Some(u) = units_col.and_then(|i| rec.get(i)) {
            let u = Units::parse(u)
                .ok_or_else(|| format!("{shown}: units {u:?} (expected \"si\" or \"us\")"))?;
            if units.is_some_and(|v| v != u) {
                return Err(format!("{shown}: rows in both unit systems"));
            }
            units = Some(u);
        }
        let value =
            num(p_col).ok_or_else(|| format!("{shown}: a row without a parameter value"))?;
        let err = rec.get(error).unwrap_or("");
        let result = if err.is_empty() {
            let v: Vec<Option<f64>> = metric_cols.iter().map(|c| c.and_then(num)).collect();
            Ok(tether_app::sweep::summary_from_metrics(&v))
        } else {
            Err(err.to_string())
        };
        if curves.last().is_none_or(|(d, _)| *d != dv) {
            curves.push((
                dv,
                EnvelopeCurve {
                    label: dv
                        .map(|d| format!("design {param} = {d}"))
                        .unwrap_or_default(),
                    rows: Vec::new(),
                    transient: Vec::new(),
                },
            ));
        }
        let c = &mut curves.last_mut().expect("pushed").1;
        c.rows.push(SweepRow {
            index: c.rows.len(),
            value,
            result,
        });
        c.transient.push(transient.and_then(num));
    }
    Ok(EnvelopeTable {
        param,
        units,
        curves: curves.into_iter().map(|(_, c)| c).collect(),
    })
}

/// The file names `tether converge` writes besides `converge.csv` (plus
/// `step_density_<method>.png` for each method).
pub const CONVERGE_FIGURES: [&str; 3] = [
    "converge_position_error.png",
    "converge_max_load.png",
    "converge_steps.png",
];

/// Writes the convergence figures (thesis figs. 4–8) into `dir`.
pub fn converge_figures(
    dir: &Path,
    study: &ConvergeStudy,
    units: Units,
) -> Result<Vec<PathBuf>, String> {
    let d = Display(units);
    let mut out = Vec::new();
    let methods = &study.options.methods;
    let per_method =
        |f: &dyn Fn(&tether_app::converge::ConvergeRow) -> Option<f64>| -> Vec<Series> {
            methods
                .iter()
                .enumerate()
                .map(|(k, m)| {
                    let pts = study
                        .runs
                        .iter()
                        .filter(|r| r.row.deployment == m.name())
                        .map(|r| (r.row.beads as f64, f(&r.row).unwrap_or(f64::NAN)))
                        .collect();
                    Series::line(m.name(), pts, k).with_kind(SeriesKind::LineMarkers)
                })
                .collect()
        };
    let charts = [
        Chart {
            title: "Maximum position error of the follower (against the finest run)".into(),
            x_label: "number of beads".into(),
            y_label: format!("maximum position error ({})", d.length_unit()),
            series: per_method(&|r| r.max_follower_position_error_m.map(|x| d.length(x))),
            y_from_zero: true,
            legend: true,
            ..Default::default()
        },
        Chart {
            title: "Maximum line load".into(),
            x_label: "number of beads".into(),
            y_label: format!("maximum tension ({})", d.force_unit()),
            series: per_method(&|r| r.max_tension_n.map(|x| d.force(x))),
            legend: true,
            ..Default::default()
        },
        Chart {
            title: "Total number of time steps".into(),
            x_label: "number of beads".into(),
            y_label: "steps (accepted + rejected)".into(),
            series: per_method(&|r| Some((r.steps_accepted? + r.steps_rejected?) as f64)),
            y_from_zero: true,
            legend: true,
            ..Default::default()
        },
    ];
    for (name, c) in CONVERGE_FIGURES.iter().zip(&charts) {
        let p = dir.join(name);
        write_chart(&p, c)?;
        out.push(p);
    }
    let bin = study.options.bin_s;
    for m in methods {
        let series = study
            .runs
            .iter()
            .filter(|r| r.row.deployment == m.name() && r.row.error.is_none())
            .enumerate()
            .map(|(k, r)| {
                // A step curve: each bin's count held over the bin.
                let mut pts = Vec::new();
                for (b, &c) in r.step_bins.iter().enumerate() {
                    let y = if c > 0 { c as f64 } else { f64::NAN };
                    pts.push((b as f64 * bin, y));
                    pts.push(((b + 1) as f64 * bin, y));
                }
                Series::line(format!("{} beads", r.row.beads), pts, k)
            })
            .collect();
        let p = dir.join(format!("step_density_{}.png", m.name()));
        write_chart(
            &p,
            &Chart {
                title: format!("Number of steps against time, {} method", m.name()),
                x_label: "time (s)".into(),
                y_label: format!("accepted steps per {bin} s"),
                series,
                log_y: true,
                legend: true,
                ..Default::default()
            },
        )?;
        out.push(p);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames() {
        let times: Vec<f64> = (0..=450).map(|k| k as f64 * 0.1).collect();
        let f = frame_indices(&times, Some(5.5), Some(5.7));
        assert_eq!(f.len(), 12, "{f:?}");
        assert!(f.contains(&57));
        assert_eq!(*f.last().unwrap(), 450);
        let g = frame_indices(&times, None, None);
        assert_eq!(g.len(), 12);
        assert_eq!(g[0], 0);
        assert!(frame_indices(&[], None, None).is_empty());
        assert_eq!(frame_indices(&[0.0], None, None), vec![0]);
    }
}
