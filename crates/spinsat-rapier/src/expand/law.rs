//! The connection law of model E: the 6-DOF spring–damper and the tension-only stop of one
//! IPS evaluated at one state, and the satellite's loads (F_d, M_d, e_spring) that follow
//! from the connections and the locks.

use nalgebra::{Matrix3, Vector3, Vector6};
use spinsat_scenario::BodyState;

use crate::model::ExpandModel;
use crate::run::{RowFlags, unit};

/// The connection law of one IPS evaluated at one state.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Connection {
    /// Force on the IPS at its CoM, N frame, N.
    pub f_ips_n: Vector3<f64>,
    /// Torque on the IPS about its CoM, N frame, N·m.
    pub m_ips_n: Vector3<f64>,
    /// Force on the satellite, N frame, N.
    pub f_sat_n: Vector3<f64>,
    /// Torque on the satellite about the satellite's CoM, N frame, N·m.
    pub m_sat_n: Vector3<f64>,
    /// Tie stretch δ = s − L_max, m.
    pub delta_m: f64,
    /// Tie stretch rate δ̇, m/s.
    #[allow(dead_code)] // read by the tests
    pub delta_dot_m_s: f64,
    /// Tension if the tie were taut, k δ + c δ̇, N.
    pub tension_if_taut_n: f64,
    /// Tension applied (0 when slack), N.
    pub tension_n: f64,
    /// Spring + stop potential, J.
    pub energy_j: f64,
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// J_r⁻ᵀ(θ): with dθ/dt = J_r⁻¹(θ) ω_rel the torque conjugate to ∂V/∂θ is −J_r⁻ᵀ ∂V/∂θ.
/// J_r⁻¹ = I + ½[θ]× + (1/θ² − (1 + cos θ)/(2 θ sin θ)) [θ]×².
fn right_jacobian_inv_transpose(theta: &Vector3<f64>) -> Matrix3<f64> {
    let a = theta.norm();
    let s = skew(theta);
    let c2 = if a < 1e-4 {
        1.0 / 12.0 + a * a / 720.0
    } else {
        1.0 / (a * a) - (1.0 + a.cos()) / (2.0 * a * a.sin())
    };
    let jr_inv = Matrix3::identity() + 0.5 * s + c2 * s * s;
    jr_inv.transpose()
}

/// The connection of IPS `k` (coupled formulation) at the given states.
pub(crate) fn connection(
    model: &ExpandModel,
    k: usize,
    sat: &BodyState,
    ips: &BodyState,
    taut: bool,
) -> Connection {
    let q0 = unit(&sat.q);
    let qk = unit(&ips.q);
    let dq = q0.inverse() * qk;
    let rho = q0.inverse() * (ips.r_m - sat.r_m);
    let delta = dq.inverse() * (rho - model.anchor_m[k]);
    let delta_dot = qk.inverse() * (ips.v_m_s - sat.v_m_s - q0 * sat.w_rad_s.cross(&rho));
    let theta = dq.scaled_axis();
    let w_rel = ips.w_rad_s - dq.inverse() * sat.w_rad_s;
    let y = Vector6::new(delta.x, delta.y, delta.z, theta.x, theta.y, theta.z);
    let y_dot = Vector6::new(
        delta_dot.x,
        delta_dot.y,
        delta_dot.z,
        w_rel.x,
        w_rel.y,
        w_rel.z,
    );
    let g = model.stiffness[k] * y;
    let d = model.damping[k] * y_dot;
    let g_delta = g.fixed_rows::<3>(0).into_owned();
    let g_theta = g.fixed_rows::<3>(3).into_owned();
    let f_k = -g_delta - d.fixed_rows::<3>(0);
    let m_k = delta.cross(&g_delta)
        - right_jacobian_inv_transpose(&theta) * g_theta
        - d.fixed_rows::<3>(3);
    let f_spring_n = qk * f_k;
    let m_spring_n = qk * m_k;

    // Stop tie from a_k to the IPS CoM.
    let a_n = sat.r_m + q0 * model.tie_m[k];
    let u = ips.r_m - a_n;
    let s = u.norm();
    let u_hat = if s > 0.0 { u / s } else { Vector3::zeros() };
    let v_a = sat.v_m_s + q0 * sat.w_rad_s.cross(&model.tie_m[k]);
    let delta_m = s - model.tie_length_m;
    let delta_dot_m_s = u_hat.dot(&(ips.v_m_s - v_a));
    let tension_if_taut_n = model.stop_k_n_per_m * delta_m + model.stop_c_n_s_per_m * delta_dot_m_s;
    let tension_n = if taut { tension_if_taut_n } else { 0.0 };
    let f_stop_n = -u_hat * tension_n;

    let lever_n = ips.r_m - sat.r_m;
    let energy_j = 0.5 * y.dot(&(model.stiffness[k] * y))
        + if delta_m > 0.0 {
            0.5 * model.stop_k_n_per_m * delta_m * delta_m
        } else {
            0.0
        };
    Connection {
        f_ips_n: f_spring_n + f_stop_n,
        m_ips_n: m_spring_n,
        f_sat_n: -f_spring_n - f_stop_n,
        m_sat_n: -m_spring_n - lever_n.cross(&f_spring_n) - (a_n - sat.r_m).cross(&f_stop_n),
        delta_m,
        delta_dot_m_s,
        tension_if_taut_n,
        tension_n,
        energy_j,
    }
}

