//! SVG figures of time histories (plotters, SVG backend): a title, a legend strip under
//! it, and stacked panels (typically the x, y, z components), each overlaying several
//! models with its own y scale, axis labels with units, and optional vertical markers
//! (releases, a tightening onset).
//!
//! # Readability
//! * Curves keep their style across every figure ([`COUPLED`], [`PAPER`], [`REFERENCE`]):
//!   the first drawn is the widest and lightest, the last the thinnest and darkest, so a
//!   curve lying on another stays visible (a black hairline inside a blue band).
//! * The legend is drawn once per figure, above the panels, so it never covers data.
//! * The y axis of a panel whose values are below 1e-2 or from 1e4 on is scaled by a
//!   power of ten that is a multiple of 3, written in the axis label (`F_d,y (10³ N)`),
//!   so tick labels stay short plain decimals.
//! * A panel can show a window of the time axis in its own unit and origin
//!   ([`TimeAxis::ms_from`]): the zoom on a stop pulse is drawn in ms from its onset.
//!
//! # Determinism and size
//! The same figure gives byte-identical SVG: no timestamps or paths are written,
//! coordinates are integer pixels (plotters' SVG backend), tick labels go through
//! [`tick`]. Each curve is reduced to the minimum and maximum of every bucket of about
//! two pixels ([`decimate`]), so peaks survive, and consecutive points landing on the same
//! pixel are written once: a three-panel figure of three curves stays below ~100 kB.

use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor;

use crate::series::Series;

/// Stroke of one curve: colour (sRGB) and width in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Style {
    /// Red, green, blue.
    pub rgb: (u8, u8, u8),
    /// Stroke width, px.
    pub width: u32,
}

/// The coupled (exact Newton–Euler) model: a wide sky-blue band, drawn first.
pub const COUPLED: Style = Style {
    rgb: (86, 180, 233),
    width: 5,
};
/// The paper form (eqs. 9 and 12 as published): vermillion, medium width.
pub const PAPER: Style = Style {
    rgb: (213, 94, 0),
    width: 2,
};
/// The reference: a black hairline, drawn last (on top).
pub const REFERENCE: Style = Style {
    rgb: (0, 0, 0),
    width: 1,
};
/// A fourth curve, if any (bluish green).
pub const OTHER: Style = Style {
    rgb: (0, 158, 115),
    width: 2,
};

const MARKER: RGBColor = RGBColor(150, 150, 150);
const WIDTH: u32 = 820;
const PANEL_HEIGHT: u32 = 210;
const TITLE_HEIGHT: u32 = 30;
const LEGEND_HEIGHT: u32 = 22;
const NOTE_HEIGHT: u32 = 18;
/// Buckets of [`decimate`] per panel (the plotting area is ≈ 720 px wide).
pub const BUCKETS: usize = 360;

/// One curve: a legend label, a style and its points (t in s, y in the panel's unit),
/// time non-decreasing (two points may share a time: a jump drawn as a vertical step).
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// Stroke.
    pub style: Style,
    /// (t, y) points, t non-decreasing, s.
    pub points: Vec<(f64, f64)>,
}

impl Curve {
    /// A curve through the samples `(t_s[i], y[i])` (the shorter length wins).
    pub fn new(label: impl Into<String>, style: Style, t_s: &[f64], y: &[f64]) -> Curve {
        Curve {
            label: label.into(),
            style,
            points: t_s.iter().copied().zip(y.iter().copied()).collect(),
        }
    }

    /// A curve of a scalar [`Series`], honouring its jumps: where a sample is marked
    /// `jump_before`, the earlier value is held up to the sample's time and the curve
    /// steps vertically there, as the series is defined.
    pub fn from_series(label: impl Into<String>, style: Style, series: &Series<f64>) -> Curve {
        let (t, v, j) = (series.t_s(), series.values(), series.jump_before());
        let mut points = Vec::with_capacity(t.len() + 8);
        for i in 0..t.len() {
            if i > 0 && j[i] {
                points.push((t[i], v[i - 1]));
            }
            points.push((t[i], v[i]));
        }
        Curve {
            label: label.into(),
            style,
            points,
        }
    }
}

