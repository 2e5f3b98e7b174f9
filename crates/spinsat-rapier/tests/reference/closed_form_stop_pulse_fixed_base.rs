//! Model E with the satellite held fixed (m0 = 1e12 kg, not spinning): each IPS moves only
//! radially, x = r − |ξ| (Δ = x·e_k, θ = 0, and the tie's stretch δ = x), and the motion is
//! piecewise linear — slack: m ẍ = −K_fr x − Ξ_fr ẋ; taut: also −T with T = k_stop x +
//! c_stop ẋ — so every phase has a closed form (2×2 matrix exponential), every event a
//! root of it, and every pulse's impulse ∫T dt = k∫x dt + c Δx with ∫x dt from the phase's
//! momentum balance. Oracle for the event location and the pulse resolution: the tightening
//! instant, the onset tension c_stop·ẋ (the peak), the impulse and the slackening instant,
//! each converging at first order in the pulse step; and, at the default settings, the
//! delivered trajectory itself: its row at every tightening and the tension recomputed
//! from its states at every row of the pulse.

use crate::common;

use nalgebra::UnitQuaternion;
use spinsat_rapier::{ReferenceSettings, simulate_detailed};
use spinsat_scenario::{Sample, Scenario};

const M: f64 = 2.0;

/// State (x, ẋ) after τ of m ẍ + c ẋ + k x = 0.
fn flow(k: f64, c: f64, x: f64, v: f64, tau: f64) -> (f64, f64) {
    // A = [[0, 1], [−k/m, −c/m]]: exp(Aτ) = e^{sτ}(C·I + S·(A − sI)).
    let (a21, a22) = (-k / M, -c / M);
    let s = 0.5 * a22;
    let det = -a21;
    let disc = s * s - det;
    let (cc, ss) = if disc > 0.0 {
        let d = disc.sqrt();
        ((d * tau).cosh(), (d * tau).sinh() / d)
    } else if disc < 0.0 {
        let d = (-disc).sqrt();
        ((d * tau).cos(), (d * tau).sin() / d)
    } else {
        (1.0, tau)
    };
    let e = (s * tau).exp();
    let xn = e * (cc * x + ss * (-s * x + v));
    let vn = e * (cc * v + ss * (a21 * x + (a22 - s) * v));
    (xn, vn)
}

/// First τ in (0, τ_max] with g(flow(τ)) > 0, by scanning then bisecting.
fn first_root(k: f64, c: f64, x: f64, v: f64, g: impl Fn(f64, f64) -> f64) -> f64 {
    let dt = 1e-6;
    let mut a = 0.0;
    let mut b = dt;
    while g(flow(k, c, x, v, b).0, flow(k, c, x, v, b).1) <= 0.0 {
        a = b;
        b += dt;
        assert!(b < 10.0, "no event");
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        let (xm, vm) = flow(k, c, x, v, m);
        if g(xm, vm) > 0.0 { b = m } else { a = m }
    }
    b
}

struct Pulse {
    t_tight_s: f64,
    t_slack_s: f64,
    impulse_n_s: f64,
    peak_n: f64,
    /// (x, ẋ) at the tightening.
    onset: (f64, f64),
}

impl Pulse {
    /// The stop tension τ after the tightening.
    fn tension_n(&self, scenario: &Scenario, tau: f64) -> f64 {
        let e = &scenario.expand;
        let (ks, cs) = (e.stop_stiffness_n_per_m, e.stop_damping_n_s_per_m);
        let (kt, ct) = (e.stiffness[(0, 0)] + ks, e.damping[(0, 0)] + cs);
        let (x, v) = flow(kt, ct, self.onset.0, self.onset.1, tau);
        ks * x + cs * v
    }
}

/// The stop tension of IPS k (0-based) recomputed from a row's states, if taut.
fn row_tension_n(scenario: &Scenario, k: usize, s: &Sample) -> f64 {
    let e = &scenario.expand;
    let (sat, ips) = (&s.bodies[0], &s.bodies[k + 1]);
    let q0 = UnitQuaternion::from_quaternion(sat.q);
    let a = scenario.expand_tie_point_m(k);
    let u = ips.r_m - (sat.r_m + q0 * a);
    let v_a = sat.v_m_s + q0 * sat.w_rad_s.cross(&a);
    let delta = u.norm() - e.tie_length_m;
    let rate = (u / u.norm()).dot(&(ips.v_m_s - v_a));
    e.stop_stiffness_n_per_m * delta + e.stop_damping_n_s_per_m * rate
}

fn closed_form(scenario: &Scenario) -> Pulse {
    let e = &scenario.expand;
    let (kf, cf) = (e.stiffness[(0, 0)], e.damping[(0, 0)]);
    let (ks, cs) = (e.stop_stiffness_n_per_m, e.stop_damping_n_s_per_m);
    let x0 = e.stowed_radius_m - e.anchor_radius_m;
    let t1 = first_root(kf, cf, x0, 0.0, |x, _| x);
    let (x1, v1) = flow(kf, cf, x0, 0.0, t1);
    let (kt, ct) = (kf + ks, cf + cs);
    let tau = first_root(kt, ct, x1, v1, |x, v| -(ks * x + cs * v));
    let (x2, v2) = flow(kt, ct, x1, v1, tau);
    let integral_x = -(M * (v2 - v1) + ct * (x2 - x1)) / kt;
    let peak_n = (0..=10_000)
        .map(|i| {
            let (x, v) = flow(kt, ct, x1, v1, tau * i as f64 / 1e4);
            ks * x + cs * v
        })
        .fold(f64::MIN, f64::max);
    Pulse {
        t_tight_s: t1,
        t_slack_s: t1 + tau,
        impulse_n_s: ks * integral_x + cs * (x2 - x1),
        peak_n,
        onset: (x1, v1),
    }
}

