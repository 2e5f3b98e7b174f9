//! The methods' arithmetic: the Dormand–Prince 5(4) tableau with Shampine's continuous
//! extension, classical RK4 with cubic Hermite dense output, and the starting step.

// Stage loops index several parallel arrays at once; iterator zips would hide the
// tableau.
#![allow(clippy::needless_range_loop)]

use super::{HybridSystem, Stats};

// Dormand–Prince 5(4) tableau (Hairer, Nørsett & Wanner, Solving ODEs I, Table 5.2).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Shampine's continuous extension (Hairer's `contd5`).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Scratch space of one integration, allocated once.
pub(super) struct Work {
    pub(super) k: [Vec<f64>; 7],
    pub(super) ytmp: Vec<f64>,
    pub(super) y1: Vec<f64>,
    /// Interpolant coefficients of the last step (5 vectors for Dopri5; Radau and
    /// Hermite use 4).
    pub(super) cont: [Vec<f64>; 5],
    pub(super) g0: Vec<f64>,
    pub(super) g1: Vec<f64>,
    /// The component with the largest scaled error of the last adaptive step.
    pub(super) worst: usize,
}

impl Work {
    pub(super) fn new(n: usize, m: usize) -> Work {
        let v = || vec![0.0; n];
        Work {
            k: [v(), v(), v(), v(), v(), v(), v()],
            ytmp: v(),
            y1: v(),
            cont: [v(), v(), v(), v(), v()],
            g0: vec![0.0; m],
            g1: vec![0.0; m],
            worst: 0,
        }
    }
}

/// Interpolant of the last step over [t0, t0 + h].
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Interp {
    Dopri,
    Hermite,
    /// Radau IIA's collocation polynomial (cont[0..4], about the step's end).
    Radau,
}

pub(super) fn interpolate(w: &Work, kind: Interp, t0: f64, h: f64, t: f64, out: &mut [f64]) {
    let s = ((t - t0) / h).clamp(0.0, 1.0);
    let s1 = 1.0 - s;
    let c = &w.cont;
    match kind {
        Interp::Dopri => {
            for i in 0..out.len() {
                out[i] = c[0][i] + s * (c[1][i] + s1 * (c[2][i] + s * (c[3][i] + s1 * c[4][i])));
            }
        }
        Interp::Radau => super::radau::interpolate(w, t0, h, t, out),
        Interp::Hermite => {
            // Cubic Hermite from y0, y1, h f0, h f1 (cont[0..4]).
            let h00 = (1.0 + 2.0 * s) * s1 * s1;
            let h10 = s * s1 * s1;
            let h01 = s * s * (3.0 - 2.0 * s);
            let h11 = -s * s * s1;
            for i in 0..out.len() {
                out[i] = h00 * c[0][i] + h10 * c[2][i] + h01 * c[1][i] + h11 * c[3][i];
            }
        }
    }
}

/// One classical RK4 step from (t, y) with k[0] = f(t, y) given; result in w.y1.
pub(super) fn rk4_step<S: HybridSystem>(sys: &mut S, w: &mut Work, t: f64, y: &[f64], h: f64) {
    let n = y.len();
    for i in 0..n {
        w.ytmp[i] = y[i] + 0.5 * h * w.k[0][i];
    }
    sys.deriv(t + 0.5 * h, &w.ytmp, &mut w.k[1]);
    for i in 0..n {
        w.ytmp[i] = y[i] + 0.5 * h * w.k[1][i];
    }
    sys.deriv(t + 0.5 * h, &w.ytmp, &mut w.k[2]);
    for i in 0..n {
        w.ytmp[i] = y[i] + h * w.k[2][i];
    }
    sys.deriv(t + h, &w.ytmp, &mut w.k[3]);
    for i in 0..n {
        w.y1[i] = y[i] + h / 6.0 * (w.k[0][i] + 2.0 * (w.k[1][i] + w.k[2][i]) + w.k[3][i]);
    }
}

