//! Line charts written as PNG files with plotters: curves, markers, a
//! diamond marker, dashed horizontal limit lines, a legend, linear or
//! logarithmic y axis, and grids of small panels.
//!
//! Files are drawn under a temporary name in the target directory and
//! renamed when complete, so a figure that exists is whole.

use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;

use super::font::ensure_font;

/// Width and height of a single chart, pixels.
pub const CHART_SIZE: (u32, u32) = (800, 500);

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesKind {
    /// A polyline.
    Line,
    /// A polyline with a dot at each point.
    LineMarkers,
    /// Dots only.
    Markers,
    /// Diamonds only (the point of maximum tension).
    Diamond,
    /// Squares only (e.g. the lead, beside round follower markers).
    Square,
    /// Crosses only (a sweep point whose metric has no value).
    Cross,
    /// A dashed polyline.
    Dashed,
    /// A filled bar from 0 to each point's y, [`BAR_WIDTH`] wide in x
    /// units and centred on its x (for categories at x = 1, 2, …).
    Bars,
}

/// The width of a [`SeriesKind::Bars`] bar, x units.
pub const BAR_WIDTH: f64 = 0.6;

/// One series of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text (empty: not in the legend).
    pub label: String,
    /// The points; non-finite ones break the line.
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub kind: SeriesKind,
    /// Palette index of its colour ([`color`]).
    pub color: usize,
}

impl Series {
    /// A line in palette colour `color`.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Self {
        Series {
            label: label.into(),
            points,
            kind: SeriesKind::Line,
            color,
        }
    }

    /// The same series drawn another way.
    pub fn with_kind(mut self, kind: SeriesKind) -> Self {
        self.kind = kind;
        self
    }
}

/// A horizontal line across the chart (an allowable).
#[derive(Debug, Clone, PartialEq)]
pub struct HLine {
    /// Legend text.
    pub label: String,
    /// Its y value.
    pub y: f64,
}

/// A chart.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Chart {
    /// Title above the plot.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Horizontal lines.
    pub hlines: Vec<HLine>,
    /// Logarithmic y axis (non-positive values are left out).
    pub log_y: bool,
    /// Force the y range to include 0 (linear axes).
    pub y_from_zero: bool,
    /// Same scale on both axes (shape plots).
    pub equal_aspect: bool,
    /// Fixed axis ranges (`None`: from the data).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range.
    pub y_range: Option<(f64, f64)>,
    /// Whether to draw the legend (when any series has a label).
    pub legend: bool,
    /// Category names of a bar chart: the x axis then runs from 0.5 to
    /// n + 0.5 and category k (1-based) is written under x = k instead of
    /// the numbers.
    pub x_categories: Vec<String>,
}

/// The palette (colour-blind-safe Okabe–Ito order, then greys).
pub fn color(i: usize) -> RGBColor {
    const P: [RGBColor; 8] = [
        RGBColor(0, 114, 178),
        RGBColor(213, 94, 0),
        RGBColor(0, 158, 115),
        RGBColor(204, 121, 167),
        RGBColor(230, 159, 0),
        RGBColor(86, 180, 233),
        RGBColor(0, 0, 0),
        RGBColor(120, 120, 120),
    ];
    P[i % P.len()]
}

/// A tick label: the value rounded to 6 decimals, written without
/// trailing zeros (`10000`, `0.25`), in exponent form when very large or
/// small.
pub fn tick(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e7).contains(&a) {
        let t = format!("{v:.2e}");
        // 1.50e5 -> 1.5e5
        return match t.split_once('e') {
            Some((m, e)) => format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.')),
            None => t,
        };
    }
    let r = (v * 1e6).round() / 1e6;
    if r == 0.0 {
        "0".to_string()
    } else {
        format!("{r}")
    }
}

/// The range of finite values (widened when empty or flat, padded by 5 %).
fn span(values: impl Iterator<Item = f64>, log: bool, from_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        if hi <= lo * 1.0001 {
            return (lo / 2.0, hi * 2.0);
        }
        let r = (hi / lo).powf(0.05);
        return (lo / r, hi * r);
    }
    if from_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(1.0) {
        let d = if hi == 0.0 { 1.0 } else { hi.abs() * 0.1 };
        return (lo - d, hi + d);
    }
    let pad = 0.05 * (hi - lo);
    (
        if from_zero && lo == 0.0 {
            0.0
        } else {
            lo - pad
        },
        hi + pad,
    )
}

