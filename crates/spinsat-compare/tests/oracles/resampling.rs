//! Resampling: common grid, interpolation, and the errors of inputs that cannot be
//! compared.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use proptest::prelude::*;
use spinsat_compare::{
    CompareError, Series, common_grid, kinematics::nlerp, resample, resample_pair, sample_at,
    union_grid,
};

use crate::common::{body, grid, sat_only};

fn linear_sat(times: &[f64]) -> spinsat_scenario::Trajectory {
    sat_only(times, |t| {
        body(
            Vector3::new(1.0 + 2.0 * t, -3.0 * t, 0.5),
            Vector3::new(2.0, -3.0, 0.0),
            UnitQuaternion::identity(),
            Vector3::new(10.0, 0.1 * t, 0.0),
        )
    })
}

#[test]
fn non_overlapping_spans_are_an_error_naming_both_spans() {
    let a = linear_sat(&grid(1.0, 0.1));
    let b = linear_sat(&[2.0, 2.5, 3.0]);
    let err = common_grid(&a, &b).unwrap_err();
    assert!(matches!(err, CompareError::NoOverlap { .. }), "{err}");
    let msg = err.to_string();
    assert!(
        msg.contains("[0, 1] s") && msg.contains("[2, 3] s"),
        "{msg}"
    );
    assert!(resample_pair(&a, &b, None).is_err());
}

#[test]
fn spans_touching_at_one_instant_do_not_overlap() {
    let a = linear_sat(&[0.0, 1.0]);
    let b = linear_sat(&[1.0, 2.0]);
    assert!(matches!(
        common_grid(&a, &b),
        Err(CompareError::NoOverlap { .. })
    ));
}

#[test]
fn common_grid_is_the_union_inside_the_overlap() {
    let a = linear_sat(&[0.0, 0.3, 0.6, 0.9, 1.2]);
    let b = linear_sat(&[0.5, 0.6, 0.75, 1.0, 2.0]);
    assert_eq!(
        common_grid(&a, &b).unwrap(),
        vec![0.5, 0.6, 0.75, 0.9, 1.0, 1.2]
    );
}

#[test]
fn a_grid_outside_a_span_is_an_error() {
    let a = linear_sat(&grid(1.0, 0.1));
    let err = resample(&a, &[0.5, 1.5]).unwrap_err();
    assert!(
        matches!(err, CompareError::OutsideSpan { t_s, .. } if t_s == 1.5),
        "{err}"
    );
    assert!(matches!(
        resample(&a, &[0.5, 0.5]),
        Err(CompareError::NonIncreasingTime { .. })
    ));
}

#[test]
fn bad_trajectories_are_errors_that_say_where() {
    let empty = spinsat_scenario::Trajectory::default();
    assert!(matches!(
        sample_at(&empty, 0.0),
        Err(CompareError::Empty { .. })
    ));
    let mut t = linear_sat(&[0.0, 0.1, 0.2]);
    t.samples[2].t_s = 0.1;
    let err = resample(&t, &[0.0]).unwrap_err();
    assert!(
        matches!(err, CompareError::NonIncreasingTime { index: 2, .. }),
        "{err}"
    );
    let mut t = linear_sat(&[0.0, 0.1, 0.2]);
    t.samples[1].bodies[0].v_m_s.y = f64::NAN;
    let err = resample(&t, &[0.0]).unwrap_err();
    assert!(err.to_string().contains("sat_vy"), "{err}");
    let mut t = linear_sat(&[0.0, 0.1, 0.2]);
    t.samples[1].bodies.clear();
    assert!(matches!(
        resample(&t, &[0.0]),
        Err(CompareError::Inconsistent { item: "bodies", .. })
    ));
}

