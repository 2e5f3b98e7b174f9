//! Stop tightenings recomputed from the body states against closed-form pulses, the
//! deployment durations of both models, and jump-aware impulses.

use std::f64::consts::PI;

use approx::assert_relative_eq;
use spinsat_compare::{
    AngleSource, CompareError, Loads, deployment_duration, expand_duration, impulses,
    load_breaks_s, stop_pulses, tie_histories, unfold_duration,
};
use spinsat_scenario::{ModelKind, Scenario};

use crate::common::{case, grid, merge, one_tie, unfold_hinges};

const K: f64 = 1.0e8; // paper fixture stop
const C: f64 = 2.828e4;

/// A half-sine stretch δ = A sin(ω τ), τ = t − t_on: taut until the tension
/// A(k sin ωτ + cω cos ωτ) falls to 0 at ωτ = π − atan(cω/k).
struct HalfSine {
    t_on: f64,
    amp: f64,
    w: f64,
}

impl HalfSine {
    fn tau_off(&self) -> f64 {
        (PI - (C * self.w / K).atan()) / self.w
    }
    fn impulse(&self) -> f64 {
        let x = self.w * self.tau_off();
        K * self.amp / self.w * (1.0 - x.cos()) + C * self.amp * x.sin()
    }
    fn peak(&self) -> f64 {
        self.amp * (K * K + (C * self.w).powi(2)).sqrt()
    }
}

fn pulse1() -> HalfSine {
    HalfSine {
        t_on: 100.0 * 1e-3,
        amp: 5e-5,
        w: PI / 4e-4,
    }
}

/// Pulse 2 is slow, and its onset falls between two base rows with no event row.
fn pulse2() -> HalfSine {
    HalfSine {
        t_on: 0.1503,
        amp: 1e-4,
        w: PI / 0.02,
    }
}

fn profile_two_pulses(t: f64) -> (f64, f64) {
    let (p1, p2) = (pulse1(), pulse2());
    let tau1 = t - p1.t_on;
    if (0.0..=PI / p1.w).contains(&tau1) {
        return (
            p1.amp * (p1.w * tau1).sin(),
            p1.amp * p1.w * (p1.w * tau1).cos(),
        );
    }
    let tau2 = t - p2.t_on;
    if (-PI / p2.w..=2.0 * PI / p2.w).contains(&tau2) {
        return (
            p2.amp * (p2.w * tau2).sin(),
            p2.amp * p2.w * (p2.w * tau2).cos(),
        );
    }
    (-0.01, 0.0)
}

fn rows_two_pulses() -> Vec<f64> {
    let t_on = pulse1().t_on;
    let fine: Vec<f64> = (1..=100).map(|j| t_on + j as f64 * 1e-5).collect();
    merge(&[grid(0.2, 1e-3), fine])
}

#[test]
fn pulses_from_the_tie_stretch_match_the_closed_form_half_sine() {
    let (s, c, traj) = one_tie(profile_two_pulses, &rows_two_pulses());
    let pulses = stop_pulses(&s, &c, &traj).unwrap();
    assert_eq!(pulses.len(), 2, "{pulses:?}");
    // Pulse 1 is resolved by 1e-5 s rows from its event row on; pulse 2 only by the 1 ms
    // base rows, its onset and end interpolated linearly (O(h²) in time).
    for (p, hs, tol, t_tol) in [
        (&pulses[0], pulse1(), 2e-3, 1e-9),
        (&pulses[1], pulse2(), 5e-3, 1e-6),
    ] {
        assert_eq!(p.ips, 1);
        assert!(p.jump, "δ crosses 0 upward: the tension jumps");
        assert!(
            (p.t_onset_s - hs.t_on).abs() < t_tol,
            "{} vs {}",
            p.t_onset_s,
            hs.t_on
        );
        let t_off = hs.t_on + hs.tau_off();
        assert!(
            (p.t_end_s.unwrap() - t_off).abs() < t_tol.max(1e-7),
            "{:?} vs {t_off}",
            p.t_end_s
        );
        assert_relative_eq!(p.onset_rate_m_s, hs.amp * hs.w, max_relative = tol);
        assert_relative_eq!(p.impulse_n_s, hs.impulse(), max_relative = tol);
        assert_relative_eq!(p.peak_n, hs.peak(), max_relative = tol);
    }
    // The first pulse's onset is the event row itself (snapped), the second one lies
    // between rows and is inserted.
    assert_eq!(pulses[0].t_onset_s, pulse1().t_on);
    assert!(pulses[0].reported_fd_peak_n > 0.99 * pulse1().peak());
    let h = &tie_histories(&s, &c, &traj).unwrap()[0];
    assert!(!h.taut_at_end);
    assert!(h.tension_n.t_s().contains(&pulses[1].t_onset_s));
}