/// How a panel's time axis is shown: x = (t − origin)·per_s, labelled `label`.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeAxis {
    /// Axis label with unit.
    pub label: String,
    /// Time shown as x = 0, s.
    pub origin_s: f64,
    /// Display units per second (1 for s, 1e3 for ms).
    pub per_s: f64,
}

impl TimeAxis {
    /// Time in seconds from 0: `t (s)`.
    pub fn seconds() -> TimeAxis {
        TimeAxis {
            label: "t (s)".into(),
            origin_s: 0.0,
            per_s: 1.0,
        }
    }

    /// Time in milliseconds from `origin_s`, labelled `label`.
    pub fn ms_from(origin_s: f64, label: impl Into<String>) -> TimeAxis {
        TimeAxis {
            label: label.into(),
            origin_s,
            per_s: 1e3,
        }
    }

    fn map(&self, t_s: f64) -> f64 {
        (t_s - self.origin_s) * self.per_s
    }
}

/// One panel: a caption, the plotted quantity and its unit (the y-axis label), the
/// curves, an optional time window (a zoom) and vertical markers.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// Caption above the panel.
    pub title: String,
    /// Name of the plotted quantity (y-axis label without the unit), e.g. `F_d,y`.
    pub quantity: String,
    /// Unit of the values, e.g. `N`.
    pub unit: String,
    /// The curves, drawn in order (put the widest first).
    pub curves: Vec<Curve>,
    /// Time window shown, s; `None`: the span of all curves.
    pub window_s: Option<(f64, f64)>,
    /// Instants marked by thin grey vertical lines, s.
    pub markers_s: Vec<f64>,
    /// The time axis.
    pub axis: TimeAxis,
    /// A logarithmic y axis (for a norm spanning decades, e.g. ‖F_d‖ with stop pulses);
    /// values below [`LOG_FLOOR`] of the largest are drawn at that floor.
    pub log_y: bool,
}

impl Panel {
    /// A panel over the whole span in seconds, no markers.
    pub fn new(
        title: impl Into<String>,
        quantity: impl Into<String>,
        unit: impl Into<String>,
        curves: Vec<Curve>,
    ) -> Panel {
        Panel {
            title: title.into(),
            quantity: quantity.into(),
            unit: unit.into(),
            curves,
            window_s: None,
            markers_s: Vec::new(),
            axis: TimeAxis::seconds(),
            log_y: false,
        }
    }
}

/// A figure: a title, an optional one-line note under the legend, stacked panels.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Title, at the top.
    pub title: String,
    /// A one-line note (what is plotted against what), or `None`.
    pub note: Option<String>,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
}

/// A figure could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("figure `{title}`: {message}")]
pub struct FigureError {
    /// The figure's title.
    pub title: String,
    /// What failed.
    pub message: String,
}

/// Tick label text: a plain decimal with at most 6 decimals, trailing zeros removed,
/// `0` for zero and for −0; scientific `{:.2e}` outside 1e-4 ≤ |v| < 1e6 (not reached
/// on a scaled axis).
pub fn tick(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a < 5e-13 {
        return "0".into();
    }
    if (1e-4..1e6).contains(&a) {
        let s = format!("{v:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" { "0".into() } else { s.into() }
    } else {
        format!("{v:.2e}")
    }
}

/// The power of ten (a multiple of 3) that a y axis whose largest |value| is `max_abs`
/// is divided by: 0 for 1e-2 ≤ max_abs < 1e4 (and for 0 or non-finite), otherwise
/// 3·floor(log10(max_abs)/3).
pub fn axis_exponent(max_abs: f64) -> i32 {
    if !(max_abs.is_finite() && max_abs > 0.0) || (1e-2..1e4).contains(&max_abs) {
        return 0;
    }
    3 * (max_abs.log10() / 3.0).floor() as i32
}

fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            '9' => '⁹',
            other => other,
        })
        .collect()
}