#[test]
fn quaternion_lerp_aligns_signs() {
    // q and −q are the same attitude: halfway between them is q, not zero.
    let q = *UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0).quaternion();
    let mid = nlerp(&q, &-q, 0.5);
    assert!((mid - q).norm() < 1e-15, "{mid:?}");
    // Halfway between two rotations about x by 0 and 1 rad is (to first order) 0.5 rad,
    // exactly so for nlerp about a common axis.
    let a = *UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.0).quaternion();
    let b = -*UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 1.0).quaternion();
    let m = UnitQuaternion::from_quaternion(nlerp(&a, &b, 0.5));
    assert!((m.angle() - 0.5).abs() < 1e-12);
    assert!((nlerp(&a, &b, 0.5).norm() - 1.0).abs() < 1e-15);
}

#[test]
fn a_sample_time_returns_the_sample_exactly() {
    let mut t = linear_sat(&[0.0, 0.1, 0.2]);
    t.samples[1].bodies[0].q = Quaternion::new(1.0 + 1e-9, 0.0, 0.0, 0.0); // not renormalized
    let s = sample_at(&t, 0.1).unwrap();
    assert_eq!(s, t.samples[1]);
}

proptest! {
    /// Linear interpolation reproduces a linear signal exactly, on any grid inside the span.
    #[test]
    fn resampling_a_linear_signal_is_exact(
        steps in proptest::collection::vec(1e-3f64..0.5, 2..30),
        probes in proptest::collection::vec(0.0f64..1.0, 1..20),
    ) {
        let mut times = vec![0.0];
        for h in &steps { let last = *times.last().unwrap(); times.push(last + h); }
        let traj = linear_sat(&times);
        let end = *times.last().unwrap();
        let mut g: Vec<f64> = probes.iter().map(|p| p * end).collect();
        g.sort_by(f64::total_cmp);
        g.dedup();
        let r = resample(&traj, &g).unwrap();
        for s in &r.samples {
            let b = &s.bodies[0];
            prop_assert!((b.r_m.x - (1.0 + 2.0 * s.t_s)).abs() < 1e-12);
            prop_assert!((b.r_m.y + 3.0 * s.t_s).abs() < 1e-12);
            prop_assert!((b.w_rad_s.y - 0.1 * s.t_s).abs() < 1e-12);
        }
    }

    /// The union grid holds every sample of both inputs inside the overlap, sorted.
    #[test]
    fn union_grid_holds_both_grids(
        a in proptest::collection::vec(0.0f64..10.0, 2..20),
        b in proptest::collection::vec(0.0f64..10.0, 2..20),
    ) {
        let prep = |mut v: Vec<f64>| { v.sort_by(f64::total_cmp); v.dedup(); v };
        let (a, b) = (prep(a), prep(b));
        prop_assume!(a.len() >= 2 && b.len() >= 2);
        let lo = a[0].max(b[0]);
        let hi = a[a.len() - 1].min(b[b.len() - 1]);
        match union_grid(&a, &b) {
            Err(_) => prop_assert!(lo >= hi),
            Ok(g) => {
                prop_assert!(g.windows(2).all(|w| w[0] < w[1]));
                for t in a.iter().chain(&b).filter(|t| **t >= lo && **t <= hi) {
                    prop_assert!(g.contains(t));
                }
                prop_assert_eq!(g[0], lo);
                prop_assert_eq!(*g.last().unwrap(), hi);
            }
        }
    }
}

#[test]
fn series_errors_say_what_is_wrong() {
    assert!(matches!(
        Series::new(vec![], Vec::<f64>::new()),
        Err(CompareError::Empty { .. })
    ));
    assert!(matches!(
        Series::new(vec![0.0, 1.0], vec![1.0]),
        Err(CompareError::InvalidInput { .. })
    ));
    assert!(matches!(
        Series::new(vec![0.0, 1.0], vec![1.0, f64::INFINITY]),
        Err(CompareError::NonFinite { index: 1, .. })
    ));
    let s = Series::new(vec![0.0, 1.0], vec![1.0, 2.0]).unwrap();
    assert!(matches!(s.at(2.0), Err(CompareError::OutsideSpan { .. })));
    assert!(matches!(
        Series::new(vec![0.0], vec![1.0]).unwrap().rms(),
        Err(CompareError::TooShort { .. })
    ));
}
