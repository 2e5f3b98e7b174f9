//! Trapezoid integrals on non-uniform grids, RMS, and the jump convention of the loads.

use std::f64::consts::TAU;

use approx::assert_relative_eq;
use proptest::prelude::*;
use spinsat_compare::{EVENT_SNAP_S, Series};

use crate::common::grid;

fn step(times: &[f64], b: f64) -> Series<f64> {
    let v = times
        .iter()
        .map(|&t| if t >= b { 1.0 } else { 0.0 })
        .collect();
    Series::new(times.to_vec(), v).unwrap()
}

#[test]
fn a_step_between_rows_integrates_exactly_once_its_instant_is_marked() {
    let t = grid(1.0, 0.1);
    let s = step(&t, 0.42);
    // Plain trapezoid smears the jump over [0.4, 0.5]: 0.55 instead of 0.58.
    assert_relative_eq!(s.integral(), 0.55, epsilon = 1e-12);
    let marked = s.mark_breaks(&[0.42], EVENT_SNAP_S).unwrap();
    assert_relative_eq!(marked.integral(), 0.58, epsilon = 1e-12);
    assert_relative_eq!(marked.rms().unwrap(), 0.58f64.sqrt(), epsilon = 1e-12);
    assert_eq!(marked.at(0.419).unwrap(), 0.0);
    assert_eq!(marked.at(0.42).unwrap(), 1.0);
}

#[test]
fn an_event_row_holding_the_value_after_the_jump_integrates_exactly_once_marked() {
    // docs/format.md: the row at an event holds the value just after it.
    let t = grid(1.0, 0.1);
    let s = step(&t, 0.4 - 1e-15);
    assert_relative_eq!(s.integral(), 0.65, epsilon = 1e-12); // smeared over [0.3, 0.4]
    for b in [t[4], t[4] + 0.5 * EVENT_SNAP_S, t[4] - 0.5 * EVENT_SNAP_S] {
        let marked = s.mark_breaks(&[b], EVENT_SNAP_S).unwrap();
        assert_eq!(marked.len(), t.len(), "a break this close snaps to the row");
        assert_relative_eq!(marked.integral(), 0.6, epsilon = 1e-12);
    }
}

#[test]
fn resampling_a_marked_series_onto_a_finer_grid_keeps_its_integral() {
    let t = grid(1.0, 0.1);
    let marked = step(&t, 0.42).mark_breaks(&[0.42], EVENT_SNAP_S).unwrap();
    let fine = grid(1.0, 0.01);
    let g: Vec<f64> = {
        let mut g = fine.clone();
        g.push(0.42);
        g.sort_by(f64::total_cmp);
        g.dedup();
        g
    };
    assert_relative_eq!(
        marked.resample(&g).unwrap().integral(),
        0.58,
        epsilon = 1e-12
    );
    let w = marked.window(0.3, 0.7).unwrap();
    assert_relative_eq!(w.integral(), 0.28, epsilon = 1e-12);
}

proptest! {
    /// The trapezoid rule is exact for a linear signal on any non-uniform grid.
    #[test]
    fn trapezoid_is_exact_for_linear_signals(
        steps in proptest::collection::vec(1e-4f64..1.0, 1..50),
        a in -10.0f64..10.0, b in -10.0f64..10.0,
    ) {
        let mut t = vec![0.3];
        for h in &steps { let last = *t.last().unwrap(); t.push(last + h); }
        let v: Vec<f64> = t.iter().map(|x| a + b * x).collect();
        let s = Series::new(t.clone(), v).unwrap();
        let (t0, t1) = (t[0], *t.last().unwrap());
        let exact = a * (t1 - t0) + 0.5 * b * (t1 * t1 - t0 * t0);
        prop_assert!((s.integral() - exact).abs() <= 1e-10 * (1.0 + exact.abs()));
    }

    /// RMS of A·sin over whole periods is A/√2 (the trapezoid rule is exact for the
    /// periodic sin² when every period has ≥ 3 samples).
    #[test]
    fn rms_of_a_sine_over_whole_periods_is_amplitude_over_root_two(
        amp in 1e-3f64..1e4, periods in 1usize..6, per_period in 3usize..60,
        phase in 0.0f64..TAU, freq_hz in 0.1f64..100.0,
    ) {
        let n = periods * per_period;
        let t_end = periods as f64 / freq_hz;
        let t: Vec<f64> = (0..=n).map(|i| i as f64 * t_end / n as f64).collect();
        let v = t.iter().map(|x| amp * (TAU * freq_hz * x + phase).sin()).collect();
        let rms = Series::new(t, v).unwrap().rms().unwrap();
        prop_assert!((rms - amp / 2f64.sqrt()).abs() <= 1e-9 * amp, "{rms}");
    }
}

#[test]
fn rms_uses_time_not_row_counts() {
    // A signal 1 on [0, 1] sampled coarsely and 0 on [1, 2] sampled densely has
    // RMS² = ½ whatever the row counts.
    let mut t: Vec<f64> = vec![0.0, 0.5, 1.0 - 1e-12];
    let mut v = vec![1.0, 1.0, 1.0];
    for i in 0..=1000 {
        t.push(1.0 + i as f64 * 1e-3);
        v.push(0.0);
    }
    let rms = Series::new(t, v).unwrap().rms().unwrap();
    assert_relative_eq!(rms * rms, 0.5, epsilon = 1e-9);
}

#[test]
fn loads_in_b0_integrate_to_the_momentum_change_only_once_rotated_into_n() {
    // A satellite spinning at ω about x under a constant B0 force F ŷ:
    // v0(t) = F/(m0 ω)·(0, sin ωt, 1 − cos ωt).
    use nalgebra::{UnitQuaternion, Vector3};
    use spinsat_compare::{Loads, impulses, load_consistency};
    let s = spinsat_scenario::Scenario::paper();
    let (m0, w, f) = (s.satellite.mass_kg, 10.0, 50.0);
    let times = grid(1.0, 1e-4);
    let mut traj = crate::common::sat_only(&times, |t| {
        crate::common::body(
            Vector3::zeros(),
            Vector3::new(0.0, (w * t).sin(), 1.0 - (w * t).cos()) * (f / (m0 * w)),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), w * t),
            Vector3::new(w, 0.0, 0.0),
        )
    });
    for smp in &mut traj.samples {
        smp.fd_n = Vector3::new(0.0, f, 0.0);
    }
    let loads = Loads::from_trajectory(&traj, &[]).unwrap();
    let imp = impulses(&loads).force_n_s;
    assert_relative_eq!(imp.b0.y, f * 1.0, max_relative = 1e-12); // F·T in B0 …
    let c = load_consistency(&s, &traj, &loads).unwrap();
    assert!(c.force_mismatch_rel < 1e-6, "{}", c.force_mismatch_rel); // … but m0Δv0 in N
    assert!(c.momentum_change_n_s.norm() < 0.5 * imp.b0_norm);
    assert_eq!(c.torque_mismatch_rel, 0.0);
}
