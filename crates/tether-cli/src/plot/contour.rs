//! Contour figures of a grid sweep: each grid cell filled with the colour
//! of its value (a sequential colour scale shared by the panels of one
//! figure, with its colour bar), iso-lines at rounded levels through the
//! grid (marching squares on the grid nodes, linear along the cell edges),
//! the grid points marked, and a missing value (a run that failed or a
//! metric that did not occur) a grey cell with a cross.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::figures::{render, tick};

/// One panel: values `z[j][i]` at (`xs[i]`, `ys[j]`); NaN for a missing
/// value.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Contour {
    /// Title of the panel.
    pub title: String,
    /// x-axis label (the sweep's first parameter).
    pub x_label: String,
    /// y-axis label (the second parameter).
    pub y_label: String,
    /// The first parameter's values.
    pub xs: Vec<f64>,
    /// The second parameter's values.
    pub ys: Vec<f64>,
    /// The values, one row per `ys` entry.
    pub z: Vec<Vec<f64>>,
}

/// The viridis colour scale at a few of its published anchor colours,
/// interpolated linearly (0 = dark blue, 1 = yellow).
pub fn scale_color(t: f64) -> RGBColor {
    const A: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (A.len() - 1) as f64;
    let i = (x.floor() as usize).min(A.len() - 2);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    RGBColor(
        mix(A[i].0, A[i + 1].0),
        mix(A[i].1, A[i + 1].1),
        mix(A[i].2, A[i + 1].2),
    )
}

/// Rounded iso-levels strictly inside (lo, hi): a step of 1, 2 or 5 × 10ⁿ
/// giving about `want` levels.
pub fn levels(lo: f64, hi: f64, want: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || want == 0 {
        return Vec::new();
    }
    let raw = (hi - lo) / (want as f64 + 1.0);
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let mut out = Vec::new();
    let mut v = (lo / step).floor() * step;
    while v < hi {
        if v > lo {
            out.push(v);
        }
        v += step;
        if out.len() > 4 * want + 4 {
            break;
        }
    }
    out
}

/// The segments where the bilinear-by-edges field crosses `level` in the
/// cell of corners `(x0, y0)`–`(x1, y1)` with values `z00` (x0, y0), `z10`,
/// `z01`, `z11` (marching squares; a saddle is split by the cell's mean).
#[allow(clippy::too_many_arguments)]
pub fn cell_segments(
    (x0, y0, x1, y1): (f64, f64, f64, f64),
    z00: f64,
    z10: f64,
    z01: f64,
    z11: f64,
    level: f64,
) -> Vec<((f64, f64), (f64, f64))> {
    // Corners counter-clockwise from (x0, y0); edges between them.
    let c = [(x0, y0, z00), (x1, y0, z10), (x1, y1, z11), (x0, y1, z01)];
    if c.iter().any(|p| !p.2.is_finite()) {
        return Vec::new();
    }
    let mut pts = Vec::new();
    for e in 0..4 {
        let (a, b) = (c[e], c[(e + 1) % 4]);
        let (sa, sb) = (a.2 >= level, b.2 >= level);
        if sa != sb {
            let t = (level - a.2) / (b.2 - a.2);
            pts.push((e, (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))));
        }
    }
    match pts.len() {
        2 => vec![(pts[0].1, pts[1].1)],
        4 => {
            // Saddle: the corners above the level are joined through the
            // middle when the mean is above it.
            let mean = (z00 + z10 + z01 + z11) / 4.0;
            let first_above = c[0].2 >= level;
            if (mean >= level) == first_above {
                vec![(pts[0].1, pts[3].1), (pts[1].1, pts[2].1)]
            } else {
                vec![(pts[0].1, pts[1].1), (pts[2].1, pts[3].1)]
            }
        }
        _ => Vec::new(),
    }
}

/// The cell edges of sorted grid values: midpoints between neighbours, the
/// ends half a spacing out (± 5 % of the value, or ± 0.5, for one value).
fn edges(v: &[f64]) -> Vec<f64> {
    match v.len() {
        0 => vec![0.0, 1.0],
        1 => {
            let d = if v[0] == 0.0 { 0.5 } else { 0.05 * v[0].abs() };
            vec![v[0] - d, v[0] + d]
        }
        n => {
            let mut e = vec![v[0] - (v[1] - v[0]) / 2.0];
            e.extend(v.windows(2).map(|w| (w[0] + w[1]) / 2.0));
            e.push(v[n - 1] + (v[n - 1] - v[n - 2]) / 2.0);
            e
        }
    }
}

