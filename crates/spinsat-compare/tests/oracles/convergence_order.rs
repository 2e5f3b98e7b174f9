//! Convergence-order estimators recover the order of synthetic errors c·h^p.

use approx::assert_relative_eq;
use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;
use spinsat_compare::{
    CompareError, Norm, Quantity, order_known, order_three, orders_known, orders_three, richardson,
    trajectory_distance, trajectory_order_three, trajectory_orders_known,
};

use crate::common::{body, grid, sat_only};

proptest! {
    #[test]
    fn known_exact_value_recovers_p(c in 1e-6f64..1e3, p in 0.5f64..8.0, h in 1e-4f64..0.1, r in 1.5f64..4.0) {
        let e = |h: f64| c * h.powf(p);
        let got = order_known([h, h / r], [e(h), e(h / r)]).unwrap();
        prop_assert!((got - p).abs() < 1e-9, "{got} vs {p}");
    }

    #[test]
    fn three_runs_recover_p_and_richardson_the_limit(
        x_star in -10.0f64..10.0, c in 0.1f64..10.0, p in 1.0f64..5.0, r in 1.5f64..3.0,
    ) {
        let h1 = 0.1;
        let x = |h: f64| x_star + c * h.powf(p);
        let hs = [h1, h1 / r, h1 / (r * r)];
        let got = order_three(hs.map(x), hs).unwrap();
        prop_assert!((got - p).abs() < 1e-6, "{got} vs {p}");
        let lim = richardson(x(hs[1]), x(hs[2]), r, got);
        prop_assert!((lim - x_star).abs() < 1e-6 * (1.0 + x_star.abs()));
    }
}

#[test]
fn sequences_give_one_order_per_pair_or_triple() {
    let h: [f64; 4] = [0.1, 0.05, 0.025, 0.0125];
    let e: Vec<f64> = h.iter().map(|h| 3.0 * h.powi(4)).collect();
    for p in orders_known(&h, &e).unwrap() {
        assert_relative_eq!(p, 4.0, epsilon = 1e-12);
    }
    let x: Vec<f64> = h.iter().map(|h| 1.0 + 3.0 * h.powi(2)).collect();
    let ps = orders_three(&x, &h).unwrap();
    assert_eq!(ps.len(), 2);
    for p in ps {
        assert_relative_eq!(p, 2.0, epsilon = 1e-9);
    }
}

#[test]
fn degenerate_inputs_are_errors() {
    assert!(matches!(
        order_known([0.1, 0.05], [1e-3, 0.0]),
        Err(CompareError::InvalidInput { .. })
    ));
    assert!(order_known([0.1, 0.1], [1e-3, 1e-4]).is_err());
    assert!(order_known([0.1, -0.05], [1e-3, 1e-4]).is_err());
    assert!(order_three([1.0, 1.0, 1.0], [0.4, 0.2, 0.1]).is_err());
    let err = order_three([1.0, 1.1, 1.11], [0.4, 0.2, 0.05]).unwrap_err();
    assert!(err.to_string().contains("constant ratio"), "{err}");
    assert!(orders_known(&[0.1], &[1.0]).is_err());
}

fn run(h: f64, p: f64) -> spinsat_scenario::Trajectory {
    sat_only(&grid(2.0, 0.01), move |t| {
        let e = 0.7 * h.powf(p);
        body(
            Vector3::new(t.sin(), t.cos(), t) + Vector3::new((3.0 * t).sin(), t * t, 1.0) * e,
            Vector3::new(t.cos(), -t.sin(), 1.0) * (1.0 + e),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 10.0 * t + e),
            Vector3::new(10.0, 0.0, e),
        )
    })
}

#[test]
fn trajectory_orders_recover_p_with_known_and_unknown_exact_solutions() {
    let p = 4.0;
    let exact = run(0.0, p);
    let hs = [0.02, 0.01, 0.005];
    let runs: Vec<_> = hs.iter().map(|h| run(*h, p)).collect();
    for (q, norm) in [
        (Quantity::Position(0), Norm::Max),
        (Quantity::Velocity(0), Norm::Rms),
        (Quantity::Attitude(0), Norm::Final),
        (Quantity::AngularVelocity(0), Norm::Max),
    ] {
        let pairs: Vec<(f64, &spinsat_scenario::Trajectory)> =
            hs.iter().copied().zip(runs.iter()).collect();
        for got in trajectory_orders_known(&pairs, &exact, q, norm, None).unwrap() {
            assert!((got - p).abs() < 1e-4, "{q:?} {norm:?}: {got}");
        }
        let got = trajectory_order_three([pairs[0], pairs[1], pairs[2]], q, norm, None).unwrap();
        assert!((got - p).abs() < 1e-4, "{q:?} {norm:?}: {got}");
    }
    assert!(matches!(
        trajectory_distance(&exact, &exact, Quantity::Position(3), Norm::Max, None),
        Err(CompareError::BodyCount { .. })
    ));
}