/// The y-axis label: `quantity (unit)`, or `quantity (10ᵏ unit)` on a scaled axis.
pub fn y_label(quantity: &str, unit: &str, exponent: i32) -> String {
    match (exponent, unit.is_empty()) {
        (0, true) => quantity.into(),
        (0, false) => format!("{quantity} ({unit})"),
        (k, true) => format!("{quantity} (10{})", superscript(k)),
        (k, false) => format!("{quantity} (10{} {unit})", superscript(k)),
    }
}

/// Unwraps an angle history in degrees (adds ±360° wherever consecutive values differ by
/// more than 180°), for plotting a wrapped deviation as a continuous curve.
pub fn unwrap_deg(values: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(values.len());
    let mut offset = 0.0;
    for (i, &v) in values.iter().enumerate() {
        if i > 0 {
            let d = v - values[i - 1];
            if d > 180.0 {
                offset -= 360.0;
            } else if d < -180.0 {
                offset += 360.0;
            }
        }
        out.push(v + offset);
    }
    out
}

/// The points of a curve inside [t0, t1], with points interpolated at t0 and t1 where the
/// curve crosses them (so a line leaving the window ends at its edge). `points` must be
/// time-ordered.
pub fn clip(points: &[(f64, f64)], t0: f64, t1: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for (i, &(t, y)) in points.iter().enumerate() {
        if i > 0 {
            let (tp, yp) = points[i - 1];
            for edge in [t0, t1] {
                if tp < edge && t > edge {
                    out.push((edge, yp + (y - yp) * (edge - tp) / (t - tp)));
                }
            }
        }
        if t >= t0 && t <= t1 {
            out.push((t, y));
        }
    }
    out
}

/// Reduces a time-ordered curve on [t0, t1] to at most two points per bucket of width
/// (t1 − t0)/buckets — the bucket's minimum and maximum, in time order — so peaks survive
/// while the SVG stays small. Curves with at most 2·buckets points are returned as is.
pub fn decimate(points: &[(f64, f64)], t0: f64, t1: f64, buckets: usize) -> Vec<(f64, f64)> {
    if points.len() <= 2 * buckets || buckets == 0 || t1 <= t0 {
        return points.to_vec();
    }
    let width = (t1 - t0) / buckets as f64;
    let bucket = |t: f64| ((t - t0) / width).floor();
    let mut out = Vec::with_capacity(2 * buckets + 2);
    let mut i = 0;
    while i < points.len() {
        let b = bucket(points[i].0);
        let (mut lo, mut hi, mut j) = (i, i, i);
        while j < points.len() && bucket(points[j].0) == b {
            if points[j].1 < points[lo].1 {
                lo = j;
            }
            if points[j].1 > points[hi].1 {
                hi = j;
            }
            j += 1;
        }
        let (a, c) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(points[a]);
        if c != a {
            out.push(points[c]);
        }
        i = j;
    }
    out
}