/// The order that sorts `v` ascending.
fn order(v: &[f64]) -> Vec<usize> {
    let mut o: Vec<usize> = (0..v.len()).collect();
    o.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    o
}

/// The range of the finite values of the panels (`None`: none).
pub fn value_range(panels: &[Contour]) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in panels.iter().flat_map(|p| p.z.iter().flatten()) {
        if v.is_finite() {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    lo.is_finite().then_some((lo, hi))
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Contour,
    (lo, hi): (f64, f64),
    lv: &[f64],
    limit: Option<f64>,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (ox, oy) = (order(&p.xs), order(&p.ys));
    let xs: Vec<f64> = ox.iter().map(|&i| p.xs[i]).collect();
    let ys: Vec<f64> = oy.iter().map(|&j| p.ys[j]).collect();
    let z = |i: usize, j: usize| -> f64 {
        p.z.get(oy[j])
            .and_then(|r| r.get(ox[i]))
            .copied()
            .unwrap_or(f64::NAN)
    };
    let (ex, ey) = (edges(&xs), edges(&ys));
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(ex[0]..ex[ex.len() - 1], ey[0]..ey[ey.len() - 1])
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 14))
        .disable_mesh()
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(err)?;
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let mut cells = Vec::new();
    let mut crosses = Vec::new();
    for j in 0..ys.len() {
        for i in 0..xs.len() {
            let v = z(i, j);
            let col = if v.is_finite() {
                scale_color((v - lo) / span)
            } else {
                crosses.push((xs[i], ys[j]));
                RGBColor(215, 215, 215)
            };
            cells.push(Rectangle::new(
                [(ex[i], ey[j]), (ex[i + 1], ey[j + 1])],
                col.filled(),
            ));
        }
    }
    chart.draw_series(cells).map_err(err)?;
    let limit_level = limit.filter(|l| *l > lo && *l < hi);
    for (&level, is_limit) in lv
        .iter()
        .map(|l| (l, false))
        .chain(limit_level.iter().map(|l| (l, true)))
    {
        let mut segs = Vec::new();
        for j in 0..ys.len().saturating_sub(1) {
            for i in 0..xs.len().saturating_sub(1) {
                segs.extend(cell_segments(
                    (xs[i], ys[j], xs[i + 1], ys[j + 1]),
                    z(i, j),
                    z(i + 1, j),
                    z(i, j + 1),
                    z(i + 1, j + 1),
                    level,
                ));
            }
        }
        // The level written once, at its longest segment.
        let longest = segs.iter().copied().max_by(|a, b| {
            let l = |s: &((f64, f64), (f64, f64))| {
                ((s.1 .0 - s.0 .0) / (ex[ex.len() - 1] - ex[0])).powi(2)
                    + ((s.1 .1 - s.0 .1) / (ey[ey.len() - 1] - ey[0])).powi(2)
            };
            l(a).total_cmp(&l(b))
        });
        let style = if is_limit {
            RGBColor(230, 0, 0).stroke_width(3)
        } else {
            BLACK.stroke_width(1)
        };
        chart
            .draw_series(segs.iter().map(|s| PathElement::new(vec![s.0, s.1], style)))
            .map_err(err)?;
        if let Some(s) = longest.filter(|_| !is_limit) {
            let mid = ((s.0 .0 + s.1 .0) / 2.0, (s.0 .1 + s.1 .1) / 2.0);
            chart
                .draw_series(std::iter::once(Text::new(
                    tick(level),
                    mid,
                    ("sans-serif", 13).into_font().color(&BLACK),
                )))
                .map_err(err)?;
        }
    }
    // The runs: a dot per grid point, a cross where the value is missing.
    let nodes: Vec<(f64, f64)> = ys
        .iter()
        .flat_map(|&y| xs.iter().map(move |&x| (x, y)))
        .collect();
    chart
        .draw_series(nodes.iter().map(|p| Circle::new(*p, 2, WHITE.filled())))
        .map_err(err)?;
    chart
        .draw_series(
            crosses
                .iter()
                .map(|p| Cross::new(*p, 6, RGBColor(200, 0, 0).stroke_width(2))),
        )
        .map_err(err)?;
    Ok(())
}