/// F_d, M_d (B0) and e_spring at one state. The released IPS act through their
/// connections; the locked ones ride with the satellite, so the satellite's acceleration
/// follows from the Newton–Euler equations of the composite (satellite + locked IPS) under
/// the released connections, and F_d = m0 a0, M_d = J0 ω̇0 + ω0 × J0 ω0 (lock loads included).
pub(crate) fn loads(
    model: &ExpandModel,
    bodies: &[BodyState],
    flags: &RowFlags,
) -> (Vector3<f64>, Vector3<f64>, f64) {
    let sat = &bodies[0];
    let q0 = unit(&sat.q);
    let mut f_b = Vector3::zeros();
    let mut m_b = Vector3::zeros();
    let mut energy_j = 0.0;
    for k in 0..model.n {
        if flags.released[k] {
            let c = connection(model, k, sat, &bodies[k + 1], flags.taut[k]);
            f_b += q0.inverse() * c.f_sat_n;
            m_b += q0.inverse() * c.m_sat_n;
            energy_j += c.energy_j;
        } else {
            energy_j += locked_energy_j(model, k);
        }
    }
    let locked: Vec<bool> = flags.released.iter().map(|r| !r).collect();
    let comp = model.composite(&locked);
    let w = sat.w_rad_s;
    let c = comp.com_m;
    let tau_c = m_b - c.cross(&f_b);
    let j_c = comp.inertia_kg_m2;
    let wdot = j_c
        .try_inverse()
        .map_or(Vector3::zeros(), |inv| inv * (tau_c - w.cross(&(j_c * w))));
    let a_c = f_b / comp.mass_kg;
    let a0 = a_c + wdot.cross(&(-c)) + w.cross(&w.cross(&(-c)));
    let j0 = model.satellite.inertia_kg_m2;
    let fd = a0 * model.satellite.mass_kg;
    let md = j0 * wdot + w.cross(&(j0 * w));
    (fd, md, energy_j)
}

/// Spring potential of every IPS locked at its stowed pose, J.
pub(crate) fn stowed_energy_j(model: &ExpandModel) -> f64 {
    (0..model.n).map(|k| locked_energy_j(model, k)).sum()
}

