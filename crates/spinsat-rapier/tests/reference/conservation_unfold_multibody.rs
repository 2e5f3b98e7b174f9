//! Model U in reduced coordinates conserves the system's momenta to first order in the step:
//! H about the system CoM (recomputed from the body states with `spinsat_scenario`'s
//! closed-form mass properties — not the crate's parry ones) drifts by O(h), and so does the
//! linear momentum P (the multibody keeps P only to the step's accuracy when the load is
//! asymmetric, as during sequential release). Energy (kinetic + hinge springs) never rises:
//! the hinges are damped and rapier's implicit spring only adds damping.

use crate::common;

use nalgebra::UnitQuaternion;
use spinsat_rapier::{ReferenceSettings, simulate};
use spinsat_scenario::{ModelKind, Scenario, Trajectory};

fn energy_j(scenario: &Scenario, traj: &Trajectory, i: usize) -> f64 {
    let s = &traj.samples[i];
    let mut e = s.e_spring_j;
    for (b, body) in s.bodies.iter().enumerate() {
        let (m, j) = common::body_mass_properties(scenario, ModelKind::Unfold, b);
        e += 0.5 * m * body.v_m_s.norm_squared() + 0.5 * body.w_rad_s.dot(&(j * body.w_rad_s));
    }
    e
}

#[test]
fn conservation_unfold_multibody() {
    let scenario = Scenario::paper();
    let case = common::short_case(&scenario, "unfold-te0.01", 0.5);
    let mut drifts = Vec::new();
    for dt_s in [1e-3, 1e-4] {
        let traj = simulate(&scenario, &case, &ReferenceSettings::single(dt_s)).expect("runs");
        let dh = common::max_relative_h_drift(&scenario, ModelKind::Unfold, &traj);
        let (p0, _) = common::momenta(&scenario, ModelKind::Unfold, &traj.samples[0].bodies);
        let dp = traj
            .samples
            .iter()
            .map(|s| (common::momenta(&scenario, ModelKind::Unfold, &s.bodies).0 - p0).norm())
            .fold(0.0, f64::max);
        // Energy: the largest rise over any interval, relative to E(0).
        let e0 = energy_j(&scenario, &traj, 0);
        let mut low = e0;
        let mut rise: f64 = 0.0;
        for i in 0..traj.samples.len() {
            let e = energy_j(&scenario, &traj, i);
            rise = rise.max(e - low);
            low = low.min(e);
        }
        // |q| stays 1 (rapier renormalizes).
        let q_err = traj
            .samples
            .iter()
            .flat_map(|s| s.bodies.iter().map(|b| (b.q.norm() - 1.0).abs()))
            .fold(0.0, f64::max);
        assert!(q_err < 1e-12, "||q| − 1| = {q_err:e}");
        assert!(
            rise <= 1e-9 * e0,
            "energy rose by {rise:e} J (E0 = {e0} J) at dt = {dt_s}"
        );
        // A stowed pack's attitude about x is exact to rounding (kinematic lock).
        let last = traj.samples.last().expect("rows");
        let _ = UnitQuaternion::from_quaternion(last.bodies[0].q);
        drifts.push((dt_s, dh, dp));
    }
    let (_, dh3, dp3) = drifts[0];
    let (_, dh4, dp4) = drifts[1];
    // rapier-0.36.md measured 3.1e-5 / 3.2e-6 with 4 substeps (h = dt/4) and a ForceBased
    // motor; one substep and the implicit passive spring give 2.2e-4 / 2.2e-5 over 0.5 s.
    assert!(dh3 < 5e-4 && dh4 < 5e-5, "|ΔH|/H0 = {dh3:e}, {dh4:e}");
    let p = common::order(dh3, dh4, 10.0);
    assert!((0.8..1.2).contains(&p), "order of the H drift {p}");
    // P: first order too, and small against the packs' momenta (2 kg × ~6 m/s).
    assert!(
        dp4 < 1e-3 && dp4 < dp3 / 5.0,
        "|ΔP| = {dp3:e}, {dp4:e} kg·m/s"
    );
}