fn draw_colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    label: &str,
    (lo, hi): (f64, f64),
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (lo_d, hi_d) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 1.0, hi + 1.0)
    };
    let mut chart = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(54)
        .margin_right(8)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..1.0, lo_d..hi_d)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(err)?;
    let n = 100;
    chart
        .draw_series((0..n).map(|k| {
            let a = lo_d + (hi_d - lo_d) * k as f64 / n as f64;
            let b = lo_d + (hi_d - lo_d) * (k + 1) as f64 / n as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                scale_color((k as f64 + 0.5) / n as f64).filled(),
            )
        }))
        .map_err(err)?;
    Ok(())
}

/// Writes the panels side by side under `title`, on one colour scale (the
/// range of all their values) with a colour bar labelled `z_label`;
/// `limit` (an allowable, in the values' units) is drawn as a thick red
/// iso-line.
pub fn write_contours(
    path: &Path,
    title: &str,
    z_label: &str,
    panels: &[Contour],
    limit: Option<f64>,
) -> Result<(), String> {
    let n = panels.len().max(1) as u32;
    let size = (640 * n + 130, 560);
    let range = value_range(panels).unwrap_or((0.0, 1.0));
    let lv = levels(range.0, range.1, 7);
    render(path, size, |root| {
        let root = root
            .titled(title, ("sans-serif", 20))
            .map_err(|e| e.to_string())?;
        let (plots, bar) = root.split_horizontally(640 * n);
        for (a, p) in plots.split_evenly((1, n as usize)).iter().zip(panels) {
            draw_panel(a, p, range, &lv, limit)?;
        }
        draw_colorbar(&bar, z_label, range)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_are_round_and_inside() {
        assert_eq!(levels(0.0, 10.0, 4), vec![2.0, 4.0, 6.0, 8.0]);
        let l = levels(1234.0, 3720.0, 7);
        assert!(l.iter().all(|v| *v > 1234.0 && *v < 3720.0));
        assert!(l.iter().all(|v| (v / 500.0).fract() == 0.0), "{l:?}");
        assert!(levels(1.0, 1.0, 5).is_empty());
    }

    /// A plane z = x + 2 y: the iso-line z = c crosses each cell where the
    /// exact line does (linear interpolation along the edges is exact).
    #[test]
    fn val_iso_lines_of_a_plane_are_exact() {
        let f = |x: f64, y: f64| x + 2.0 * y;
        for level in [0.5, 1.0, 1.7, 2.5] {
            let s = cell_segments(
                (0.0, 0.0, 1.0, 1.0),
                f(0.0, 0.0),
                f(1.0, 0.0),
                f(0.0, 1.0),
                f(1.0, 1.0),
                level,
            );
            assert_eq!(s.len(), 1, "{level}");
            for p in [s[0].0, s[0].1] {
                assert!((f(p.0, p.1) - level).abs() < 1e-12, "{level}: {p:?}");
            }
        }
        // Below or above every corner, or a missing corner: nothing.
        assert!(cell_segments((0.0, 0.0, 1.0, 1.0), 1.0, 2.0, 3.0, 4.0, 5.0).is_empty());
        assert!(cell_segments((0.0, 0.0, 1.0, 1.0), 1.0, f64::NAN, 3.0, 4.0, 2.0).is_empty());
        // A saddle: two segments.
        assert_eq!(
            cell_segments((0.0, 0.0, 1.0, 1.0), 1.0, 0.0, 0.0, 1.0, 0.5).len(),
            2
        );
    }

    #[test]
    fn scale_ends() {
        assert_eq!(scale_color(0.0), RGBColor(68, 1, 84));
        assert_eq!(scale_color(1.0), RGBColor(253, 231, 37));
        assert_eq!(scale_color(f64::NAN), RGBColor(68, 1, 84));
    }

    #[test]
    fn writes_png() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("c.png");
        let panel = Contour {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            xs: vec![3.0, 1.0, 2.0],
            ys: vec![10.0, 20.0],
            z: vec![vec![3.0, 1.0, 2.0], vec![13.0, f64::NAN, 12.0]],
        };
        write_contours(&p, "title", "z (N)", &[panel.clone(), panel], Some(2.5)).unwrap();
        assert_eq!(&std::fs::read(&p).unwrap()[1..4], b"PNG");
    }
}
