//! After the deployment of model U the assembly is one rigid, axisymmetric body (three
//! identical packs at 120°, levers radial) with the deployed inertia J_dep of
//! `spinsat_scenario`'s closed forms; its spin is then ω_x = H·x̂_B0 / J_x,dep, and since |H|
//! is conserved through the deployment, ω_x = √(|H0|² − (J_t,dep |ω_t|)²) / J_x,dep with
//! H0 = J_stowed·ω0 of the initial state. Spinning up 6 kg outward lowers the spin from
//! 10 rad/s by several percent.

use crate::common;

use nalgebra::{UnitQuaternion, Vector3};
use spinsat_rapier::{ReferenceSettings, simulate};
use spinsat_scenario::{ModelKind, Pose, Scenario};

#[test]
fn closed_form_final_spin() {
    let scenario = Scenario::paper();
    let case = scenario.case("unfold-te0.01").expect("case");
    // Richardson of 1e-3 s and 1e-4 s (a plain run at 1e-4 s is 2e-4 rad/s off).
    let settings = ReferenceSettings {
        dt_s: 1e-4,
        ..Default::default()
    };
    let traj = simulate(&scenario, case, &settings).expect("runs");
    let last = traj.samples.last().expect("rows");
    // Deployed and at rest relative to the satellite (2 % of α0 is the deployment criterion).
    for h in &last.hinges {
        assert!(
            h.alpha_rad.abs() < 1e-3 && h.alpha_dot_rad_s.abs() < 1e-3,
            "{h:?}"
        );
    }
    let (_, com, j_dep) = scenario.composite(ModelKind::Unfold, Pose::Deployed);
    assert!(com.norm() < 1e-12);
    let (j_x, j_t) = (j_dep[(0, 0)], j_dep[(1, 1)]);
    assert!((j_dep[(2, 2)] - j_t).abs() < 1e-12 * j_t, "axisymmetric");

    let (_, h_end) = common::momenta(&scenario, ModelKind::Unfold, &last.bodies);
    let sat = &last.bodies[0];
    let x_axis = UnitQuaternion::from_quaternion(sat.q) * Vector3::x();
    let spin = sat.w_rad_s.x;
    let from_h_end = h_end.dot(&x_axis) / j_x;
    // Closed form from the initial state.
    let (_, _, j_stowed) = scenario.composite(ModelKind::Unfold, Pose::Stowed);
    let h0 = j_stowed * scenario.satellite.omega0_rad_s;
    let w_t = (sat.w_rad_s.y.powi(2) + sat.w_rad_s.z.powi(2)).sqrt();
    let from_h0 = (h0.norm_squared() - (j_t * w_t).powi(2)).sqrt() / j_x;
    // Residual hinge motion (|α| ~ 1e-5 rad, |α̇| ~ 1e-4 rad/s) and the extrapolation's
    // error (~1e-6 rad/s): agreement to ~1e-6 relative.
    assert!(
        (spin - from_h_end).abs() < 2e-6 * spin,
        "{spin} vs H·x/J_x = {from_h_end}"
    );
    assert!(
        (spin - from_h0).abs() < 2e-6 * spin,
        "{spin} vs |H0| closed form {from_h0}"
    );
    // And the drop itself: J_x,stowed/J_x,dep of the initial spin, several percent.
    let expected_drop = 1.0 - j_stowed[(0, 0)] / j_x;
    let drop = 1.0 - spin / 10.0;
    assert!(
        (drop - expected_drop).abs() < 1e-4,
        "drop {drop} vs {expected_drop}"
    );
    assert!(drop > 0.03);
}