/// One Dormand–Prince step with k[0] = f(t, y) given; result in w.y1, k[6] = f(t+h, y1).
/// Returns the scaled RMS error estimate.
pub(super) fn dopri_step<S: HybridSystem>(
    sys: &mut S,
    w: &mut Work,
    t: f64,
    y: &[f64],
    h: f64,
    rtol: f64,
    atol: f64,
) -> f64 {
    let n = y.len();
    macro_rules! stage {
        ($dst:expr, $c:expr, $( ($a:expr, $j:expr) ),+) => {{
            for i in 0..n {
                w.ytmp[i] = y[i] + h * (0.0 $( + $a * w.k[$j][i] )+);
            }
            let (head, tail) = w.k.split_at_mut($dst);
            let _ = head;
            sys.deriv(t + $c * h, &w.ytmp, &mut tail[0]);
        }};
    }
    stage!(1, C2, (A21, 0));
    stage!(2, C3, (A31, 0), (A32, 1));
    stage!(3, C4, (A41, 0), (A42, 1), (A43, 2));
    stage!(4, C5, (A51, 0), (A52, 1), (A53, 2), (A54, 3));
    stage!(5, 1.0, (A61, 0), (A62, 1), (A63, 2), (A64, 3), (A65, 4));
    for i in 0..n {
        w.y1[i] = y[i]
            + h * (A71 * w.k[0][i]
                + A73 * w.k[2][i]
                + A74 * w.k[3][i]
                + A75 * w.k[4][i]
                + A76 * w.k[5][i]);
    }
    let (head, tail) = w.k.split_at_mut(6);
    let _ = head;
    sys.deriv(t + h, &w.y1, &mut tail[0]);
    let mut err2 = 0.0;
    let mut worst = (0.0, 0);
    for i in 0..n {
        let e = h
            * (E1 * w.k[0][i]
                + E3 * w.k[2][i]
                + E4 * w.k[3][i]
                + E5 * w.k[4][i]
                + E6 * w.k[5][i]
                + E7 * w.k[6][i]);
        let sc = atol + rtol * y[i].abs().max(w.y1[i].abs());
        let r = (e / sc) * (e / sc);
        err2 += r;
        // A NaN error is the worst of all.
        if r.is_nan() || r > worst.0 {
            worst = (r, i);
        }
    }
    w.worst = worst.1;
    (err2 / n as f64).sqrt()
}

pub(super) fn dopri_dense(w: &mut Work, y: &[f64], h: f64) {
    for i in 0..y.len() {
        let dy = w.y1[i] - y[i];
        let bspl = h * w.k[0][i] - dy;
        w.cont[0][i] = y[i];
        w.cont[1][i] = dy;
        w.cont[2][i] = bspl;
        w.cont[3][i] = dy - h * w.k[6][i] - bspl;
        w.cont[4][i] = h
            * (D1 * w.k[0][i]
                + D3 * w.k[2][i]
                + D4 * w.k[3][i]
                + D5 * w.k[4][i]
                + D6 * w.k[5][i]
                + D7 * w.k[6][i]);
    }
}

pub(super) fn hermite_dense(w: &mut Work, y: &[f64], h: f64, f1: &[f64]) {
    for i in 0..y.len() {
        w.cont[0][i] = y[i];
        w.cont[1][i] = w.y1[i];
        w.cont[2][i] = h * w.k[0][i];
        w.cont[3][i] = h * f1[i];
    }
}

/// Integrate `sys` from `t0` to `t_end` starting at `y`, stopping exactly at each of
/// Hairer's starting step heuristic (Solving ODEs I, II.4), using k[0] = f(t, y).
pub(super) fn initial_step<S: HybridSystem>(
    sys: &mut S,
    w: &mut Work,
    t: f64,
    y: &[f64],
    rtol: f64,
    atol: f64,
    stats: &mut Stats,
) -> f64 {
    let n = y.len();
    let sc = |i: usize| atol + rtol * y[i].abs();
    let d0 = (y
        .iter()
        .enumerate()
        .map(|(i, v)| (v / sc(i)).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    let d1 = (w.k[0]
        .iter()
        .enumerate()
        .map(|(i, v)| (v / sc(i)).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    for i in 0..n {
        w.ytmp[i] = y[i] + h0 * w.k[0][i];
    }
    let (head, tail) = w.k.split_at_mut(1);
    sys.deriv(t + h0, &w.ytmp, &mut tail[0]);
    stats.evals += 1;
    let d2 = (head[0]
        .iter()
        .zip(tail[0].iter())
        .enumerate()
        .map(|(i, (a, b))| ((b - a) / sc(i)).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt()
        / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    (100.0 * h0).min(h1)
}
