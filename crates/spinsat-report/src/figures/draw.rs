//! Drawing a [`Figure`] as SVG with plotters.

use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor;

use super::axis::{LOG_FLOOR, axis_exponent, clip, decimate, log_tick, tick, y_label};
use super::{
    BUCKETS, Curve, Figure, FigureError, LEGEND_HEIGHT, MARKER, NOTE_HEIGHT, PANEL_HEIGHT, Panel,
    Style, TITLE_HEIGHT, WIDTH,
};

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
