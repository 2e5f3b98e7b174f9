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

mod axis;
mod draw;

use plotters::prelude::RGBColor;

use spinsat_compare::Series;

pub use axis::{LOG_FLOOR, axis_exponent, clip, decimate, log_tick, tick, unwrap_deg, y_label};
pub use draw::svg;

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
