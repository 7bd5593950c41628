//! Figures: PNG line charts drawn with plotters and an embedded font
//! ([`font`]), generic chart types ([`figures`]), a run read back from its
//! MCAP file ([`mcap_read`]), the figure sets of one run or of several runs
//! overlaid ([`runs`], `tether plot`), the untethered lead of a run
//! ([`untethered`]), and the figures of `tether envelope` and
//! `tether converge`.
//!
//! Figures use the scenario's units (US customary for a `units = "us"`
//! scenario: ft, ft/s, lbf), as the thesis' figures do.

pub mod contour;
pub mod figures;
pub mod font;
pub mod mcap_read;
pub mod runs;
pub mod untethered;

use std::path::{Path, PathBuf};

pub use figures::{write_chart, write_panels, write_stacked, Chart, HLine, Series, SeriesKind};
pub use mcap_read::{read_run, RunRecord};
pub use runs::{
    frame_indices, overlay_figures, plot_overlay, plot_run, plot_run_with, run_figures,
    space_figures, write_figures, Figure, LabelledRun, OVERLAY_FIGURES, RUN_FIGURES, SPACE_FIGURES,
};
pub use untethered::untethered_lead;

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
    /// The deployment method of the curve's runs (`--deployment`), if the
    /// sweep had one.
    pub deployment: Option<String>,
    /// The second parameter's value of the curve (one curve per value of a
    /// grid sweep's second parameter), scenario units.
    pub value2: Option<f64>,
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

/// Writes a contour figure `contour_<metric>.png` ([`figure_name`]) for
/// each of [`HEADLINE_METRICS`] (and the transient line load when the
/// curves have it) of a grid sweep over `param` (x) and `param2` (y): the
/// curves are the rows of the grid (one per value of `param2`, in
/// [`EnvelopeCurve::value2`]); curves of different deployment methods are
/// side-by-side panels on one colour scale. The allowable of `limits` is a
/// thick red iso-line.
pub fn grid_figures(
    dir: &Path,
    param: &SweepParam,
    param2: &SweepParam,
    units: Units,
    curves: &[EnvelopeCurve],
    limits: Option<&Limits>,
    title_note: &str,
) -> Result<Vec<PathBuf>, String> {
    let d = Display(units);
    let mut groups: Vec<(Option<String>, Vec<&EnvelopeCurve>)> = Vec::new();
    for c in curves {
        match groups.iter_mut().find(|(m, _)| *m == c.deployment) {
            Some((_, v)) => v.push(c),
            None => groups.push((c.deployment.clone(), vec![c])),
        }
    }
    let with_transient = curves
        .iter()
        .any(|c| c.transient.iter().any(|t| t.is_some()));
    let names = HEADLINE_METRICS
        .iter()
        .copied()
        .chain(with_transient.then_some(TRANSIENT_COLUMN));
    let mut out = Vec::new();
    for name in names {
        let (title, z_label, conv, limit) = metric_axis(name, d, limits);
        let panels: Vec<contour::Contour> = groups
            .iter()
            .map(|(method, cs)| contour::Contour {
                title: method.clone().unwrap_or_default(),
                x_label: param.label(units),
                y_label: param2.label(units),
                xs: cs
                    .first()
                    .map(|c| c.rows.iter().map(|r| r.value).collect())
                    .unwrap_or_default(),
                ys: cs.iter().map(|c| c.value2.unwrap_or(f64::NAN)).collect(),
                z: cs
                    .iter()
                    .map(|c| {
                        c.rows
                            .iter()
                            .enumerate()
                            .map(|(i, r)| {
                                let v = if name == TRANSIENT_COLUMN {
                                    c.transient.get(i).copied().flatten()
                                } else {
                                    r.result.as_ref().ok().and_then(|s| metric(s, name))
                                };
                                v.map_or(f64::NAN, &conv)
                            })
                            .collect()
                    })
                    .collect(),
            })
            .collect();
        let title = if title_note.is_empty() {
            title
        } else {
            format!("{title} {title_note}")
        };
        let path = dir.join(format!("contour_{}.png", figure_name(name, d)));
        contour::write_contours(&path, &title, &z_label, &panels, limit.map(&conv))?;
        out.push(path);
    }
    Ok(out)
}

