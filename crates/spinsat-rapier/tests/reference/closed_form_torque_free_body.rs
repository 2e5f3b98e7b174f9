//! A single torque-free rigid body, J = diag(27, 49.625, 49.625) kg·m² (the paper's bare
//! satellite), spinning at ω = (10, 0.03, 0.03) rad/s about its minor axis, integrated by
//! the crate's rapier rigid-body path (the free-flight run of a fixture whose IPS are
//! massless). Oracles: angular momentum in N is conserved, and the body rates follow the
//! axisymmetric closed form ω_x = Ω, ω_y + iω_z = (ω_y0 + iω_z0)·e^{iλt},
//! λ = Ω(J_x − J_t)/J_t — both to first order in the step.

use crate::common;

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use spinsat_rapier::{ReferenceSettings, free_flight};

const J_X: f64 = 27.0;
const J_T: f64 = 49.625;

fn closed_form(t_s: f64) -> Vector3<f64> {
    let omega = 10.0;
    let lambda = omega * (J_X - J_T) / J_T;
    let (s, c) = (lambda * t_s).sin_cos();
    let (y0, z0) = (0.03, 0.03);
    Vector3::new(omega, y0 * c - z0 * s, y0 * s + z0 * c)
}

/// (max |ΔH|/|H0|, max ‖ω − ω_closed‖) over 2 s at step `dt_s`.
fn errors(dt_s: f64) -> (f64, f64) {
    // IPS of 1e-12 kg: the composite is the bare satellite to 1e-12 relative.
    let scenario = common::paper_with(&[("mass_kg = 2.0", "mass_kg = 1.0e-12")]);
    let case = common::short_case(&scenario, "expand-te0.01", 2.0);
    let traj = free_flight(&scenario, &case, &ReferenceSettings::single(dt_s)).expect("runs");
    let j = Matrix3::from_diagonal(&Vector3::new(J_X, J_T, J_T));
    let h = |i: usize| {
        let s = &traj.samples[i].bodies[0];
        UnitQuaternion::from_quaternion(s.q) * (j * s.w_rad_s)
    };
    let h0 = h(0);
    let mut dh: f64 = 0.0;
    let mut dw: f64 = 0.0;
    for (i, s) in traj.samples.iter().enumerate() {
        dh = dh.max((h(i) - h0).norm() / h0.norm());
        dw = dw.max((s.bodies[0].w_rad_s - closed_form(s.t_s)).norm());
    }
    (dh, dw)
}

#[test]
fn closed_form_torque_free_body() {
    let (dh3, dw3) = errors(1e-3);
    let (dh4, dw4) = errors(1e-4);
    // rapier-0.36.md measured |ΔH|/H0 1.4e-6 / 1.4e-7 and body-rate errors 2.2e-4 / 2.2e-5
    // rad/s at 1e-3 / 1e-4 s with 4 substeps (h = dt/4); with one substep, 4× that.
    assert!(dh3 < 1e-5 && dh4 < 1e-6, "|ΔH|/H0 = {dh3:e}, {dh4:e}");
    assert!(dw3 < 1.5e-3 && dw4 < 1.5e-4, "‖Δω‖ = {dw3:e}, {dw4:e}");
    let (p_h, p_w) = (common::order(dh3, dh4, 10.0), common::order(dw3, dw4, 10.0));
    assert!((0.8..1.2).contains(&p_h), "order of the H drift {p_h}");
    assert!((0.8..1.2).contains(&p_w), "order of the rate error {p_w}");
}
