//! Shared helpers of the model tests: momentum, angular momentum and energy recomputed
//! from the body states of a trajectory and the scenario's mass properties.
#![allow(dead_code)]

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use spinsat_scenario::{ModelKind, Sample, Scenario};

/// Inertia of each body in its own frame: satellite first.
pub fn inertias(s: &Scenario, model: ModelKind) -> Vec<(f64, Matrix3<f64>)> {
    let mut v = vec![(s.satellite.mass_kg, s.satellite.inertia_kg_m2)];
    for k in 0..s.ips.count {
        let mp = match model {
            ModelKind::Unfold => s.unfold_pack_mass_properties(k),
            ModelKind::Expand => s.expand_ips_mass_properties(),
        };
        v.push((mp.mass_kg, mp.inertia_kg_m2));
    }
    v
}

/// (P, H about the system CoM, kinetic energy) of one sample.
pub fn momenta(inertia: &[(f64, Matrix3<f64>)], s: &Sample) -> (Vector3<f64>, Vector3<f64>, f64) {
    let m_tot: f64 = inertia.iter().map(|(m, _)| m).sum();
    let c = s
        .bodies
        .iter()
        .zip(inertia)
        .map(|(b, (m, _))| b.r_m * *m)
        .fold(Vector3::zeros(), |a, b| a + b)
        / m_tot;
    let mut p = Vector3::zeros();
    let mut h = Vector3::zeros();
    let mut e = 0.0;
    for (b, (m, j)) in s.bodies.iter().zip(inertia) {
        let r = UnitQuaternion::new_normalize(b.q);
        p += b.v_m_s * *m;
        h += r * (j * b.w_rad_s) + (b.r_m - c).cross(&(b.v_m_s * *m));
        e += 0.5 * m * b.v_m_s.norm_squared() + 0.5 * b.w_rad_s.dot(&(j * b.w_rad_s));
    }
    (p, h, e)
}
