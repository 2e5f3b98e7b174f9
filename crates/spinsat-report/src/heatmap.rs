//! A heat map of one metric over a 2-D sweep (plotters, SVG backend): one cell per grid
//! point, coloured on a perceptually uniform scale (viridis anchors, interpolated), a
//! colour bar with its unit, grey where a point has no value. Deterministic like every
//! figure: integer pixels, tick labels through [`figures::tick`](crate::figures::tick).

use plotters::prelude::*;
use plotters::style::text_anchor;

use crate::figures::{FigureError, axis_exponent, tick, y_label};

/// The data of a heat map.
#[derive(Clone, Debug, PartialEq)]
pub struct HeatMap {
    /// Title at the top.
    pub title: String,
    /// The x axis (the sweep's first axis): label and values (monotonic).
    pub x: (String, Vec<f64>),
    /// The y axis (the second axis).
    pub y: (String, Vec<f64>),
    /// The metric's name and unit.
    pub quantity: (String, String),
    /// Values, x outermost: `z[i * y.len() + j]` at (x[i], y[j]); `None`: no value.
    pub z: Vec<Option<f64>>,
}

/// Viridis at five anchors (sRGB).
const VIRIDIS: [(f64, f64, f64); 5] = [
    (68.0, 1.0, 84.0),
    (59.0, 82.0, 139.0),
    (33.0, 145.0, 140.0),
    (94.0, 201.0, 98.0),
    (253.0, 231.0, 37.0),
];

/// The colour of `s` ∈ [0, 1] on the scale.
pub fn colour(s: f64) -> RGBColor {
    let s = if s.is_finite() {
        s.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = s * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Cell edges of a monotonic axis: midpoints between neighbours, half a spacing beyond
/// the ends.
fn edges(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    if n == 1 {
        return vec![v[0] - 0.5, v[0] + 0.5];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(v[0] - 0.5 * (v[1] - v[0]));
    for i in 0..n - 1 {
        e.push(0.5 * (v[i] + v[i + 1]));
    }
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

/// Draws the heat map as an SVG document.
pub fn svg(h: &HeatMap) -> Result<String, FigureError> {
    let err = |e: &dyn std::fmt::Display| FigureError {
        title: h.title.clone(),
        message: e.to_string(),
    };
    let (nx, ny) = (h.x.1.len(), h.y.1.len());
    if nx == 0 || ny == 0 || h.z.len() != nx * ny {
        return Err(err(&format!("{} values for a {nx} × {ny} grid", h.z.len())));
    }
    let (lo, hi) =
        h.z.iter()
            .flatten()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let span = if hi > lo { hi - lo } else { 1.0 };
    let (ex, ey) = (edges(&h.x.1), edges(&h.y.1));
    let (x0, x1) = (ex[0].min(ex[nx]), ex[0].max(ex[nx]));
    let (y0, y1) = (ey[0].min(ey[ny]), ey[0].max(ey[ny]));
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (820, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (plot, bar) = root.split_horizontally(700);
        let mut chart = ChartBuilder::on(&plot)
            .caption(&h.title, ("sans-serif", 17))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        let fmt = |v: &f64| tick(*v);
        chart
            .configure_mesh()
            .x_desc(&h.x.0)
            .y_desc(&h.y.0)
            .x_label_formatter(&fmt)
            .y_label_formatter(&fmt)
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 13))
            .disable_mesh()
            .draw()
            .map_err(|e| err(&e))?;
        let cells = (0..nx).flat_map(|i| (0..ny).map(move |j| (i, j)));
        chart
            .draw_series(cells.map(|(i, j)| {
                let c = match h.z[i * ny + j] {
                    Some(v) if v.is_finite() => colour((v - lo) / span),
                    _ => RGBColor(200, 200, 200),
                };
                Rectangle::new([(ex[i], ey[j]), (ex[i + 1], ey[j + 1])], c.filled())
            }))
            .map_err(|e| err(&e))?;
        // Colour bar: 100 bands from the smallest value (bottom) to the largest.
        let exponent = axis_exponent(lo.abs().max(hi.abs()));
        let scale = 10f64.powi(-exponent);
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(40)
            .margin_bottom(50)
            .margin_right(8)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, lo * scale..(lo + span) * scale)
            .map_err(|e| err(&e))?;
        cb.configure_mesh()
            .disable_x_axis()
            .disable_mesh()
            .y_label_formatter(&fmt)
            .label_style(("sans-serif", 11))
            .draw()
            .map_err(|e| err(&e))?;
        cb.draw_series((0..100).map(|k| {
            let (a, b) = (k as f64 / 100.0, (k + 1) as f64 / 100.0);
            Rectangle::new(
                [
                    (0.0, (lo + a * span) * scale),
                    (1.0, (lo + b * span) * scale),
                ],
                colour(a).filled(),
            )
        }))
        .map_err(|e| err(&e))?;
        let label = y_label(&h.quantity.0, &h.quantity.1, exponent);
        let style = ("sans-serif", 12)
            .into_font()
            .color(&BLACK)
            .pos(text_anchor::Pos::new(
                text_anchor::HPos::Center,
                text_anchor::VPos::Top,
            ));
        bar.draw(&Text::new(label, (60, 14), style))
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heat_map_is_deterministic_and_labelled() {
        let h = HeatMap {
            title: "peak ‖F_d‖".into(),
            x: ("interval_s (s)".into(), vec![0.0, 0.1, 0.2]),
            y: ("damping_per_s (1/s)".into(), vec![10.0, 20.0]),
            quantity: ("peak ‖F_d‖".into(), "N".into()),
            z: vec![Some(1.0), Some(2.0), Some(3.0), None, Some(5.0), Some(6.0)],
        };
        let a = svg(&h).unwrap();
        assert_eq!(a, svg(&h.clone()).unwrap());
        for needle in ["peak ‖F_d‖", "interval_s (s)", "damping_per_s (1/s)", "N"] {
            assert!(a.contains(needle), "{needle}");
        }
        // The lowest and highest cells take the ends of the scale; a missing one is grey.
        for c in [colour(0.0), colour(1.0), RGBColor(200, 200, 200)] {
            let hex = format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2);
            assert!(a.contains(&hex), "{hex} missing");
        }
        let mut bad = h;
        bad.z.pop();
        assert!(svg(&bad).is_err());
    }
}