#[test]
fn the_stop_impulse_needs_the_jump_convention_a_plain_trapezoid_overshoots() {
    let (s, c, traj) = one_tie(profile_two_pulses, &rows_two_pulses());
    let aware = Loads::from_case(&s, &c, &traj).unwrap();
    let plain = Loads::from_trajectory(&traj, &[]).unwrap();
    let fy = |l: &Loads, t0: f64, t1: f64| impulses(&l.window(t0, t1).unwrap()).force_n_s.b0.y;
    // Pulse 1 (with its event row): jump-aware = closed form. Rows as written smear the
    // 1.1e4 N jump over the 1 ms base step before the event row: +½·1e-3·c·A·ω ≈ 5.6 N·s
    // on a 2.2 N·s pulse.
    assert_relative_eq!(
        fy(&aware, 0.0, 0.14),
        pulse1().impulse(),
        max_relative = 2e-3
    );
    let smear = 0.5 * 1e-3 * C * pulse1().amp * pulse1().w;
    assert_relative_eq!(
        fy(&plain, 0.0, 0.14) - fy(&aware, 0.0, 0.14),
        smear,
        max_relative = 1e-3
    );
    // Pulse 2 (no event row, onset between base rows): the break inserts a sample that
    // holds the next row's value, first order in the distance to that row.
    assert_relative_eq!(
        fy(&aware, 0.14, 0.2),
        pulse2().impulse(),
        max_relative = 2e-3
    );
    let whole = impulses(&aware).force_n_s;
    assert_relative_eq!(
        whole.b0.y,
        fy(&aware, 0.0, 0.14) + fy(&aware, 0.14, 0.2),
        max_relative = 1e-12
    );
    let breaks = load_breaks_s(&s, &c, &traj).unwrap();
    assert_eq!(breaks.len(), 3, "release at 0 and two onsets: {breaks:?}");
}

#[test]
fn expand_duration_ends_at_the_final_tightening_after_which_the_tie_stays_taut() {
    let t3 = 150.0 * 1e-3;
    let profile = |t: f64| {
        let p1 = pulse1();
        let tau1 = t - p1.t_on;
        if (0.0..=PI / p1.w).contains(&tau1) {
            (
                p1.amp * (p1.w * tau1).sin(),
                p1.amp * p1.w * (p1.w * tau1).cos(),
            )
        } else if t >= t3 {
            let e = (-(t - t3) / 1e-3).exp();
            (1e-6 * (1.0 - e), 1e-3 * e)
        } else {
            (-0.01, 0.0)
        }
    };
    let fine = |t0: f64| (1..=100).map(|j| t0 + j as f64 * 1e-5).collect::<Vec<_>>();
    let rows = merge(&[grid(0.2, 1e-3), fine(pulse1().t_on), fine(t3)]);
    let (s, c, traj) = one_tie(profile, &rows);
    let d = expand_duration(&s, &c, &traj).unwrap();
    assert_eq!(d.t_first_release_s, 0.0);
    assert_eq!(d.t_settled_s, Some(t3));
    assert_eq!(d.duration_s, Some(t3));
    let t_off = pulse1().t_on + pulse1().tau_off();
    assert!((d.t_last_slackening_s.unwrap() - t_off).abs() < 1e-7);
    let last = stop_pulses(&s, &c, &traj).unwrap().pop().unwrap();
    assert_eq!(last.t_end_s, None, "the final tightening never slackens");
    // Not settled when the trajectory ends slack.
    let (s, c, traj) = one_tie(profile_two_pulses, &rows_two_pulses());
    assert_eq!(expand_duration(&s, &c, &traj).unwrap().t_settled_s, None);
}