/// Draws the figure as an SVG document.
pub fn svg(figure: &Figure) -> Result<String, FigureError> {
    let err = |e: &dyn std::fmt::Display| FigureError {
        title: figure.title.clone(),
        message: e.to_string(),
    };
    if figure.panels.is_empty() {
        return Err(err(&"no panel"));
    }
    let note = if figure.note.is_some() {
        NOTE_HEIGHT
    } else {
        0
    };
    let header = TITLE_HEIGHT + LEGEND_HEIGHT + note;
    let height = header + PANEL_HEIGHT * figure.panels.len() as u32;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (head, body) = root.split_vertically(header);
        draw_header(&head, figure).map_err(|e| err(&e))?;
        let areas = body.split_evenly((figure.panels.len(), 1));
        let n = figure.panels.len();
        for (i, (panel, area)) in figure.panels.iter().zip(areas).enumerate() {
            // The time-axis label under the last panel, and wherever the axis changes.
            let x_desc = i + 1 == n || figure.panels[i + 1].axis != panel.axis;
            draw_panel(&area, panel, x_desc).map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(out)
}

fn rgb(s: Style) -> RGBColor {
    RGBColor(s.rgb.0, s.rgb.1, s.rgb.2)
}

fn draw_header<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    figure: &Figure,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let centre = (WIDTH / 2) as i32;
    let title = ("sans-serif", 19)
        .into_font()
        .color(&BLACK)
        .pos(text_anchor::Pos::new(
            text_anchor::HPos::Center,
            text_anchor::VPos::Top,
        ));
    area.draw(&Text::new(figure.title.clone(), (centre, 6), title))?;
    // Legend: every distinct (label, style) of the figure, in first-appearance order.
    let mut entries: Vec<(&str, Style)> = Vec::new();
    for c in figure.panels.iter().flat_map(|p| &p.curves) {
        if !entries.iter().any(|(l, s)| *l == c.label && *s == c.style) {
            entries.push((&c.label, c.style));
        }
    }
    let font = ("sans-serif", 13).into_font();
    let widths: Vec<i32> = entries
        .iter()
        .map(|(l, _)| 34 + 7 * l.chars().count() as i32 + 18)
        .collect();
    let total: i32 = widths.iter().sum();
    let mut x = (centre - total / 2).max(8);
    let y = (TITLE_HEIGHT + LEGEND_HEIGHT / 2) as i32;
    for ((label, style), w) in entries.iter().zip(&widths) {
        let stroke = ShapeStyle::from(&rgb(*style)).stroke_width(style.width);
        area.draw(&PathElement::new(vec![(x, y), (x + 28, y)], stroke))?;
        let text = font.color(&BLACK).pos(text_anchor::Pos::new(
            text_anchor::HPos::Left,
            text_anchor::VPos::Center,
        ));
        area.draw(&Text::new(label.to_string(), (x + 34, y), text))?;
        x += w;
    }
    if let Some(note) = &figure.note {
        let style = ("sans-serif", 12)
            .into_font()
            .color(&RGBColor(60, 60, 60))
            .pos(text_anchor::Pos::new(
                text_anchor::HPos::Center,
                text_anchor::VPos::Top,
            ));
        area.draw(&Text::new(
            note.clone(),
            (centre, (TITLE_HEIGHT + LEGEND_HEIGHT) as i32),
            style,
        ))?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    x_desc: bool,
) -> Result<(), Box<dyn std::error::Error + 'static>>
where
    DB::ErrorType: 'static,
{
    let (t0, t1) = panel.window_s.unwrap_or_else(|| {
        let first = |c: &Curve| c.points.first().map(|p| p.0);
        let last = |c: &Curve| c.points.last().map(|p| p.0);
        let lo = panel
            .curves
            .iter()
            .filter_map(first)
            .fold(f64::INFINITY, f64::min);
        let hi = panel
            .curves
            .iter()
            .filter_map(last)
            .fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    });
    let (t0, t1) = if t0.is_finite() && t1 > t0 {
        (t0, t1)
    } else {
        (0.0, 1.0)
    };
    let mut curves: Vec<Vec<(f64, f64)>> = panel
        .curves
        .iter()
        .map(|c| {
            let finite: Vec<(f64, f64)> = c
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect();
            decimate(&clip(&finite, t0, t1), t0, t1, BUCKETS)
        })
        .collect();
    let (x0, x1) = (panel.axis.map(t0), panel.axis.map(t1));
    let builder = || {
        let mut b = ChartBuilder::on(area);
        b.caption(&panel.title, ("sans-serif", 14))
            .margin_left(8)
            .margin_right(18)
            .margin_top(2)
            .margin_bottom(4)
            .x_label_area_size(if x_desc { 34 } else { 20 })
            .y_label_area_size(72);
        b
    };
    if panel.log_y {
        let hi = curves.iter().flatten().map(|p| p.1).fold(0.0, f64::max);
        let hi = if hi > 0.0 { hi } else { 1.0 };
        let smallest = curves
            .iter()
            .flatten()
            .map(|p| p.1)
            .filter(|y| *y > 0.0)
            .fold(hi, f64::min);
        let floor = smallest.max(hi * LOG_FLOOR);
        for c in &mut curves {
            for p in c.iter_mut() {
                p.1 = p.1.max(floor);
            }
        }
        let lo = curves.iter().flatten().map(|p| p.1).fold(hi, f64::min);
        let mut chart = builder().build_cartesian_2d(x0..x1, (lo / 1.5..hi * 1.5).log_scale())?;
        let label = if panel.unit.is_empty() {
            format!("{} (log)", panel.quantity)
        } else {
            format!("{} ({}, log)", panel.quantity, panel.unit)
        };
        finish(
            &mut chart, panel, &curves, x_desc, label, 1.0, &log_tick, None,
        )
    } else {
        let (lo, hi) = curves
            .iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.1), b.max(p.1))
            });
        let (lo, hi) = if lo.is_finite() {
            (lo, hi)
        } else {
            (-1.0, 1.0)
        };
        let span = hi - lo;
        let big = lo.abs().max(hi.abs());
        let pad = if span > 1e-12 * big && span > 0.0 {
            0.06 * span
        } else if big > 0.0 {
            0.1 * big
        } else {
            1.0
        };
        let (lo, hi) = (lo - pad, hi + pad);
        // The scale follows the padded range, so the top tick stays within [1, 1000).
        let exponent = axis_exponent(lo.abs().max(hi.abs()));
        let scale = 10f64.powi(-exponent);
        let (lo, hi) = (lo * scale, hi * scale);
        let mut chart = builder().build_cartesian_2d(x0..x1, lo..hi)?;
        let label = y_label(&panel.quantity, &panel.unit, exponent);
        let zero = (lo < 0.0 && hi > 0.0).then_some(0.0);
        finish(
            &mut chart,
            panel,
            &curves,
            x_desc,
            label,
            scale,
            &|v: &f64| tick(*v),
            zero,
        )
    }
}

