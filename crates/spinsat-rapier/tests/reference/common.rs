//! Helpers shared by the oracle tests: fixture variants, momenta from body states (with the
//! scenario's closed-form mass properties, independent of the parry shapes the crate uses).
#![allow(dead_code)]

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use spinsat_scenario::{BodyState, Case, ModelKind, Scenario, Trajectory};

/// The paper fixture with some `key = value` lines of `[satellite]` replaced.
pub fn paper_with(replacements: &[(&str, &str)]) -> Scenario {
    let mut text = spinsat_scenario::PAPER_FIXTURE_TOML.to_string();
    for (from, to) in replacements {
        assert!(text.contains(from), "fixture has no `{from}`");
        text = text.replacen(from, to, 1);
    }
    Scenario::from_toml_str(&text, "<test fixture>").expect("test fixture is valid")
}

/// `name` with its horizon cut to `end_s`.
pub fn short_case(scenario: &Scenario, name: &str, end_s: f64) -> Case {
    let mut case = scenario.case(name).expect("case exists").clone();
    case.end_s = end_s;
    case
}

/// Mass and central inertia (in its own frame) of body `b` (0 = satellite), from
/// `spinsat_scenario`'s closed forms.
pub fn body_mass_properties(
    scenario: &Scenario,
    model: ModelKind,
    b: usize,
) -> (f64, Matrix3<f64>) {
    if b == 0 {
        let mp = scenario.satellite.mass_properties();
        return (mp.mass_kg, mp.inertia_kg_m2);
    }
    let mp = match model {
        ModelKind::Unfold => scenario.unfold_pack_mass_properties(b - 1),
        ModelKind::Expand => scenario.expand_ips_mass_properties(),
    };
    (mp.mass_kg, mp.inertia_kg_m2)
}

/// Total linear momentum P and angular momentum H about the system CoM, in N.
pub fn momenta(
    scenario: &Scenario,
    model: ModelKind,
    bodies: &[BodyState],
) -> (Vector3<f64>, Vector3<f64>) {
    let mut m_tot = 0.0;
    let mut c = Vector3::zeros();
    let mut p = Vector3::zeros();
    for (b, s) in bodies.iter().enumerate() {
        let (m, _) = body_mass_properties(scenario, model, b);
        m_tot += m;
        c += s.r_m * m;
        p += s.v_m_s * m;
    }
    c /= m_tot;
    let mut h = Vector3::zeros();
    for (b, s) in bodies.iter().enumerate() {
        let (m, j) = body_mass_properties(scenario, model, b);
        let q = UnitQuaternion::from_quaternion(s.q);
        h += q * (j * s.w_rad_s) + (s.r_m - c).cross(&(s.v_m_s * m));
    }
    (p, h)
}

/// max_t |H(t) − H(0)| / |H(0)| over a trajectory.
pub fn max_relative_h_drift(scenario: &Scenario, model: ModelKind, traj: &Trajectory) -> f64 {
    let (_, h0) = momenta(scenario, model, &traj.samples[0].bodies);
    traj.samples
        .iter()
        .map(|s| (momenta(scenario, model, &s.bodies).1 - h0).norm() / h0.norm())
        .fold(0.0, f64::max)
}

/// log10(a/b) / log10(ratio): the measured order of two errors at steps differing by `ratio`.
pub fn order(e_coarse: f64, e_fine: f64, ratio: f64) -> f64 {
    (e_coarse / e_fine).ln() / ratio.ln()
}