/// An `envelope.csv` read back: the parameter and one curve per design
/// value, deployment method and value of a grid's second parameter (one
/// curve for a plain one-parameter sweep).
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeTable {
    /// The parameter (the first parameter column's name).
    pub param: SweepParam,
    /// The second parameter of a grid sweep (the column after the first).
    pub param2: Option<SweepParam>,
    /// The unit system of the parameter column (the `units` column; `None`
    /// for a file written before it existed).
    pub units: Option<Units>,
    /// The curves, in file order.
    pub curves: Vec<EnvelopeCurve>,
}

/// Reads an `envelope.csv` written by `tether envelope`: the one-parameter
/// format (`index`, optional `design_value`, the parameter, `units`, the
/// metrics, `error`), with a `deployment` column after `design_value` and a
/// second parameter column after the first when the sweep had them
/// ([`tether_app::sweep::EnvelopeLayout`]). The parameter columns are the
/// ones between the key columns and `units` (a file without `units`,
/// written before it existed, has one).
pub fn read_envelope_csv(path: &Path) -> Result<EnvelopeTable, String> {
    let shown = path.display().to_string();
    let bytes = tether_app::input::read_capped(path, tether_app::input::TEXT_LIMIT_BYTES)
        .map_err(|e| format!("cannot read {shown}: {e}"))?;
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    let h = r.headers().map_err(|e| format!("{shown}: {e}"))?.clone();
    let col = |name: &str| h.iter().position(|c| c == name);
    let design = col("design_value");
    let deployment = col(tether_app::sweep::DEPLOYMENT_COLUMN);
    let units_col = col(tether_app::sweep::UNITS_COLUMN);
    let p_col = 1 + usize::from(design.is_some()) + usize::from(deployment.is_some());
    let p2_col = units_col.filter(|&u| u == p_col + 2).map(|_| p_col + 1);
    if units_col.is_some_and(|u| u != p_col + 1 && u != p_col + 2) {
        return Err(format!(
            "{shown}: not an envelope.csv (expected one or two parameter columns before `units`)"
        ));
    }
    let parse_param = |i: usize| -> Result<SweepParam, String> {
        h.get(i)
            .ok_or_else(|| format!("{shown}: not an envelope.csv (too few columns)"))?
            .parse()
            .map_err(|e| format!("{shown}: {e}"))
    };
    let param = parse_param(p_col)?;
    let param2 = p2_col.map(parse_param).transpose()?;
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
    let mut units: Option<Units> = None;
    let error = col("error").expect("checked");
    type Key = (Option<f64>, Option<String>, Option<f64>);
    let mut curves: Vec<(Key, EnvelopeCurve)> = Vec::new();
    for (line, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| format!("{shown}: {e}"))?;
        let num = |i: usize| rec.get(i).and_then(|v| v.parse::<f64>().ok());
        let dv = design.and_then(num);
        let method = deployment
            .and_then(|i| rec.get(i))
            .filter(|m| !m.is_empty())
            .map(str::to_string);
        if let Some(m) = &method {
            m.parse::<tether_app::converge::Method>()
                .map_err(|e| format!("{shown}: row {}: {e}", line + 1))?;
        }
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
        let value2 = match p2_col {
            Some(c) => Some(num(c).ok_or_else(|| {
                format!("{shown}: a row without a value of the second parameter")
            })?),
            None => None,
        };
        let err = rec.get(error).unwrap_or("");
        let result = if err.is_empty() {
            let v: Vec<Option<f64>> = metric_cols.iter().map(|c| c.and_then(num)).collect();
            Ok(tether_app::sweep::summary_from_metrics(&v))
        } else {
            Err(err.to_string())
        };
        let key: Key = (dv, method.clone(), value2);
        if curves.last().is_none_or(|(k, _)| *k != key) {
            let mut label: Vec<String> = Vec::new();
            if let Some(d) = dv {
                label.push(format!("design {param} = {d}"));
            }
            if let Some(m) = &method {
                label.push(m.clone());
            }
            if let (Some(p2), Some(v2)) = (&param2, value2) {
                label.push(format!("{p2} = {v2}"));
            }
            curves.push((
                key,
                EnvelopeCurve {
                    label: label.join(", "),
                    rows: Vec::new(),
                    transient: Vec::new(),
                    deployment: method,
                    value2,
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
        param2,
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