/// Spring potential of a locked IPS (Δ = (stowed − anchor) in B0, θ = 0).
fn locked_energy_j(model: &ExpandModel, k: usize) -> f64 {
    let d = model.stowed_m[k] - model.anchor_m[k];
    let y = Vector6::new(d.x, d.y, d.z, 0.0, 0.0, 0.0);
    0.5 * y.dot(&(model.stiffness[k] * y))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::body_state;
    use nalgebra::{Matrix6, UnitQuaternion};
    use spinsat_scenario::Scenario;

    fn model() -> ExpandModel {
        let scenario = Scenario::paper();
        let case = scenario.case("expand-te0.01").unwrap().clone();
        ExpandModel::new(&scenario, &case)
    }

    fn states() -> (BodyState, BodyState) {
        let q0 = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3);
        let qk = q0 * UnitQuaternion::from_euler_angles(0.2, 0.1, -0.15);
        let sat = body_state(
            Vector3::new(0.01, -0.02, 0.03),
            Vector3::new(0.1, 0.2, -0.1),
            *q0.quaternion(),
            Vector3::new(10.0, 0.03, 0.03),
        );
        let ips = body_state(
            sat.r_m + q0 * Vector3::new(0.05, 0.85, 0.1),
            Vector3::new(-3.0, 4.0, 1.0),
            *qk.quaternion(),
            Vector3::new(9.0, 0.5, -0.2),
        );
        (sat, ips)
    }

    #[test]
    fn right_jacobian_maps_relative_rate_to_rotation_vector_rate() {
        // θ(δR·exp(ε ŵ)) = θ + ε J_r⁻¹(θ) w + O(ε²).
        let theta = Vector3::new(0.7, -0.4, 1.1);
        let w = Vector3::new(0.3, 0.8, -0.5);
        let eps = 1e-6;
        let r = UnitQuaternion::from_scaled_axis(theta);
        let plus = (r * UnitQuaternion::from_scaled_axis(w * eps)).scaled_axis();
        let minus = (r * UnitQuaternion::from_scaled_axis(-w * eps)).scaled_axis();
        let numeric = (plus - minus) / (2.0 * eps);
        let analytic = right_jacobian_inv_transpose(&theta).transpose() * w;
        assert!(
            (numeric - analytic).norm() < 1e-8,
            "{numeric} vs {analytic}"
        );
    }

    #[test]
    fn conservative_wrench_derives_from_the_potential() {
        // Anisotropic stiffness, no damping, stop slack: the force on the IPS is −∂V/∂r_k and
        // its torque −∂V/∂φ (φ a body-frame rotation of the IPS), by central differences.
        let mut m = model();
        let a = Matrix6::from_fn(|i, j| ((i * 7 + j * 3) % 5) as f64 - 2.0);
        m.stiffness[0] = a * a.transpose() + Matrix6::identity() * 10.0;
        m.damping[0] = Matrix6::zeros();
        let (sat, ips) = states();
        let c = connection(&m, 0, &sat, &ips, false);
        let v = |ips: &BodyState| connection(&m, 0, &sat, ips, false).energy_j;
        let h = 1e-6;
        for axis in 0..3 {
            let mut dr = Vector3::zeros();
            dr[axis] = h;
            let (mut p, mut q) = (ips, ips);
            p.r_m += dr;
            q.r_m -= dr;
            let f = -(v(&p) - v(&q)) / (2.0 * h);
            assert!(
                (f - c.f_ips_n[axis]).abs() < 1e-5 * c.f_ips_n.norm(),
                "force {axis}"
            );
            let qk = unit(&ips.q);
            let mut dphi = Vector3::zeros();
            dphi[axis] = h;
            p = ips;
            q = ips;
            p.q = *(qk * UnitQuaternion::from_scaled_axis(dphi)).quaternion();
            q.q = *(qk * UnitQuaternion::from_scaled_axis(-dphi)).quaternion();
            let m_body = -(v(&p) - v(&q)) / (2.0 * h);
            let m_analytic = qk.inverse() * c.m_ips_n;
            assert!(
                (m_body - m_analytic[axis]).abs() < 1e-5 * c.m_ips_n.norm(),
                "torque {axis}"
            );
        }
    }

    #[test]
    fn connection_is_an_action_reaction_pair() {
        // Zero net force and zero net torque about any point: angular momentum is exact.
        let m = model();
        let (sat, ips) = states();
        let c = connection(&m, 0, &sat, &ips, true);
        assert!((c.f_ips_n + c.f_sat_n).norm() < 1e-9 * c.f_ips_n.norm());
        let about_origin =
            c.m_ips_n + ips.r_m.cross(&c.f_ips_n) + c.m_sat_n + sat.r_m.cross(&c.f_sat_n);
        assert!(
            about_origin.norm() < 1e-9 * c.f_ips_n.norm(),
            "{about_origin}"
        );
        // Stop law T = k δ + c δ̇ along the tie.
        let expected = m.stop_k_n_per_m * c.delta_m + m.stop_c_n_s_per_m * c.delta_dot_m_s;
        assert_eq!(c.tension_n, expected);
    }

    #[test]
    fn dampers_never_deliver_power() {
        // Spring off: the connection's power on the pair, F·(v_k − v_sat(r_k)) + torques, is ≤ 0.
        let mut m = model();
        m.stiffness[0] = Matrix6::zeros();
        let (sat, ips) = states();
        let c = connection(&m, 0, &sat, &ips, false);
        let q0 = unit(&sat.q);
        let w0_n = q0 * sat.w_rad_s;
        let wk_n = unit(&ips.q) * ips.w_rad_s;
        let power = c.f_ips_n.dot(&ips.v_m_s)
            + c.m_ips_n.dot(&wk_n)
            + c.f_sat_n.dot(&sat.v_m_s)
            + c.m_sat_n.dot(&w0_n);
        assert!(power <= 0.0, "{power}");
    }
}
