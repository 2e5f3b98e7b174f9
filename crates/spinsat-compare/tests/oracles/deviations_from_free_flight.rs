//! Deviations from free flight (docs/physics.md §5): e_r, e_v, e_a (wrapped Euler differences,
//! stored as yaw, pitch, roll) and e_ω.

use std::f64::consts::TAU;

use approx::assert_relative_eq;
use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;
use spinsat_compare::{deviations, kinematics::wrap_deg};

use crate::common::{body, grid, sat_only};

fn attitude(yaw_deg: f64, pitch_deg: f64, roll_deg: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(
        roll_deg.to_radians(),
        pitch_deg.to_radians(),
        yaw_deg.to_radians(),
    )
}

fn still(q: UnitQuaternion<f64>, r: Vector3<f64>) -> spinsat_scenario::Trajectory {
    sat_only(&grid(1.0, 0.1), |_| {
        body(r, Vector3::zeros(), q, Vector3::zeros())
    })
}

#[test]
fn identical_trajectories_deviate_by_exactly_zero() {
    let t = grid(2.0, 1e-3);
    let traj = sat_only(&t, |tt| {
        body(
            Vector3::new(tt, 2.0 * tt, 0.0),
            Vector3::new(1.0, 2.0, 0.0),
            UnitQuaternion::from_euler_angles(10.0 * tt, 0.03 * tt, 0.01),
            Vector3::new(10.0, 0.03, 0.03),
        )
    });
    let d = deviations(&traj, &traj).unwrap();
    for s in [&d.e_r_m, &d.e_v_m_s, &d.e_a_deg, &d.e_w_rad_s] {
        assert!(s.values().iter().all(|v| *v == Vector3::zeros()));
    }
}

#[test]
fn euler_deviations_are_yaw_pitch_roll_in_degrees() {
    let m = still(attitude(30.0, 10.0, 5.0), Vector3::zeros());
    let ff = still(UnitQuaternion::identity(), Vector3::zeros());
    let d = deviations(&m, &ff).unwrap();
    let e = d.e_a_deg.values()[3];
    assert_relative_eq!(e, Vector3::new(30.0, 10.0, 5.0), epsilon = 1e-12);
}

#[test]
fn euler_deviations_wrap_to_minus_180_plus_180() {
    let m = still(attitude(179.0, 0.0, -179.5), Vector3::zeros());
    let ff = still(attitude(-179.0, 0.0, 179.5), Vector3::zeros());
    let e = deviations(&m, &ff).unwrap().e_a_deg.values()[0];
    assert_relative_eq!(e, Vector3::new(-2.0, 0.0, 1.0), epsilon = 1e-9);
}

#[test]
fn a_spin_rate_offset_gives_a_linear_wrapped_roll_drift_and_constant_e_omega() {
    let t = grid(1.0, 1e-3);
    let spin = |w: f64| {
        sat_only(&t, move |tt| {
            body(
                Vector3::zeros(),
                Vector3::zeros(),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), w * tt),
                Vector3::new(w, 0.0, 0.0),
            )
        })
    };
    let (w_m, w_ff) = (10.0, 10.0 + TAU); // one revolution per second faster in free flight
    let d = deviations(&spin(w_m), &spin(w_ff)).unwrap();
    for (tt, e) in d.t_s().iter().zip(d.e_a_deg.values()) {
        let expect = wrap_deg(-360.0 * tt);
        let diff = wrap_deg(e.z - expect);
        assert!(diff.abs() < 1e-7, "t = {tt}: roll {} vs {expect}", e.z);
        assert!(e.z > -180.0 && e.z <= 180.0);
    }
    assert_relative_eq!(d.e_w_rev_s().values()[500].x, -1.0, epsilon = 1e-12);
    assert_relative_eq!(d.e_w_rad_s.values()[500].x, -TAU, epsilon = 1e-12);
}

#[test]
fn position_and_velocity_deviations_are_differences_in_n() {
    let t = grid(1.0, 0.01);
    let m = sat_only(&t, |tt| {
        body(
            Vector3::new(0.01 * tt * tt, 0.0, 0.02),
            Vector3::new(0.02 * tt, 0.0, 0.0),
            UnitQuaternion::identity(),
            Vector3::zeros(),
        )
    });
    let ff = still(UnitQuaternion::identity(), Vector3::zeros());
    let d = deviations(&m, &ff).unwrap();
    // The union inside the overlap (0.3 and 3·0.1 = 0.30000000000000004 both kept).
    assert!(ff.times_s().iter().all(|t| d.t_s().contains(t)));
    assert!(m.times_s().iter().all(|t| d.t_s().contains(t)));
    let i = d.t_s().iter().position(|t| *t == 0.5).unwrap();
    assert_relative_eq!(
        d.e_r_m.values()[i],
        Vector3::new(0.0025, 0.0, 0.02),
        epsilon = 1e-15
    );
    assert_relative_eq!(
        d.e_v_m_s.values()[i],
        Vector3::new(0.01, 0.0, 0.0),
        epsilon = 1e-15
    );
}

proptest! {
    /// The wrapped difference lies in (−180, 180] and equals the plain one modulo 360.
    #[test]
    fn wrap_deg_lands_in_the_half_open_interval(x in -1e4f64..1e4) {
        let w = wrap_deg(x);
        prop_assert!(w > -180.0 && w <= 180.0, "{w}");
        let k = (x - w) / 360.0;
        prop_assert!((k - k.round()).abs() < 1e-9);
    }
}

#[test]
fn wrap_deg_edges() {
    assert_eq!(wrap_deg(180.0), 180.0);
    assert_eq!(wrap_deg(-180.0), 180.0);
    assert_eq!(wrap_deg(540.0), 180.0);
    assert_eq!(wrap_deg(181.0), -179.0);
    assert_eq!(wrap_deg(0.0), 0.0);
}
