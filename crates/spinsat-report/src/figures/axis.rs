//! Axis arithmetic and point reduction: tick labels, power-of-ten exponents, unwrapping,
//! clipping and min–max decimation.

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
