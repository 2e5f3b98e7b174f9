//! Deterministic markdown: fixed significant figures, snapshot-stable tables.

use nalgebra::Vector3;
use spinsat_compare::{
    Tolerance, audit, disturbance_table, fmt_sig, render_audit, render_duration, render_table,
};
use spinsat_scenario::{ModelKind, Scenario};

use crate::common::{body, case, rest, sat_only};
use crate::nrmse_and_table2::paper_pair;

#[test]
fn fmt_sig_is_fixed_significant_figures() {
    assert_eq!(fmt_sig(74.5123, 4), "74.51");
    assert_eq!(fmt_sig(15395.0, 5), "15395");
    assert_eq!(fmt_sig(2.98413, 5), "2.9841");
    assert_eq!(fmt_sig(9.9996, 4), "10.00");
    assert_eq!(fmt_sig(1.5e5, 3), "1.50e5");
    assert_eq!(fmt_sig(-3.2e-7, 2), "-3.2e-7");
    assert_eq!(fmt_sig(0.00123, 2), "0.0012");
    assert_eq!(fmt_sig(0.0, 3), "0");
    assert_eq!(fmt_sig(f64::NAN, 3), "NaN");
    assert_eq!(fmt_sig(f64::NEG_INFINITY, 3), "-inf");
}

#[test]
fn table2_markdown_snapshot() {
    let (model, reference) = paper_pair();
    let t = disturbance_table(&model, &reference).unwrap();
    insta::assert_snapshot!("paper_table2", render_table(&t, "paper's model", "FE"));
}

#[test]
fn audit_markdown_snapshot_with_pass_and_fail() {
    // A lone satellite coasting at 1 m/s (exact numbers), kicked to 1.1 m/s at one row.
    let mut s = Scenario::paper();
    s.ips.count = 0;
    let times: Vec<f64> = (0..=10).map(|i| i as f64 * 0.1).collect();
    let mut t = sat_only(&times, |tt| {
        body(
            Vector3::new(tt, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            nalgebra::UnitQuaternion::identity(),
            Vector3::zeros(),
        )
    });
    t.samples[5].bodies[0].v_m_s.x = 1.1;
    let _ = rest();
    let a = audit(&s, &case(&s, ModelKind::Unfold), &t).unwrap();
    let md = render_audit(
        &a,
        &[
            Tolerance::momentum(1e-9),
            Tolerance::angular_momentum(1e-9),
            Tolerance::quaternion_norm(1e-12),
        ],
    );
    assert!(md.contains("**FAIL**") && md.contains("| pass |"));
    insta::assert_snapshot!("coasting_kick_audit", md);
}

#[test]
fn duration_paragraph_states_the_definition() {
    let d = spinsat_compare::DeploymentDuration {
        model: "unfold",
        rule: "a rule".into(),
        t_first_release_s: 0.0,
        t_settled_s: Some(0.591234),
        duration_s: Some(0.591234),
        t_last_slackening_s: None,
    };
    assert_eq!(
        render_duration(&d),
        "Deployment duration (model unfold): 0.5912 s (first release 0 s → settled 0.591234 s). Definition: a rule.\n"
    );
}
