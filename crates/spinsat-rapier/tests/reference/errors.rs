//! Bad input is an error naming what is wrong, never a panic: settings out of range name the
//! field; a model-E step beyond the explicit stop's stability limit is refused up front; a
//! run that blows up stops with the time and the body.

use crate::common;

use spinsat_rapier::{ReferenceError, ReferenceSettings, convergence_study, simulate};
use spinsat_scenario::Scenario;

fn field_of(e: ReferenceError) -> &'static str {
    match e {
        ReferenceError::BadSettings { field, .. } => field,
        other => panic!("expected BadSettings, got {other}"),
    }
}

#[test]
fn bad_settings_name_the_field() {
    let scenario = Scenario::paper();
    let u = scenario.case("unfold-te0.01").expect("case");
    let e = scenario.case("expand-te0.01").expect("case");
    for (dt, field) in [(0.0, "dt_s"), (-1e-4, "dt_s"), (f64::NAN, "dt_s")] {
        let s = ReferenceSettings {
            dt_s: dt,
            ..Default::default()
        };
        assert_eq!(field_of(simulate(&scenario, u, &s).unwrap_err()), field);
    }
    let s = ReferenceSettings {
        substeps: 0,
        ..Default::default()
    };
    assert_eq!(
        field_of(simulate(&scenario, u, &s).unwrap_err()),
        "substeps"
    );
    let s = ReferenceSettings {
        richardson_ratio: 1,
        ..Default::default()
    };
    assert_eq!(
        field_of(simulate(&scenario, u, &s).unwrap_err()),
        "richardson_ratio"
    );
    let s = ReferenceSettings {
        expand_dt_s: 1e-3,
        ..Default::default()
    };
    let err = simulate(&scenario, e, &s).unwrap_err();
    assert!(err.to_string().contains("stability limit"), "{err}");
    assert!(field_of(err).starts_with("expand_dt_s"));
    let s = ReferenceSettings {
        expand_pulse_refinement: 0,
        ..Default::default()
    };
    assert_eq!(
        field_of(simulate(&scenario, e, &s).unwrap_err()),
        "expand_pulse_refinement"
    );
    assert_eq!(
        field_of(convergence_study(&scenario, u, &[1e-3]).unwrap_err()),
        "dts"
    );
    assert_eq!(
        field_of(convergence_study(&scenario, u, &[1e-3, 1e-3]).unwrap_err()),
        "dts"
    );
}

#[test]
fn divergence_names_time_and_body() {
    // A 6-DOF spring of 1e12 N/m on 2 kg, no stop, stepped explicitly at 1e-5 s (ω h ≈ 7):
    // the IPS blows up within a few steps of its release.
    let scenario = common::paper_with(&[
        ("force_disp_n_per_m = 150.0", "force_disp_n_per_m = 1.0e12"),
        ("stiffness_n_per_m = 1.0e8", "stiffness_n_per_m = 0.0"),
        ("damping_n_s_per_m = 2.828e4", "damping_n_s_per_m = 0.0"),
    ]);
    let case = common::short_case(&scenario, "expand-te0.01", 0.01);
    let s = ReferenceSettings {
        expand_pulse_refinement: 1,
        ..Default::default()
    };
    match simulate(&scenario, &case, &s) {
        Err(ReferenceError::Diverged { t_s, body, .. }) => {
            assert!(t_s > 0.0 && t_s < 0.01, "{t_s}");
            assert!(body.starts_with("ips") || body == "sat", "{body}");
        }
        other => panic!("expected a divergence, got {other:?}"),
    }
}