impl Chart {
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let categories =
            (!self.x_categories.is_empty()).then_some((0.5, self.x_categories.len() as f64 + 0.5));
        let x = self.x_range.or(categories).unwrap_or_else(|| {
            span(
                self.series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.0)),
                false,
                false,
            )
        });
        let ys = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .chain(self.hlines.iter().map(|h| h.y));
        let y = self
            .y_range
            .unwrap_or_else(|| span(ys, self.log_y, self.y_from_zero && !self.log_y));
        (x, y)
    }
}

/// Splits a series into runs of finite (and, on a log axis, positive)
/// points.
fn segments(points: &[(f64, f64)], log_y: bool) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![Vec::new()];
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() && (!log_y || y > 0.0) {
            out.last_mut().expect("never empty").push((x, y));
        } else if !out.last().expect("never empty").is_empty() {
            out.push(Vec::new());
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

/// Font sizes, margin and label-area sizes of a chart, pixels.
struct Layout {
    title: u32,
    label: u32,
    margin: u32,
    x_area: u32,
    y_area: u32,
}

impl Layout {
    fn of(small: bool) -> Self {
        if small {
            Layout {
                title: 14,
                label: 11,
                margin: 6,
                x_area: 28,
                y_area: 48,
            }
        } else {
            Layout {
                title: 20,
                label: 15,
                margin: 12,
                x_area: 42,
                y_area: 70,
            }
        }
    }
}

/// The width and height of the plotting area `draw_in` makes in `area`,
/// pixels (plotters' layout: margins, label areas, and a caption of its
/// text height plus twice min(height/2, 5) of padding).
fn plot_pixels<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &Chart,
    small: bool,
) -> (f64, f64) {
    let l = Layout::of(small);
    let (w, h) = area.dim_in_pixel();
    let text_h = if c.title.is_empty() {
        0
    } else {
        area.estimate_text_size(&c.title, &("sans-serif", l.title).into_text_style(area))
            .map(|(_, th)| th)
            .unwrap_or(l.title)
    };
    let caption = text_h + 2 * (text_h / 2).min(5);
    let pw = w as f64 - 2.0 * l.margin as f64 - l.y_area as f64;
    let ph = h as f64 - 2.0 * l.margin as f64 - l.x_area as f64 - caption as f64;
    (pw.max(10.0), ph.max(10.0))
}

