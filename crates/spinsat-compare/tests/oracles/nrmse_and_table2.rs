//! RMS difference (paper Table 2), NRMSE and vector NRMSE against known answers.

use std::f64::consts::{PI, TAU};

use approx::assert_relative_eq;
use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;
use spinsat_compare::{
    CompareError, Series, disturbance_table, e_omega_nrmse, nrmse, table2_percent, vector_nrmse,
};
use spinsat_scenario::Trajectory;

use crate::common::{body, grid, rest, sample, sat_only};

/// Paper Table 2: (component, FE model RMS, paper's model RMS, paper's percentage).
pub const PAPER_TABLE2: [(&str, f64, f64, f64); 6] = [
    ("Fx", 74.5123, 72.2888, 2.9841),
    ("Fy", 15395.0, 14895.0, 3.2478),
    ("Fz", 18063.0, 17463.0, 3.3217),
    ("Mx", 2.6426, 2.5355, 4.0528),
    ("My", 6.2578, 6.0007, 4.1084),
    ("Mz", 8.2648, 8.1714, 1.1301),
];

/// Constant loads: the RMS of each component is its value.
pub fn constant_loads(fd: Vector3<f64>, md: Vector3<f64>) -> Trajectory {
    Trajectory {
        samples: grid(1.0, 0.1)
            .into_iter()
            .map(|t| spinsat_scenario::Sample {
                fd_n: fd,
                md_n_m: md,
                ..sample(t, vec![rest()])
            })
            .collect(),
    }
}

pub fn paper_pair() -> (Trajectory, Trajectory) {
    let col = |i: usize| PAPER_TABLE2.map(|r| if i == 1 { r.1 } else { r.2 });
    let (fe, pm) = (col(1), col(2));
    (
        constant_loads(
            Vector3::new(pm[0], pm[1], pm[2]),
            Vector3::new(pm[3], pm[4], pm[5]),
        ),
        constant_loads(
            Vector3::new(fe[0], fe[1], fe[2]),
            Vector3::new(fe[3], fe[4], fe[5]),
        ),
    )
}

#[test]
fn table2_percent_reproduces_the_papers_table_2() {
    for (name, fe, model, pct) in PAPER_TABLE2 {
        let p = table2_percent(model, fe).unwrap();
        // The paper rounds its RMS columns, so its percentages (from unrounded RMS) can
        // differ in the 4th decimal.
        assert!((p - pct).abs() < 2e-4, "{name}: {p} vs paper {pct}");
    }
    assert_eq!(table2_percent(1.0, 0.0), None);
}

#[test]
fn disturbance_table_of_constant_loads_is_the_papers_table_2() {
    let (model, reference) = paper_pair();
    let t = disturbance_table(&model, &reference).unwrap();
    for (name, fe, pm, pct) in PAPER_TABLE2 {
        let r = t.row(name).unwrap();
        assert_relative_eq!(r.rms_reference, fe, max_relative = 1e-14);
        assert_relative_eq!(r.rms_model, pm, max_relative = 1e-14);
        assert!((r.percent_diff.unwrap() - pct).abs() < 2e-4);
        // For constant signals NRMSE and the Table-2 figure coincide.
        assert_relative_eq!(
            r.nrmse.unwrap() * 100.0,
            r.percent_diff.unwrap(),
            max_relative = 1e-9
        );
    }
    assert_eq!((t.t_start_s, t.t_end_s, t.nodes), (0.0, 1.0, 11));
}

#[test]
fn nrmse_sees_phase_that_table2_does_not() {
    let t = grid(1.0, 1e-3);
    let sine = |phase: f64| {
        Series::new(
            t.clone(),
            t.iter().map(|x| (TAU * 5.0 * x + phase).sin()).collect(),
        )
        .unwrap()
    };
    let (a, b) = (sine(PI), sine(0.0));
    let (ra, rb) = (a.rms().unwrap(), b.rms().unwrap());
    assert!(table2_percent(ra, rb).unwrap() < 1e-9);
    assert_relative_eq!(nrmse(&a, &b).unwrap(), 2.0, epsilon = 1e-9);
}

#[test]
fn zero_reference_is_an_error_or_a_blank_cell() {
    let t = grid(1.0, 0.1);
    let z = Series::new(t.clone(), vec![0.0; t.len()]).unwrap();
    let one = Series::new(t.clone(), vec![1.0; t.len()]).unwrap();
    assert!(matches!(
        nrmse(&one, &z),
        Err(CompareError::ZeroReference { .. })
    ));
    let (m, _) = paper_pair();
    let zero = constant_loads(Vector3::zeros(), Vector3::zeros());
    let table = disturbance_table(&m, &zero).unwrap();
    assert!(
        table
            .rows()
            .all(|r| r.nrmse.is_none() && r.percent_diff.is_none())
    );
}

proptest! {
    /// NRMSE of identical inputs is 0 and of a scaled copy s·x is |s − 1|, componentwise
    /// and as a vector, whatever the signal.
    #[test]
    fn nrmse_of_a_scaled_copy_is_the_scale_error(
        s in -3.0f64..3.0,
        coef in proptest::collection::vec(-5.0f64..5.0, 6),
        n in 5usize..200,
    ) {
        let t: Vec<f64> = (0..n).map(|i| (i as f64).powf(1.3) * 1e-3).collect();
        let x: Vec<Vector3<f64>> = t.iter().map(|&tt| Vector3::new(
            coef[0] + (7.0 * tt).sin(), coef[1] * tt + coef[2], coef[3] * (3.0 * tt).cos() + coef[4] * tt * tt + 1e-3,
        )).collect();
        prop_assume!(coef[5].is_finite());
        let r = Series::new(t.clone(), x.clone()).unwrap();
        let m = Series::new(t.clone(), x.iter().map(|v| v * s).collect()).unwrap();
        prop_assert!(vector_nrmse(&r, &r).unwrap() == 0.0);
        prop_assert!((vector_nrmse(&m, &r).unwrap() - (s - 1.0).abs()).abs() < 1e-12);
        for i in 0..3 {
            let (mi, ri) = (m.component(i), r.component(i));
            if ri.rms().unwrap() > 0.0 {
                prop_assert!((nrmse(&mi, &ri).unwrap() - (s - 1.0).abs()).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn e_omega_nrmse_of_a_scaled_deviation_is_the_scale_error() {
    let t = grid(1.0, 1e-3);
    let w_ff = Vector3::new(10.0, 0.03, 0.03);
    let dev = |t: f64| Vector3::new(-0.5 * t, 0.02 * (9.0 * t).sin(), 0.01 * t * t);
    let traj = |s: f64| {
        sat_only(&t, |tt| {
            body(
                Vector3::zeros(),
                Vector3::zeros(),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 10.0 * tt),
                w_ff + dev(tt) * s,
            )
        })
    };
    let ff = traj(0.0);
    let reference = traj(1.0);
    assert_eq!(e_omega_nrmse(&reference, &reference, &ff).unwrap(), 0.0);
    assert_relative_eq!(
        e_omega_nrmse(&traj(1.3), &reference, &ff).unwrap(),
        0.3,
        epsilon = 1e-12
    );
    assert!(matches!(
        e_omega_nrmse(&reference, &ff, &ff),
        Err(CompareError::ZeroReference { .. })
    ));
}
