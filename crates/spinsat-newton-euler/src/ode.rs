//! Integrators for hybrid (switching) systems: fixed-step classical RK4 and the adaptive
//! Dormand–Prince 5(4) pair with its 4th-order continuous extension, both with event
//! location.
//!
//! Written here rather than taken from a crate because the models need three things
//! together that the maintained ODE crates do not offer with explicit methods: (1) hard
//! stops at scheduled instants (releases) where the system changes its degrees of
//! freedom, (2) located state events (a tie tightening or slackening) at which the step is
//! ended and the method restarted, and (3) dense output onto an output grid that grows
//! while integrating (extra rows after every event).
//!
//! An event is a switching function that leaves the positive side: every switching
//! function a [`HybridSystem`] reports is ≥ 0 while its current mode is consistent. When
//! one is negative at the end of an accepted step, the instant where it crosses zero is
//! found on the step's interpolant (Illinois regula falsi), the step is redone to end
//! exactly there, the system is told ([`HybridSystem::apply_event`]) and integration
//! restarts. No step straddles an event or a scheduled stop.

// Stage loops index several parallel arrays at once; iterator zips would hide the
// tableau.
#![allow(clippy::needless_range_loop)]

use crate::SimError;

/// Most located events one integration may have before it is declared chattering.
pub const MAX_EVENTS: usize = 1000;

/// A system of first-order ODEs with switching modes.
pub trait HybridSystem {
    /// Number of state components.
    fn dim(&self) -> usize;
    /// ẏ = f(t, y) in the current mode.
    fn deriv(&mut self, t: f64, y: &[f64], dy: &mut [f64]);
    /// Number of switching functions.
    fn n_switches(&self) -> usize {
        0
    }
    /// Switching functions: each ≥ 0 while the current mode holds; a zero crossing to
    /// negative is an event.
    fn switches(&mut self, _t: f64, _y: &[f64], _g: &mut [f64]) {}
    /// Switching function `i` crossed zero at `t`: change the mode (the state may be
    /// adjusted too).
    fn apply_event(&mut self, _t: f64, _y: &mut [f64], _i: usize) {}
    /// Project the state back onto its manifold after an accepted step (unit
    /// quaternions); returns the largest correction made (max ||q| − 1|).
    fn project(&self, _y: &mut [f64]) -> f64 {
        0.0
    }
    /// Check an accepted state: NaN or divergence is an error naming the time and body.
    fn check(&self, t: f64, y: &[f64]) -> Result<(), SimError>;
}

/// Which method integrates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Classical 4th-order Runge–Kutta with a fixed step (shortened only to land on a
    /// stop or an event).
    Rk4 {
        /// Step, s.
        step_s: f64,
    },
    /// Dormand–Prince 5(4), adaptive, error per component ≤ atol + rtol·|y|.
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step, s.
        max_step_s: f64,
    },
}

/// Work counters of one integration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (adaptive only).
    pub rejected: usize,
    /// Derivative evaluations.
    pub evals: usize,
    /// Located state events.
    pub events: usize,
    /// Largest ||q| − 1| corrected by the projection after a step.
    pub max_quaternion_drift: f64,
}

/// Called with (t, y) for every requested output instant; `y` is the state at t (after
/// any event at t).
pub trait Output<S> {
    /// Next requested output time after the ones already served, if any.
    fn next_time(&self) -> Option<f64>;
    /// Record the sample at the current next time; `sys` is in the mode that holds at t.
    fn record(&mut self, sys: &mut S, t: f64, y: &[f64]) -> Result<(), SimError>;
    /// An event happened at `t`: the output may schedule extra instants after it.
    fn on_event(&mut self, _t: f64) {}
}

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
struct Work {
    k: [Vec<f64>; 7],
    ytmp: Vec<f64>,
    y1: Vec<f64>,
    /// Interpolant coefficients of the last step (5 vectors for Dopri5; Hermite uses 4).
    cont: [Vec<f64>; 5],
    g0: Vec<f64>,
    g1: Vec<f64>,
}