#[test]
fn unfold_duration_of_exponential_hinges_is_the_last_release_plus_ln50_over_lambda() {
    let s = Scenario::paper();
    let c = case(&s, ModelKind::Unfold); // te = 0.01: releases at 0, 0.01, 0.02
    let (a0, lambda) = (s.unfold.stowed_angle_rad, 10.0);
    let rel = c.release_times_s(3);
    let alpha = move |k: usize, t: f64| {
        if t < rel[k] {
            a0
        } else {
            a0 * (-lambda * (t - rel[k])).exp()
        }
    };
    let traj = unfold_hinges(&s, 10.0, &alpha, &grid(1.0, 1e-3));
    let expect = 0.02 + 50f64.ln() / lambda;
    for src in [AngleSource::BodyStates, AngleSource::HingeColumns] {
        let d = unfold_duration(&s, &c, &traj, src).unwrap();
        assert!(
            (d.duration_s.unwrap() - expect).abs() < 1e-5,
            "{src:?}: {d:?}"
        );
    }
    assert_eq!(
        deployment_duration(&s, &c, &traj).unwrap().duration_s,
        unfold_duration(&s, &c, &traj, AngleSource::BodyStates)
            .unwrap()
            .duration_s
    );
    // A trajectory that ends before the hinges settle has no duration.
    let short = unfold_hinges(&s, 10.0, &alpha, &grid(0.3, 1e-3));
    assert_eq!(
        deployment_duration(&s, &c, &short).unwrap().duration_s,
        None
    );
    // A damped oscillation that overshoots: the last exit from the band counts.
    let osc = move |_: usize, t: f64| a0 * (-3.0 * t).exp() * (8.0 * t).cos();
    let traj = unfold_hinges(&s, 0.0, osc, &grid(3.0, 1e-4));
    let d = unfold_duration(&s, &c, &traj, AngleSource::BodyStates).unwrap();
    let t = d.t_settled_s.unwrap();
    let tol = 0.02 * a0;
    assert!(
        (osc(0, t).abs() - tol).abs() < 1e-6,
        "|α| at exit = {}",
        osc(0, t).abs()
    );
    assert!(
        grid(3.0, 1e-3)
            .iter()
            .filter(|x| **x > t + 1e-3)
            .all(|x| osc(0, *x).abs() <= tol)
    );
}

#[test]
fn event_analyses_refuse_the_wrong_model_or_missing_columns() {
    let s = Scenario::paper();
    let u = case(&s, ModelKind::Unfold);
    let (s1, _, traj) = one_tie(profile_two_pulses, &rows_two_pulses());
    assert!(matches!(
        stop_pulses(&s1, &u, &traj),
        Err(CompareError::WrongModel { .. })
    ));
    let mut s1u = s1.clone();
    s1u.ips.count = 1;
    let err = unfold_duration(&s1u, &u, &traj, AngleSource::HingeColumns).unwrap_err();
    assert!(matches!(err, CompareError::MissingHinges { .. }), "{err}");
}