/// Worst relative errors (impulse, peak) and absolute (tightening instant, pulse duration)
/// over the three IPS' first pulses, at pulse refinement `refine` (a single run at 1e-5 s,
/// or the Richardson pair 1e-4 / 1e-5 s); then, of the delivered trajectory, the worst
/// error of the row at the tightening (s) and of the tension at the pulse rows (relative
/// to the peak).
fn errors(scenario: &Scenario, refine: usize, richardson: bool) -> [f64; 6] {
    let exact = closed_form(scenario);
    let case = common::short_case(scenario, "expand-te0.01", 0.27);
    let settings = ReferenceSettings {
        expand_pulse_refinement: refine,
        expand_richardson: richardson,
        ..Default::default()
    };
    let r = simulate_detailed(scenario, &case, &settings, &|_| {}).expect("runs");
    let releases = case.release_times_s(scenario.ips.count);
    let mut worst = [0.0f64; 6];
    let rows = &r.trajectory.samples;
    for k in 1..=scenario.ips.count {
        let p = r
            .pulses
            .iter()
            .find(|p| p.ips == k)
            .expect("a pulse per IPS");
        let t0 = releases[k - 1];
        worst[0] = worst[0].max(((p.impulse_n_s - exact.impulse_n_s) / exact.impulse_n_s).abs());
        worst[1] = worst[1].max(((p.peak_n - exact.peak_n) / exact.peak_n).abs());
        worst[2] = worst[2].max((p.t_start_s - t0 - exact.t_tight_s).abs());
        let duration = exact.t_slack_s - exact.t_tight_s;
        worst[3] = worst[3].max((p.t_end_s - p.t_start_s - duration).abs());
        // The delivered rows: one at the tightening (the first taut row), then the pulse.
        let on = t0 + exact.t_tight_s;
        let first = rows
            .iter()
            .position(|s| s.t_s >= on - 1e-6 && row_tension_n(scenario, k - 1, s) > 0.0)
            .expect("a taut row");
        worst[4] = worst[4].max((rows[first].t_s - on).abs());
        for s in rows
            .iter()
            .filter(|s| s.t_s >= p.t_start_s && s.t_s < p.t_end_s.min(t0 + exact.t_slack_s))
        {
            let d = row_tension_n(scenario, k - 1, s) - exact.tension_n(scenario, s.t_s - on);
            worst[5] = worst[5].max(d.abs() / exact.peak_n);
        }
    }
    worst
}

#[test]
fn closed_form_stop_pulse_fixed_base() {
    let scenario = common::paper_with(&[
        ("mass_kg = 150.0", "mass_kg = 1.0e12"),
        (
            "omega0_rad_s = [10.0, 0.03, 0.03]",
            "omega0_rad_s = [0.0, 0.0, 0.0]",
        ),
    ]);
    let exact = closed_form(&scenario);
    // Sanity of the oracle: ~1.4 m/s at tightening, c·v ≈ 4e4 N.
    assert!((0.2..0.25).contains(&exact.t_tight_s) && (3e4..5e4).contains(&exact.peak_n));
    let coarse = errors(&scenario, 100, false); // pulses at 1e-7 s
    let fine = errors(&scenario, 1000, false); // pulses at 1e-8 s
    let default = errors(&scenario, 1000, true); // the default: Richardson of 1e-4 and 1e-5 s
    // The slack flight is stepped at 1e-5 s in both: the tightening instant carries its
    // O(h) error (symplectic Euler's positions lag by about half a step: ≈ 0.7 h here).
    assert!(fine[2] < 1e-5, "tightening instant off by {:e} s", fine[2]);
    // Pulse quantities: first order in the pulse step, and within the bars at the default.
    for (name, i) in [("impulse", 0), ("duration", 3)] {
        let p = common::order(coarse[i], fine[i], 10.0);
        assert!(
            p > 0.7,
            "{name}: order {p} ({:e} → {:e})",
            coarse[i],
            fine[i]
        );
    }
    assert!(fine[0] < 1e-3, "impulse error {:e}", fine[0]);
    assert!(fine[1] < 1e-3, "peak error {:e}", fine[1]);
    assert!(fine[3] < 1e-7, "pulse duration off by {:e} s", fine[3]);
    // The default extrapolates the base step's error away too.
    assert!(
        default[2] < fine[2] / 5.0,
        "tightening {:e} s vs plain {:e} s",
        default[2],
        fine[2]
    );
    for i in [0, 1, 3] {
        assert!(
            default[i] < fine[i],
            "default {default:?} vs plain {fine:?}"
        );
    }
    println!("plain 1e-5 s: {fine:?}\ndefault: {default:?}");
    // The extrapolation itself: second order.
    assert!(default[0] < 1e-7 && default[1] < 1e-7, "{default:?}");
    assert!(default[2] < 2e-8 && default[3] < 1e-10, "{default:?}");
    // What the default delivers: its row at the tightening is at the extrapolated instant
    // (the plain run's at its own, microseconds off), and the tension recomputed from the
    // states of every pulse row follows the closed form to the tightening error times the
    // tension's rate (≈ 3e8 N/s at the onset: 2e-8 s ↔ 1.5e-4 of the peak).
    assert!(
        default[4] < 2e-8,
        "tightening row off by {:e} s",
        default[4]
    );
    assert!(
        default[5] < 1e-4,
        "pulse rows' tension off by {:e} of the peak",
        default[5]
    );
    assert!(fine[4] > 1e-7 && fine[5] > 1e-2, "{fine:?}");
}