/// On a logarithmic axis the range goes down to the smallest positive value, but not
/// below this fraction of the largest; smaller values (zeros, round-off) are drawn there.
pub const LOG_FLOOR: f64 = 1e-8;

/// Tick text on a logarithmic axis: `10ᵏ` at powers of ten, `2·10ᵏ`, `5·10ᵏ` otherwise.
pub fn log_tick(v: &f64) -> String {
    if !(v.is_finite() && *v > 0.0) {
        return String::new();
    }
    let k = v.log10().floor();
    let m = v / 10f64.powf(k);
    let k = k as i32;
    if (m - 1.0).abs() < 1e-6 {
        format!("10{}", superscript(k))
    } else if (m.round() - m).abs() < 1e-6 {
        format!("{}·10{}", m.round() as i64, superscript(k))
    } else {
        String::new()
    }
}

#[allow(clippy::too_many_arguments)]
fn finish<DB: DrawingBackend, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, Y>>,
    panel: &Panel,
    curves: &[Vec<(f64, f64)>],
    x_desc: bool,
    y_desc: String,
    scale: f64,
    y_format: &dyn Fn(&f64) -> String,
    zero: Option<f64>,
) -> Result<(), Box<dyn std::error::Error + 'static>>
where
    DB::ErrorType: 'static,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let x_fmt = |v: &f64| tick(*v);
    let mut mesh = chart.configure_mesh();
    if x_desc {
        mesh.x_desc(&panel.axis.label);
    }
    mesh.y_desc(y_desc)
        .x_labels(9)
        .y_labels(6)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(y_format)
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 13))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(TRANSPARENT)
        .draw()?;
    let xr = chart.x_range();
    let yr = chart.y_range();
    if let Some(z) = zero {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(xr.start, z), (xr.end, z)],
            ShapeStyle::from(&BLACK.mix(0.35)).stroke_width(1),
        )))?;
    }
    for &m in &panel.markers_s {
        let x = panel.axis.map(m);
        if x > xr.start && x < xr.end {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(x, yr.start), (x, yr.end)],
                ShapeStyle::from(&MARKER).stroke_width(1),
            )))?;
        }
    }
    for (curve, pts) in panel.curves.iter().zip(curves) {
        let style = ShapeStyle::from(&rgb(curve.style)).stroke_width(curve.style.width);
        // Consecutive points on the same pixel are written once.
        let mut last_px: Option<(i32, i32)> = None;
        let mut shown = Vec::with_capacity(pts.len());
        for &(t, y) in pts {
            let p = (panel.axis.map(t), y * scale);
            let px = chart.backend_coord(&p);
            if last_px != Some(px) {
                shown.push(p);
                last_px = Some(px);
            }
        }
        chart.draw_series(LineSeries::new(shown, style))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_the_peak() {
        let pts: Vec<(f64, f64)> = (0..10_000)
            .map(|i| (i as f64 * 1e-4, if i == 5_000 { 7.0 } else { 0.0 }))
            .collect();
        let d = decimate(&pts, 0.0, 1.0, 100);
        assert!(d.len() <= 200);
        assert!(d.iter().any(|p| p.1 == 7.0));
    }

    #[test]
    fn clip_interpolates_the_edges() {
        let c = clip(&[(0.0, 0.0), (1.0, 10.0), (2.0, 20.0)], 0.5, 1.5);
        assert_eq!(c, vec![(0.5, 5.0), (1.0, 10.0), (1.5, 15.0)]);
    }

    #[test]
    fn ticks_and_scales_are_short_and_fixed() {
        assert_eq!(tick(0.30000000000000004), "0.3");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(150.0), "150");
        assert_eq!(axis_exponent(1.5e5), 3);
        assert_eq!(axis_exponent(2.0e-3), -3);
        assert_eq!(axis_exponent(5.0e-5), -6);
        assert_eq!(axis_exponent(0.5), 0);
        assert_eq!(y_label("F_d,y", "N", 3), "F_d,y (10³ N)");
        assert_eq!(y_label("e_ω,x", "rev/s", -3), "e_ω,x (10⁻³ rev/s)");
    }

    #[test]
    fn unwrap_removes_the_360_jumps() {
        assert_eq!(
            unwrap_deg(&[170.0, 179.0, -179.0, -170.0]),
            vec![170.0, 179.0, 181.0, 190.0]
        );
    }

    #[test]
    fn step_curve_holds_the_value_before_a_jump() {
        let s = Series::with_jumps(
            vec![0.0, 1.0, 2.0],
            vec![0.0, 0.0, 5.0],
            vec![false, false, true],
        )
        .unwrap();
        let c = Curve::from_series("x", REFERENCE, &s);
        assert_eq!(
            c.points,
            vec![(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (2.0, 5.0)]
        );
    }

    #[test]
    fn svg_is_deterministic_and_labelled() {
        let t: Vec<f64> = (0..500).map(|i| i as f64 * 0.002).collect();
        let y: Vec<f64> = t.iter().map(|x| x.sin() * 3e-3).collect();
        let y2: Vec<f64> = y.iter().map(|v| v * 1.01).collect();
        let figure = Figure {
            title: "test figure".into(),
            note: Some("a note".into()),
            panels: vec![Panel::new(
                "x component",
                "e_ω,x",
                "rev/s",
                vec![
                    Curve::new("coupled", COUPLED, &t, &y),
                    Curve::new("reference", REFERENCE, &t, &y2),
                ],
            )],
        };
        let a = svg(&figure).unwrap();
        let b = svg(&figure.clone()).unwrap();
        assert_eq!(a, b);
        for needle in [
            "test figure",
            "a note",
            "x component",
            "e_ω,x (10⁻³ rev/s)",
            "t (s)",
            "coupled",
            "reference",
        ] {
            assert!(a.contains(needle), "{needle}");
        }
    }
}