#[test]
fn rigid_co_rotation_stretches_no_tie_and_changes_no_potential() {
    // Every IPS 1 µm beyond its taut length, the whole system turning rigidly at a
    // constant, non-principal body rate: δ̇ = 0 (co-rotation is not stretching), T = k·δ.
    use nalgebra::{UnitQuaternion, Vector3};
    let s = Scenario::paper();
    let c = case(&s, ModelKind::Expand);
    let w = Vector3::new(10.0, 0.03, -0.02);
    let q_i = UnitQuaternion::from_euler_angles(0.2, -0.1, 0.4);
    let ext = s.expand.tie_radius_m + s.expand.tie_length_m + 1e-6;
    let traj = spinsat_scenario::Trajectory {
        samples: grid(0.5, 1e-3)
            .into_iter()
            .map(|t| {
                let q0 = q_i * UnitQuaternion::from_scaled_axis(w * t);
                let (r0, v0) = (Vector3::new(0.1, 0.2, 0.3) * t, Vector3::new(0.1, 0.2, 0.3));
                let mut b = vec![crate::common::body(r0, v0, q0, w)];
                for k in 0..s.ips.count {
                    let rho = s.ips.radial(k) * ext;
                    b.push(crate::common::body(
                        r0 + q0 * rho,
                        v0 + q0 * w.cross(&rho),
                        q0,
                        w,
                    ));
                }
                crate::common::sample(t, b)
            })
            .collect(),
    };
    for h in tie_histories(&s, &c, &traj).unwrap() {
        assert!(h.stretch_rate_m_s.values().iter().all(|r| r.abs() < 1e-12));
        assert!(
            h.stretch_m
                .values()
                .iter()
                .all(|d| (d - 1e-6).abs() < 1e-12)
        );
        assert_eq!(h.pulses.len(), 1);
        assert!(h.taut_at_end && !h.pulses[0].jump);
        assert_relative_eq!(h.pulses[0].peak_n, K * 1e-6, max_relative = 1e-5);
    }
    assert_eq!(
        expand_duration(&s, &c, &traj).unwrap().t_settled_s,
        Some(0.0)
    );
    let a = spinsat_compare::audit(&s, &c, &traj).unwrap();
    let v0 = a.series.potential_j[0];
    let worst = a
        .series
        .potential_j
        .iter()
        .map(|v| (v - v0).abs())
        .fold(0.0, f64::max);
    // Round-off only: Δ and δ are 1e-6 m differences of 1 m positions.
    assert!(worst < 1e-8 * v0, "{worst:e} of {v0:e}");
}

#[test]
fn one_pulse_sampled_on_two_base_grids_compares_equal_only_with_the_jump_convention() {
    use spinsat_compare::{disturbance_table, disturbance_table_loads};
    let profile = |t: f64| {
        let p1 = pulse1();
        let tau = t - p1.t_on;
        if (0.0..=PI / p1.w).contains(&tau) {
            (
                p1.amp * (p1.w * tau).sin(),
                p1.amp * p1.w * (p1.w * tau).cos(),
            )
        } else {
            (-0.01, 0.0)
        }
    };
    let t_on = pulse1().t_on;
    let fine: Vec<f64> = (0..=100).map(|j| t_on + j as f64 * 1e-5).collect();
    let shifted: Vec<f64> = grid(0.199, 1e-3).iter().map(|t| t + 5e-4).collect();
    let (s, c, reference) = one_tie(profile, &merge(&[grid(0.2, 1e-3), fine.clone()]));
    let (_, _, model) = one_tie(profile, &merge(&[shifted, fine, vec![0.0, 0.2]]));
    // The same physical pulse; only the base row before the event differs (1 ms vs 0.5 ms).
    let plain = disturbance_table(&model, &reference).unwrap();
    let fy = plain.row("Fy").unwrap();
    assert!(fy.percent_diff.unwrap() > 5.0, "{fy:?}");
    let aware = disturbance_table_loads(
        &Loads::from_case(&s, &c, &model).unwrap(),
        &Loads::from_case(&s, &c, &reference).unwrap(),
    )
    .unwrap();
    let fy = aware.row("Fy").unwrap();
    assert!(
        fy.percent_diff.unwrap() < 1e-9 && fy.nrmse.unwrap() < 1e-9,
        "{fy:?}"
    );
}
