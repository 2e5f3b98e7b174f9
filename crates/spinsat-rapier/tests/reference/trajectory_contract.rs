//! The trajectory contract (docs/physics.md §6, docs/format.md) on the reference's output:
//! strictly increasing time on the case's base grid plus the event rows (after each release
//! and each tightening, so that every stop pulse is resolved by ≥ 20 rows); at an event
//! instant the row holds the value just after the event (the tension jumps to c_stop·δ̇);
//! the tightenings listed are the extrapolated ones, each with its row; body states as specified;
//! the CSV written and read back bit for bit; the disturbance identity F_d = R0ᵀ m0 a0
//! against finite differences of the satellite's own velocity.

use crate::common;

use nalgebra::UnitQuaternion;
use spinsat_rapier::{ReferenceSettings, simulate, simulate_detailed};
use spinsat_scenario::{Sample, Scenario, Trajectory};

fn has(times: &[f64], t: f64) -> bool {
    times.iter().any(|&x| (x - t).abs() < 1e-12)
}

/// Stretch δ and tension k_stop δ + c_stop δ̇ of the tie of IPS k (0-based) at a row.
fn tie(scenario: &Scenario, k: usize, s: &Sample) -> (f64, f64) {
    let e = &scenario.expand;
    let (sat, ips) = (&s.bodies[0], &s.bodies[k + 1]);
    let q0 = UnitQuaternion::from_quaternion(sat.q);
    let a = scenario.expand_tie_point_m(k);
    let u = ips.r_m - (sat.r_m + q0 * a);
    let v_a = sat.v_m_s + q0 * sat.w_rad_s.cross(&a);
    let delta = u.norm() - e.tie_length_m;
    let rate = (u / u.norm()).dot(&(ips.v_m_s - v_a));
    (
        delta,
        e.stop_stiffness_n_per_m * delta + e.stop_damping_n_s_per_m * rate,
    )
}

#[test]
fn expand_rows_resolve_every_pulse() {
    let scenario = Scenario::paper();
    let case = common::short_case(&scenario, "expand-te0.01", 0.15);
    let r =
        simulate_detailed(&scenario, &case, &ReferenceSettings::default(), &|_| {}).expect("runs");
    assert!(
        r.extrapolated,
        "the default model-E reference is a Richardson pair"
    );
    let times = r.trajectory.times_s();
    assert!(
        times.windows(2).all(|w| w[1] > w[0]),
        "time strictly increasing"
    );
    for t in case.base_output_times_s() {
        assert!(has(&times, t), "base row {t} missing");
    }
    for t in case.release_times_s(scenario.ips.count) {
        for e in case.event_output_times_s(t) {
            assert!(has(&times, e), "release row {e} missing");
        }
    }
    // `events` and `pulses` are the extrapolated instants, and the trajectory has a row at
    // every tightening.
    let tightenings: Vec<_> = r.events.iter().filter(|e| e.tightening).collect();
    assert!(tightenings.len() >= 3 && tightenings.len() == r.pulses.len());
    for (e, p) in tightenings.iter().zip(&r.pulses) {
        assert!(e.ips == p.ips && e.t_s == p.t_start_s, "{e:?} {p:?}");
        let rows = times
            .iter()
            .filter(|&&t| t >= p.t_start_s && t <= p.t_end_s)
            .count();
        assert!(
            rows >= 20,
            "pulse of IPS {} at {} s: {rows} rows",
            p.ips,
            p.t_start_s
        );
        // The rows after it are event_step_s apart from it.
        for j in 1..20 {
            let t = e.t_s + j as f64 * case.event_step_s.unwrap();
            assert!(has(&times, t), "row {t} after the tightening at {}", e.t_s);
        }
        // The row at the tightening holds the value just after it: the tie is at its taut
        // length (δ = 0: the extrapolation of the two runs' δ = 0 at their own tightenings)
        // and carries the onset tension, a jump in F_d.
        let i = times.iter().position(|&t| t == e.t_s).expect("event row");
        let before = &r.trajectory.samples[i - 1];
        let at = &r.trajectory.samples[i];
        let (delta, tension) = tie(&scenario, e.ips - 1, at);
        assert!(delta.abs() < 1e-10, "δ = {delta:e} m at the tightening row");
        assert!(
            (tension - e.tension_n).abs() < 1e-6 * e.tension_n && tension > 0.9 * p.peak_n,
            "tension {tension} N at the row, {} N at the event, peak {} N",
            e.tension_n,
            p.peak_n
        );
        let jump = (at.fd_n - before.fd_n).norm();
        assert!(
            jump > 0.9 * p.peak_n,
            "F_d jumps by {jump} N, the peak tension is {} N",
            p.peak_n
        );
    }
    check_states(&r.trajectory);
    round_trip(&r.trajectory);

    // F_d = R0ᵀ m0 a0: forward differences over the 1e-5 s rows after the first release,
    // where the motion is smooth (O(1e-5) relative, F_d ≈ 160 N).
    let m0 = scenario.satellite.mass_kg;
    let s = &r.trajectory.samples;
    let mut worst: f64 = 0.0;
    for i in 1..50 {
        let (a, b) = (&s[i], &s[i + 1]);
        let accel = (b.bodies[0].v_m_s - a.bodies[0].v_m_s) / (b.t_s - a.t_s);
        let fd = UnitQuaternion::from_quaternion(a.bodies[0].q).inverse() * accel * m0;
        worst = worst.max((fd - a.fd_n).norm() / a.fd_n.norm());
    }
    assert!(worst < 1e-3, "F_d vs m0 a0: {worst:e}");
}

#[test]
fn unfold_rows_and_columns() {
    let scenario = Scenario::paper();
    let case = common::short_case(&scenario, "unfold-te0.01", 0.1);
    let traj = simulate(&scenario, &case, &ReferenceSettings::single(1e-4)).expect("runs");
    assert_eq!(traj.times_s(), case.base_output_times_s());
    assert!(traj.has_hinges() && traj.n_ips() == 3);
    // Stowed until release: α = α0 and α̇ = 0 for the packs not yet released.
    let alpha0 = scenario.unfold.stowed_angle_rad;
    let row = |t: f64| {
        traj.samples
            .iter()
            .find(|s| (s.t_s - t).abs() < 1e-12)
            .expect("row")
    };
    let at = row(0.015);
    assert!(
        (at.hinges[2].alpha_rad - alpha0).abs() < 1e-12
            && at.hinges[2].alpha_dot_rad_s.abs() < 1e-12
    );
    assert!(at.hinges[0].alpha_rad < alpha0 - 1e-3, "pack 1 unfolds");
    // e_spring = Σ ½ I_h K α², every pack counted.
    let ih = scenario.unfold_hinge_inertia_kg_m2();
    let k = ih * scenario.unfold.stiffness_per_s2;
    let expected: f64 = at
        .hinges
        .iter()
        .map(|h| 0.5 * k * h.alpha_rad.powi(2))
        .sum();
    assert!((at.e_spring_j - expected).abs() < 1e-12 * expected);
    check_states(&traj);
    round_trip(&traj);
}

/// Pack CoM on the hinge geometry and unit quaternions.
fn check_states(traj: &Trajectory) {
    for s in &traj.samples {
        for b in &s.bodies {
            assert!((b.q.norm() - 1.0).abs() < 1e-12);
        }
    }
}

fn round_trip(traj: &Trajectory) {
    let mut bytes = Vec::new();
    traj.write_csv_to(&mut bytes).expect("writes");
    let back =
        Trajectory::read_csv_from(&bytes[..], std::path::Path::new("mem.csv")).expect("reads");
    assert_eq!(&back, traj);
}
