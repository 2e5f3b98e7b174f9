//! The conservation audit of every analytic model on every case, recomputed from the body
//! states (spinsat-compare never trusts a number a model reports about itself): total
//! momentum and angular momentum about the system CoM are invariants of the coupled models
//! and of free flight, the energy never rises; the published formulations break angular
//! momentum by percents and the gate says so with their numbers. Snapshots hold the
//! summaries (drifts at round-off bucketed, physics to 3 significant figures); the hard
//! thresholds are the plain asserts beside them.

use std::collections::BTreeMap;

use spinsat_compare::{Audit, analytic_tolerances, audit};
use spinsat_newton_euler::Model;

/// A drift as a snapshot entry: below 1e-12 it is round-off and only its bucket is kept
/// (the exact digits differ between machines); above, three significant figures.
fn drift(x: f64) -> String {
    if x < 1e-12 {
        "<1e-12 (round-off)".into()
    } else {
        format!("{x:.2e}")
    }
}

fn summary(a: &Audit) -> BTreeMap<&'static str, String> {
    BTreeMap::from([
        ("E0_J", format!("{:.3e}", a.e0_j)),
        ("H0_N_m_s", format!("{:.3e}", a.h0_n_m_s.norm())),
        ("momentum_drift_rel", drift(a.momentum_drift_rel())),
        (
            "angular_momentum_drift_rel",
            drift(a.angular_momentum_drift_rel()),
        ),
        ("energy_rise_rel", drift(a.energy_rise_rel())),
        ("energy_change_rel", drift(a.energy_drift_rel())),
        ("quaternion_norm_error", drift(a.max_q_norm_error)),
        ("spring_energy_mismatch_rel", drift(a.spring_mismatch_rel())),
    ])
}

#[test]
fn conservation_audit_of_every_model_and_case() {
    let s = crate::shared::paper();
    for case in &s.cases {
        let mut summaries = BTreeMap::new();
        for model in [Model::Coupled, Model::Paper, Model::FreeFlight] {
            let traj = crate::shared::analytic(case, model);
            let a = audit(s, case, traj).unwrap();
            let what = format!("{} {}", case.name, model.as_str());
            match model {
                Model::Coupled | Model::FreeFlight => {
                    // The analytic bars (spinsat_compare::analytic_tolerances: ΔP ≤ 1e-11,
                    // ΔH ≤ 1e-12, energy rise ≤ 1e-12, ||q| − 1| ≤ 1e-12), each with its
                    // measured value in the message.
                    for t in analytic_tolerances() {
                        let v = t.check(&a);
                        assert!(v.pass, "{what}: {v}");
                    }
                    assert!(
                        a.spring_mismatch_rel() <= 1e-10,
                        "{what}: e_spring disagrees with the states: {:e}",
                        a.spring_mismatch_rel()
                    );
                }
                Model::Paper => {
                    // The teeth: the published equations lose angular momentum.
                    assert!(
                        a.angular_momentum_drift_rel() > 1e-4,
                        "{what}: |ΔH|/|H0| = {:e} — the gate cannot tell it from the coupled model",
                        a.angular_momentum_drift_rel()
                    );
                    assert!(
                        a.energy_rise_rel() > 1e-4,
                        "{what}: energy rise {:e}",
                        a.energy_rise_rel()
                    );
                }
            }
            assert!(
                a.max_q_norm_error <= 1e-12,
                "{what}: ||q| − 1| = {:e}",
                a.max_q_norm_error
            );
            summaries.insert(model.as_str(), summary(&a));
        }
        insta::assert_yaml_snapshot!(format!("audit-{}", case.name), summaries);
    }
}