impl Work {
    fn new(n: usize, m: usize) -> Work {
        let v = || vec![0.0; n];
        Work {
            k: [v(), v(), v(), v(), v(), v(), v()],
            ytmp: v(),
            y1: v(),
            cont: [v(), v(), v(), v(), v()],
            g0: vec![0.0; m],
            g1: vec![0.0; m],
        }
    }
}

/// Interpolant of the last step over [t0, t0 + h].
#[derive(Clone, Copy, PartialEq)]
enum Interp {
    Dopri,
    Hermite,
}

fn interpolate(w: &Work, kind: Interp, t0: f64, h: f64, t: f64, out: &mut [f64]) {
    let s = ((t - t0) / h).clamp(0.0, 1.0);
    let s1 = 1.0 - s;
    let c = &w.cont;
    match kind {
        Interp::Dopri => {
            for i in 0..out.len() {
                out[i] = c[0][i] + s * (c[1][i] + s1 * (c[2][i] + s * (c[3][i] + s1 * c[4][i])));
            }
        }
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
fn rk4_step<S: HybridSystem>(sys: &mut S, w: &mut Work, t: f64, y: &[f64], h: f64) {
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
fn dopri_step<S: HybridSystem>(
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
    for i in 0..n {
        let e = h
            * (E1 * w.k[0][i]
                + E3 * w.k[2][i]
                + E4 * w.k[3][i]
                + E5 * w.k[4][i]
                + E6 * w.k[5][i]
                + E7 * w.k[6][i]);
        let sc = atol + rtol * y[i].abs().max(w.y1[i].abs());
        err2 += (e / sc) * (e / sc);
    }
    (err2 / n as f64).sqrt()
}

fn dopri_dense(w: &mut Work, y: &[f64], h: f64) {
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

fn hermite_dense(w: &mut Work, y: &[f64], h: f64, f1: &[f64]) {
    for i in 0..y.len() {
        w.cont[0][i] = y[i];
        w.cont[1][i] = w.y1[i];
        w.cont[2][i] = h * w.k[0][i];
        w.cont[3][i] = h * f1[i];
    }
}

/// Integrate `sys` from `t0` to `t_end` starting at `y`, stopping exactly at each of
/// `stops` (sorted; the callback `at_stop` may change the system there) and serving
/// `out`. `y` holds the final state on return.
#[allow(clippy::too_many_arguments)]
pub fn integrate<S: HybridSystem, O: Output<S>>(
    sys: &mut S,
    method: Method,
    t0: f64,
    t_end: f64,
    y: &mut [f64],
    stops: &[f64],
    at_stop: &mut dyn FnMut(&mut S, f64, &mut [f64]),
    out: &mut O,
) -> Result<Stats, SimError> {
    let n = sys.dim();
    let m = sys.n_switches();
    let mut w = Work::new(n, m);
    let mut stats = Stats::default();
    let mut t = t0;
    let mut f1 = vec![0.0; n];
    let mut yint = vec![0.0; n];
    let mut groot = vec![0.0; m];
    let mut h_adapt = 0.0;
    // Events located with (almost) no time between them: a mode that is inconsistent on
    // both sides of a switch (chattering, Zeno). Bounded, so a bad model fails instead
    // of looping.
    let mut zero_length_events = 0usize;

    // Scheduled stops strictly inside (t0, t_end], then t_end.
    let mut targets: Vec<f64> = stops
        .iter()
        .copied()
        .filter(|&s| s > t0 && s < t_end)
        .collect();
    targets.push(t_end);

    // Stops at t0 itself are applied before anything else.
    for &s in stops.iter().filter(|&&s| s <= t0) {
        at_stop(sys, s, y);
        out.on_event(s);
    }
    stats.max_quaternion_drift = sys.project(y);
    emit_until(sys, out, &mut yint, t, y, &w, Interp::Hermite, t, 0.0, true)?;

    for &target in &targets {
        sys.deriv(t, y, &mut w.k[0]);
        stats.evals += 1;
        if let Method::Dopri5 { rtol, atol, .. } = method {
            h_adapt = initial_step(sys, &mut w, t, y, rtol, atol, &mut stats);
        }
        while t < target {
            let remaining = target - t;
            // --- one accepted step from t to t + h -------------------------------------
            let (h, kind) = match method {
                Method::Rk4 { step_s } => {
                    let mut h = step_s.min(remaining);
                    if remaining - h < 1e-9 * step_s {
                        h = remaining;
                    }
                    rk4_step(sys, &mut w, t, y, h);
                    sys.deriv(t + h, &w.y1, &mut f1);
                    stats.evals += 4;
                    hermite_dense(&mut w, y, h, &f1);
                    (h, Interp::Hermite)
                }
                Method::Dopri5 {
                    rtol,
                    atol,
                    max_step_s,
                } => {
                    let mut h = h_adapt.min(max_step_s).min(remaining);
                    if remaining - h < 1e-9 * h {
                        h = remaining;
                    }
                    loop {
                        let err = dopri_step(sys, &mut w, t, y, h, rtol, atol);
                        stats.evals += 6;
                        let fac = if err == 0.0 {
                            5.0
                        } else {
                            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
                        };
                        if err <= 1.0 {
                            h_adapt = h * fac;
                            break;
                        }
                        if !err.is_finite() {
                            h *= 0.1;
                        } else {
                            h *= fac.min(1.0);
                        }
                        stats.rejected += 1;
                        if h < 1e-14 * t.abs().max(1.0) {
                            sys.check(t, &w.y1)?;
                            return Err(SimError::StepTooSmall { t_s: t, h_s: h });
                        }
                    }
                    dopri_dense(&mut w, y, h);
                    f1.copy_from_slice(&w.k[6]);
                    (h, Interp::Dopri)
                }
            };

            // --- event location ------------------------------------------------------
            let mut t_new = t + h;
            let mut event: Option<usize> = None;
            if m > 0 {
                sys.switches(t_new, &w.y1, &mut w.g1);
                if w.g1.iter().any(|&g| g < 0.0) {
                    sys.switches(t, y, &mut w.g0);
                    // Earliest root among the crossed functions, on the interpolant.
                    let mut best = (f64::INFINITY, usize::MAX);
                    for i in 0..m {
                        if w.g1[i] >= 0.0 {
                            continue;
                        }
                        let tr = locate_root(sys, &mut w, &mut yint, &mut groot, kind, t, h, i);
                        if tr < best.0 {
                            best = (tr, i);
                        }
                    }
                    let (t_ev, i_ev) = (best.0.min(t_new), best.1);
                    event = Some(i_ev);
                    if t_ev < t_new {
                        // Redo the step so that it ends exactly at the event.
                        let h_ev = t_ev - t;
                        match method {
                            Method::Rk4 { .. } => {
                                rk4_step(sys, &mut w, t, y, h_ev);
                                sys.deriv(t_ev, &w.y1, &mut f1);
                                stats.evals += 4;
                                hermite_dense(&mut w, y, h_ev, &f1);
                            }
                            Method::Dopri5 { rtol, atol, .. } => {
                                let _ = dopri_step(sys, &mut w, t, y, h_ev, rtol, atol);
                                stats.evals += 6;
                                dopri_dense(&mut w, y, h_ev);
                            }
                        }
                        t_new = t_ev;
                        emit_until(sys, out, &mut yint, t, y, &w, kind, t_new, h_ev, false)?;
                    } else {
                        emit_until(sys, out, &mut yint, t, y, &w, kind, t_new, h, false)?;
                    }
                } else {
                    emit_until(sys, out, &mut yint, t, y, &w, kind, t_new, h, false)?;
                }
            } else {
                emit_until(sys, out, &mut yint, t, y, &w, kind, t_new, h, false)?;
            }

            // --- accept ---------------------------------------------------------------
            let h_taken = t_new - t;
            y.copy_from_slice(&w.y1);
            let drift = sys.project(y);
            stats.max_quaternion_drift = stats.max_quaternion_drift.max(drift);
            t = if (target - t_new).abs() <= 1e-12 * target.abs().max(1.0) {
                target
            } else {
                t_new
            };
            stats.steps += 1;
            sys.check(t, y)?;
            if let Some(i) = event {
                // Events closer than a nanosecond, many in a row, or more than
                // MAX_EVENTS in all: no physical pulse of these models is that short, and
                // the paper's cases have 15 events.
                if h_taken <= 1e-9 {
                    zero_length_events += 1;
                } else {
                    zero_length_events = 0;
                }
                if zero_length_events > 16 || stats.events >= MAX_EVENTS {
                    return Err(SimError::Chattering { t_s: t, switch: i });
                }
                sys.apply_event(t, y, i);
                stats.events += 1;
                out.on_event(t);
            }
            if t >= target {
                break;
            }
            if event.is_some() {
                sys.deriv(t, y, &mut w.k[0]);
                stats.evals += 1;
                if let Method::Dopri5 { rtol, atol, .. } = method {
                    h_adapt = initial_step(sys, &mut w, t, y, rtol, atol, &mut stats);
                }
            } else {
                // FSAL: f at the new point is already known.
                // (The projection moved y by O(1e-16); f at the unprojected point stands.)
                w.k[0].copy_from_slice(&f1);
            }
            emit_until(sys, out, &mut yint, t, y, &w, kind, t, 0.0, true)?;
        }
        if target < t_end {
            at_stop(sys, target, y);
            out.on_event(target);
        }
        emit_until(sys, out, &mut yint, t, y, &w, Interp::Hermite, t, 0.0, true)?;
    }
    Ok(stats)
}

/// Serve every output instant ≤ t1: those strictly inside the last step from its
/// interpolant, those at t1 (within round-off) from the current state `y1` (after any
/// event at t1) when `at_end` is set.
#[allow(clippy::too_many_arguments)]
fn emit_until<S, O: Output<S>>(
    sys: &mut S,
    out: &mut O,
    yint: &mut [f64],
    t0: f64,
    y_end: &[f64],
    w: &Work,
    kind: Interp,
    t1: f64,
    h: f64,
    at_end: bool,
) -> Result<(), SimError> {
    let eps = 1e-12 * t1.abs().max(1.0);
    while let Some(tn) = out.next_time() {
        if tn < t1 - eps && h > 0.0 {
            interpolate(w, kind, t0, h, tn, yint);
            out.record(sys, tn, yint)?;
        } else if at_end && tn <= t1 + eps {
            out.record(sys, tn, y_end)?;
        } else {
            break;
        }
    }
    Ok(())
}

/// Illinois regula falsi for the first zero of switching function `i` on the step's
/// interpolant; returns the event time.
#[allow(clippy::too_many_arguments)]
fn locate_root<S: HybridSystem>(
    sys: &mut S,
    w: &mut Work,
    yint: &mut [f64],
    g: &mut [f64],
    kind: Interp,
    t0: f64,
    h: f64,
    i: usize,
) -> f64 {
    let mut eval = |sys: &mut S, w: &Work, t: f64| {
        interpolate(w, kind, t0, h, t, yint);
        sys.switches(t, yint, g);
        g[i]
    };
    let (mut a, mut b) = (t0, t0 + h);
    let mut ga = w.g0[i].max(0.0);
    let mut gb = w.g1[i];
    if ga == 0.0 {
        // The function sits on zero at the step start (the previous event): search from
        // just after it.
        ga = f64::MIN_POSITIVE;
    }
    let mut side = 0;
    for _ in 0..200 {
        if (b - a) <= 1e-15 * b.abs().max(1.0) {
            break;
        }
        let c = (a * gb - b * ga) / (gb - ga);
        let c = if c.is_finite() && c > a && c < b {
            c
        } else {
            0.5 * (a + b)
        };
        let gc = eval(sys, w, c);
        if gc < 0.0 {
            b = c;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    b
}

/// Hairer's starting step heuristic (Solving ODEs I, II.4), using k[0] = f(t, y).
fn initial_step<S: HybridSystem>(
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