fn draw_in<DB, XR, YR>(
    area: &DrawingArea<DB, Shift>,
    c: &Chart,
    x: XR,
    y: YR,
    small: bool,
) -> Result<(), String>
where
    DB: DrawingBackend,
    XR: AsRangedCoord<Value = f64>,
    YR: AsRangedCoord<Value = f64>,
    XR::CoordDescType: ValueFormatter<f64>,
    YR::CoordDescType: ValueFormatter<f64>,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let l = Layout::of(small);
    let cats = &c.x_categories;
    let x_tick = |v: &f64| -> String {
        if cats.is_empty() {
            return tick(*v);
        }
        let k = v.round();
        if (v - k).abs() < 1e-9 && k >= 1.0 && k <= cats.len() as f64 {
            cats[k as usize - 1].clone()
        } else {
            String::new()
        }
    };
    let x_labels = if cats.is_empty() {
        if small {
            4
        } else {
            8
        }
    } else {
        // Ticks at the halves and the wholes: every category is labelled.
        2 * cats.len() + 2
    };
    let (title_size, label_size, margin) = (l.title, l.label, l.margin);
    let mut chart = ChartBuilder::on(area)
        .caption(&c.title, ("sans-serif", title_size))
        .margin(margin)
        .x_label_area_size(l.x_area)
        .y_label_area_size(l.y_area)
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(c.x_label.as_str())
        .y_desc(c.y_label.as_str())
        .label_style(("sans-serif", label_size))
        .axis_desc_style(("sans-serif", label_size))
        .x_labels(x_labels)
        .y_labels(if small { 4 } else { 8 })
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(225, 225, 225))
        .x_label_formatter(&x_tick)
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(err)?;
    let (xr, _) = c.ranges();
    for s in &c.series {
        let col = color(s.color);
        let style = ShapeStyle::from(&col).stroke_width(2);
        let segs = segments(&s.points, c.log_y);
        let mut first = true;
        for seg in &segs {
            if s.kind == SeriesKind::LineMarkers {
                chart
                    .draw_series(seg.iter().map(|p| Circle::new(*p, 3, col.filled())))
                    .map_err(err)?;
            }
            let anno = match s.kind {
                SeriesKind::Line | SeriesKind::LineMarkers => {
                    stroke(chart.plotting_area(), seg, col).map_err(err)?;
                    // An empty series carries the legend entry.
                    Some(
                        chart
                            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                            .map_err(err)?,
                    )
                }
                SeriesKind::Dashed => Some(
                    chart
                        .draw_series(DashedLineSeries::new(seg.clone(), 8, 5, style))
                        .map_err(err)?,
                ),
                SeriesKind::Markers => Some(
                    chart
                        .draw_series(seg.iter().map(|p| Circle::new(*p, 3, col.filled())))
                        .map_err(err)?,
                ),
                SeriesKind::Bars => Some(
                    chart
                        .draw_series(seg.iter().map(|p| {
                            let h = BAR_WIDTH / 2.0;
                            Rectangle::new([(p.0 - h, 0.0), (p.0 + h, p.1)], col.filled())
                        }))
                        .map_err(err)?,
                ),
                SeriesKind::Cross => Some(
                    chart
                        .draw_series(seg.iter().map(|p| Cross::new(*p, 5, col.stroke_width(2))))
                        .map_err(err)?,
                ),
                SeriesKind::Square => Some(
                    chart
                        .draw_series(seg.iter().map(|p| {
                            EmptyElement::at(*p) + Rectangle::new([(-4, -4), (4, 4)], col.filled())
                        }))
                        .map_err(err)?,
                ),
                SeriesKind::Diamond => Some(
                    chart
                        .draw_series(seg.iter().map(|p| {
                            EmptyElement::at(*p)
                                + Polygon::new(
                                    vec![(0, -6), (5, 0), (0, 6), (-5, 0)],
                                    RGBColor(200, 0, 0).filled(),
                                )
                        }))
                        .map_err(err)?,
                ),
            };
            if first && !s.label.is_empty() && c.legend {
                if let Some(a) = anno {
                    let kind = s.kind;
                    a.label(s.label.as_str()).legend(move |(x, y)| match kind {
                        SeriesKind::Diamond => PathElement::new(
                            vec![(x + 6, y), (x + 8, y)],
                            RGBColor(200, 0, 0).stroke_width(6),
                        ),
                        SeriesKind::Markers
                        | SeriesKind::Square
                        | SeriesKind::Cross
                        | SeriesKind::Bars => {
                            PathElement::new(vec![(x + 6, y), (x + 8, y)], col.stroke_width(6))
                        }
                        _ => PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(2)),
                    });
                }
                first = false;
            }
        }
    }
    for (i, h) in c.hlines.iter().enumerate() {
        let col = if i == 0 {
            RGBColor(200, 0, 0)
        } else {
            color(6 + i)
        };
        let style = ShapeStyle::from(&col).stroke_width(2);
        let a = chart
            .draw_series(DashedLineSeries::new(
                vec![(xr.0, h.y), (xr.1, h.y)],
                10,
                6,
                style,
            ))
            .map_err(err)?;
        if c.legend && !h.label.is_empty() {
            a.label(h.label.as_str()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(2))
            });
        }
    }
    let labelled = c.legend
        && (c.series.iter().any(|s| !s.label.is_empty())
            || c.hlines.iter().any(|h| !h.label.is_empty()));
    if labelled {
        chart
            .configure_series_labels()
            .label_font(("sans-serif", label_size))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .position(legend_corner(c))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

/// Draws a polyline of data points as a solid stroke two pixels wide: the
/// one-pixel line between each pair of points (Bresenham, every pixel of a
/// steep segment drawn) and its copies shifted by one pixel right, down and
/// both, clipped to the plotting area. (plotters draws a line wider than
/// one pixel as a thin polygon whose fill loses rows of a steep segment, so
/// a vertical drop looked broken or shorter than the data.)
fn stroke<DB, CT>(
    area: &DrawingArea<DB, CT>,
    seg: &[(f64, f64)],
    col: RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend,
    CT: CoordTranslate<From = (f64, f64)>,
{
    let px: Vec<(i32, i32)> = seg.iter().map(|p| area.map_coordinate(p)).collect();
    let (xr, yr) = area.get_pixel_range();
    let base = area.strip_coord_spec();
    let (bx, by) = base.get_base_pixel();
    let inside = |(x, y): (i32, i32)| xr.contains(&x) && yr.contains(&y);
    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        for w in px.windows(2).chain(std::iter::once(&px[..px.len().min(1)])) {
            let (a, b) = (w[0], *w.last().expect("one point at least"));
            // Clip each segment to the plotting area (Liang–Barsky in pixels).
            let Some((a, b)) = clip(a, b, &xr, &yr) else {
                continue;
            };
            if !inside(a) || !inside(b) {
                continue;
            }
            base.draw(&PathElement::new(
                vec![
                    (a.0 + dx - bx, a.1 + dy - by),
                    (b.0 + dx - bx, b.1 + dy - by),
                ],
                col.stroke_width(1),
            ))?;
        }
    }
    Ok(())
}

/// The part of the pixel segment a–b inside the ranges, if any.
fn clip(
    a: (i32, i32),
    b: (i32, i32),
    xr: &std::ops::Range<i32>,
    yr: &std::ops::Range<i32>,
) -> Option<((i32, i32), (i32, i32))> {
    let (x0, y0) = (f64::from(a.0), f64::from(a.1));
    let (dx, dy) = (f64::from(b.0 - a.0), f64::from(b.1 - a.1));
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let lims = [
        (-dx, x0 - f64::from(xr.start)),
        (dx, f64::from(xr.end - 1) - x0),
        (-dy, y0 - f64::from(yr.start)),
        (dy, f64::from(yr.end - 1) - y0),
    ];
    for (p, q) in lims {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| ((x0 + t * dx).round() as i32, (y0 + t * dy).round() as i32);
    Some((at(t0), at(t1)))
}

/// The corner of the plot with the fewest data points near it, for the
/// legend.
fn legend_corner(c: &Chart) -> SeriesLabelPosition {
    let ((x0, x1), (y0, y1)) = c.ranges();
    let (w, h) = (
        (x1 - x0).max(f64::MIN_POSITIVE),
        (y1 - y0).max(f64::MIN_POSITIVE),
    );
    let (ly0, ly1) = if c.log_y {
        (
            y0.max(f64::MIN_POSITIVE).ln(),
            y1.max(f64::MIN_POSITIVE).ln(),
        )
    } else {
        (y0, y1)
    };
    let mut counts = [0usize; 4]; // upper right, upper left, lower right, lower left
    let pts = c
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .copied()
        .chain(c.hlines.iter().flat_map(|l| {
            [
                (x0 + 0.1 * w, l.y),
                (x0 + 0.5 * w, l.y),
                (x0 + 0.9 * w, l.y),
            ]
        }));
    for (x, y) in pts {
        if !(x.is_finite() && y.is_finite()) || (c.log_y && y <= 0.0) {
            continue;
        }
        let u = (x - x0) / w;
        let v = if c.log_y {
            (y.ln() - ly0) / (ly1 - ly0).max(f64::MIN_POSITIVE)
        } else {
            (y - y0) / h
        };
        let right = u > 0.55;
        let left = u < 0.45;
        let top = v > 0.6;
        let bottom = v < 0.4;
        if top && right {
            counts[0] += 1;
        }
        if top && left {
            counts[1] += 1;
        }
        if bottom && right {
            counts[2] += 1;
        }
        if bottom && left {
            counts[3] += 1;
        }
    }
    let best = (0..4).min_by_key(|&i| (counts[i], i)).unwrap_or(0);
    [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ][best]
        .clone()
}

/// Draws one chart into a drawing area.
pub fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &Chart,
    small: bool,
) -> Result<(), String> {
    let ((x0, x1), (mut y0, mut y1)) = c.ranges();
    let (mut x0, mut x1) = (x0, x1);
    if c.equal_aspect && !c.log_y {
        // Widen one range so that a unit is as long on both axes: the plot's
        // own pixel size, as `draw_in` lays it out (margins, label areas and
        // the caption's height).
        let (w, h) = plot_pixels(area, c, small);
        let (dx, dy) = (x1 - x0, y1 - y0);
        if dx / w > dy / h {
            let extra = dx / w * h - dy;
            y0 -= extra / 2.0;
            y1 += extra / 2.0;
        } else {
            let extra = dy / h * w - dx;
            x0 -= extra / 2.0;
            x1 += extra / 2.0;
        }
    }
    if c.log_y {
        draw_in(area, c, x0..x1, (y0..y1).log_scale(), small)
    } else {
        draw_in(area, c, x0..x1, y0..y1, small)
    }
}

/// The temporary path a figure is drawn to before it is renamed to
/// `path`: a fresh random name in the same directory, created exclusively
/// (never a link someone planted), still ending in `.png`, which the
/// encoder needs.
fn temp_path(path: &Path) -> Result<PathBuf, String> {
    let name = path
        .file_name()
        .map_or_else(|| "figure.png".into(), |n| n.to_string_lossy().into_owned());
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    tempfile::Builder::new()
        .prefix(&format!(".tmp-{name}-"))
        .suffix(".png")
        .tempfile_in(dir)
        .and_then(|f| f.into_temp_path().keep().map_err(|e| e.error))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

pub(crate) fn render(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<(), String> {
    ensure_font()?;
    let tmp = temp_path(path)?;
    tether_app::output::atomic::track(&tmp);
    let result = (|| {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root)?;
        root.present().map_err(|e| e.to_string())
    })();
    let outcome = match result {
        Ok(()) => {
            std::fs::rename(&tmp, path).map_err(|e| format!("cannot write {}: {e}", path.display()))
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(format!("cannot draw {}: {e}", path.display()))
        }
    };
    tether_app::output::atomic::untrack(&tmp);
    outcome
}

/// Writes one chart to a PNG file of [`CHART_SIZE`].
pub fn write_chart(path: &Path, c: &Chart) -> Result<(), String> {
    render(path, CHART_SIZE, |root| draw_chart(root, c, false))
}

/// Writes several charts stacked vertically into one PNG.
pub fn write_stacked(path: &Path, charts: &[Chart]) -> Result<(), String> {
    let h = 360 * charts.len().max(1) as u32;
    render(path, (CHART_SIZE.0, h), |root| {
        let areas = root.split_evenly((charts.len().max(1), 1));
        for (a, c) in areas.iter().zip(charts) {
            draw_chart(a, c, false)?;
        }
        Ok(())
    })
}

/// Writes a grid of small panels (`rows` × `cols`) under a title.
pub fn write_panels(
    path: &Path,
    title: &str,
    panels: &[Chart],
    rows: usize,
    cols: usize,
) -> Result<(), String> {
    let size = (300 * cols as u32, 230 * rows as u32 + 40);
    render(path, size, |root| {
        let root = root
            .titled(title, ("sans-serif", 22))
            .map_err(|e| e.to_string())?;
        let areas = root.split_evenly((rows, cols));
        for (a, c) in areas.iter().zip(panels) {
            draw_chart(a, c, true)?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks() {
        assert_eq!(tick(10000.0), "10000");
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(0.1 + 0.2), "0.3");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(1.5e8), "1.5e8");
        assert_eq!(tick(2e-5), "2e-5");
    }

    #[test]
    fn spans() {
        assert_eq!(span([1.0, 1.0].into_iter(), false, false), (0.9, 1.1));
        assert_eq!(span(std::iter::empty(), false, false), (0.0, 1.0));
        let (lo, hi) = span([0.0, 10.0].into_iter(), false, true);
        assert_eq!(lo, 0.0);
        assert!(hi > 10.0);
        let (lo, hi) = span([-1.0, 10.0, 100.0].into_iter(), true, false);
        assert!(lo < 10.0 && lo > 0.0 && hi > 100.0);
    }

    #[test]
    fn segments_break_on_nan() {
        let s = segments(
            &[(0.0, 1.0), (1.0, f64::NAN), (2.0, 2.0), (3.0, 3.0)],
            false,
        );
        assert_eq!(s.len(), 2);
        assert_eq!(s[1].len(), 2);
        assert_eq!(segments(&[(0.0, 0.0), (1.0, 1.0)], true).len(), 1);
    }

    /// Rasterises `c` into an RGB buffer of [`CHART_SIZE`].
    fn raster(c: &Chart) -> Vec<u8> {
        ensure_font().unwrap();
        let (w, h) = CHART_SIZE;
        let mut buf = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            root.fill(&WHITE).unwrap();
            draw_chart(&root, c, false).unwrap();
            root.present().unwrap();
        }
        buf
    }

    /// The rows (0 = top) holding a pixel of colour `col`, per column.
    fn rows_of(buf: &[u8], col: RGBColor) -> Vec<Vec<u32>> {
        let (w, h) = CHART_SIZE;
        let mut out = vec![Vec::new(); w as usize];
        for y in 0..h {
            for x in 0..w {
                let i = ((y * w + x) * 3) as usize;
                if buf[i..i + 3] == [col.0, col.1, col.2] {
                    out[x as usize].push(y);
                }
            }
        }
        out
    }

    /// The nominal run's line-out rate at 100 Hz: a rise to 301 over 5.55 s
    /// and a drop to 0 in one sample, then 0 to 44.86 s (4487 samples). Every pixel row
    /// between the two levels is drawn right of the rise and the drop starts
    /// at the top (plotters' 2-px lines, drawn as one polygon along the
    /// path, lost the upper half of the drop, so it looked like a spike
    /// from ≈ 150).
    #[test]
    fn val_steep_drop_is_drawn_whole() {
        let c = Chart {
            series: vec![Series::line(
                "",
                (0..4487)
                    .map(|k| {
                        let t = k as f64 * 0.01;
                        let y = if k <= 555 {
                            301.0 * (t / 5.55).powf(0.6)
                        } else {
                            0.0
                        };
                        (t, y)
                    })
                    .collect(),
                0,
            )],
            y_from_zero: true,
            ..Default::default()
        };
        let rows = rows_of(&raster(&c), color(0));
        let all: Vec<u32> = rows.iter().flatten().copied().collect();
        let (top, bottom) = (*all.iter().min().unwrap(), *all.iter().max().unwrap());
        assert!(bottom - top > 300, "levels at rows {top} and {bottom}");
        // The columns of the drop: those holding rows strictly between the levels.
        let mut covered = vec![false; (bottom - top + 1) as usize];
        for r in rows.iter().flatten() {
            covered[(r - top) as usize] = true;
        }
        let gaps: Vec<u32> = (top..=bottom)
            .filter(|r| !covered[(r - top) as usize])
            .collect();
        assert!(gaps.is_empty(), "rows not drawn: {gaps:?}");
        // The drop's columns (from the rightmost holding the top row on)
        // cover every row.
        let peak = rows.iter().rposition(|r| r.contains(&top)).unwrap();
        let right: Vec<u32> = rows[peak..]
            .iter()
            .flatten()
            .copied()
            .filter(|&r| r > top + 2 && r + 2 < bottom)
            .collect();
        let lowest_gap = (top + 3..bottom - 2).find(|r| !right.contains(r));
        assert_eq!(
            lowest_gap, None,
            "the drop is missing row {lowest_gap:?} ({top}..{bottom})"
        );
    }

    /// Two bars of heights 1 and 3 on categories 1 and 2: each is filled
    /// from the zero line up, the second three times as tall, and the
    /// categories are named under them.
    #[test]
    fn val_bars_are_drawn_to_their_values() {
        let c = Chart {
            series: vec![
                Series::line("a", vec![(1.0, 1.0)], 0).with_kind(SeriesKind::Bars),
                Series::line("b", vec![(2.0, 3.0)], 1).with_kind(SeriesKind::Bars),
            ],
            y_from_zero: true,
            x_categories: vec!["a".into(), "b".into()],
            ..Default::default()
        };
        let buf = raster(&c);
        let height = |col: RGBColor| -> (u32, u32, usize) {
            let rows = rows_of(&buf, col);
            let all: Vec<u32> = rows.iter().flatten().copied().collect();
            let cols = rows.iter().filter(|r| !r.is_empty()).count();
            (*all.iter().min().unwrap(), *all.iter().max().unwrap(), cols)
        };
        let (top_a, bottom_a, width_a) = height(color(0));
        let (top_b, bottom_b, width_b) = height(color(1));
        // Both stand on the zero line; b is three times as tall as a.
        assert!(bottom_a.abs_diff(bottom_b) <= 1, "{bottom_a} {bottom_b}");
        let (ha, hb) = ((bottom_a - top_a + 1) as f64, (bottom_b - top_b + 1) as f64);
        assert!((hb / ha - 3.0).abs() < 0.05, "heights {ha} {hb}");
        // The same width, BAR_WIDTH of a category's spacing.
        assert!(width_a.abs_diff(width_b) <= 1);
        assert!(c.ranges().0 == (0.5, 2.5));
    }

    #[test]
    fn writes_png() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.png");
        let c = Chart {
            title: "test".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![
                Series::line(
                    "one",
                    vec![(0.0, 1.0), (1.0, 2.0), (2.0, f64::NAN), (3.0, 1.5)],
                    0,
                ),
                Series::line("two", vec![(0.5, 1.2)], 1).with_kind(SeriesKind::Diamond),
            ],
            hlines: vec![HLine {
                label: "limit".into(),
                y: 1.8,
            }],
            legend: true,
            ..Default::default()
        };
        write_chart(&p, &c).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        let log = Chart {
            log_y: true,
            ..c.clone()
        };
        write_panels(&d.path().join("b.png"), "panels", &[c, log], 1, 2).unwrap();
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 2);
    }
}
