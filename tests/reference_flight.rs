//! The reference for the new cases (docs/physics.md §10, §11): the hinge latch and the whole
//! flight of model U, each the coupled model against the rapier reference at what the
//! reference's accuracy allows, and the reference's own conservation through them. (The
//! stuck IPS, `unfold-stuck3`, is a case of the fixture: `reference` judges it with the
//! others at the default bars.)

use spinsat_compare::{
    Bars, Measure, Subject, VerdictTable, asymmetry, audit, audit_flight, judge,
    reference_tolerances,
};
use spinsat_newton_euler::{Model, Settings, simulate, simulate_flight};
use spinsat_rapier::ReferenceSettings;
use spinsat_scenario::{Case, Scenario, Trajectory};

fn verdict(s: &Scenario, case: &Case, model: &Trajectory, reference: &Trajectory) -> VerdictTable {
    let ff = simulate(s, case, Model::FreeFlight, &Settings::default()).unwrap();
    judge(
        s,
        case,
        &Subject::new("coupled", model),
        &Subject::new("reference", reference),
        &ff,
        &Bars::default_for(case.model),
    )
    .unwrap()
}

/// The latch: both runs of the reference's Richardson pair lock at the instants the pair
/// locates, extrapolated, so the latched angle is the extrapolation of two O(h) angles. The
/// agreement with the coupled model halves with the reference's step (measured: max |Δα|
/// 2.3e-6 rad at the default 1e-5 s, 1.1e-6 rad at 5e-6 s; F_d NRMSE 1.7e-6, 9.6e-7) — the
/// difference is the reference's error. The bars are five times the default's: max |Δα|
/// 1e-5 rad, F_d and M_d NRMSE 1e-5 (e_ω keeps the default 1e-6). The reference conserves P
/// and H through the locks within its tolerances.
#[test]
fn reference_latch_agrees_at_its_accuracy() {
    let s = Scenario::paper();
    let mut case = s.case("unfold-te0.01").unwrap().clone();
    case.latch = true;
    case.end_s = 0.4;
    let coupled = simulate(&s, &case, Model::Coupled, &Settings::default()).unwrap();
    let mut diff = Vec::new();
    for dt in [1e-5, 5e-6] {
        let settings = ReferenceSettings {
            dt_s: dt,
            ..Default::default()
        };
        let r = spinsat_rapier::simulate(&s, &case, &settings).unwrap();
        let v = verdict(&s, &case, &coupled, &r);
        let (ew, fd, md, da) = (
            v.value(Measure::EOmega).unwrap(),
            v.value(Measure::Fd).unwrap(),
            v.value(Measure::Md).unwrap(),
            v.value(Measure::HingeAngle).unwrap(),
        );
        println!("dt {dt}: e_ω {ew:.2e}, F_d {fd:.2e}, M_d {md:.2e}, max |Δα| {da:.2e}");
        diff.push(da);
        if dt == 1e-5 {
            assert!(
                ew <= 1e-6 && fd <= 1e-5 && md <= 1e-5 && da <= 1e-5,
                "{}",
                v.render_markdown()
            );
            let a = audit(&s, &case, &r).unwrap();
            for t in reference_tolerances() {
                let c = t.check(&a);
                assert!(c.pass, "{c}");
            }
            // Every hinge latched: α stays at its latched angle.
            let last = &r.samples.last().unwrap().hinges;
            assert!(
                last.iter()
                    .all(|h| h.alpha_rad.abs() <= 1e-5 && h.alpha_dot_rad_s.abs() <= 1e-6)
            );
        }
    }
    assert!(
        diff[0] / diff[1] >= 1.6,
        "the difference does not shrink with the step: {diff:?}"
    );
}

/// The flight of model U through its stages — covers separating, the deployment, 6.5 s of
/// free flight — passes the default verdict against the reference; the reference's audit of
/// every stage (covers included) is within its tolerances and each separation adds ½ μ ΔV²
/// to 1e-6; the nutation angle and the spin rate of the two agree to 1e-5 and 1e-7. (The
/// reference costs ≈ 0.7 s per simulated second: the full minute is
/// `cargo run --release --example flight_reference`, measured in its rustdoc.)
#[test]
fn reference_flight_agrees_and_conserves() {
    flight_agrees_and_conserves(8.0);
}

/// The same on the whole minute of flight (the reference ≈ 40 s of one core).
#[test]
#[ignore = "thorough tier: the minute-long flight against the reference"]
fn reference_whole_flight_agrees_and_conserves() {
    flight_agrees_and_conserves(60.0);
}

fn flight_agrees_and_conserves(end_s: f64) {
    let s = Scenario::paper();
    let mut case = s.case("flight-unfold").unwrap().clone();
    assert!(end_s <= case.end_s);
    case.end_s = end_s;
    let c = simulate_flight(&s, &case, Model::Coupled, &Settings::default()).unwrap();
    let r = spinsat_rapier::simulate_flight(&s, &case, &Default::default()).unwrap();
    let v = verdict(&s, &case, &c.flight.trajectory, &r.trajectory);
    assert!(v.passed(), "{}", v.render_markdown());
    let a = audit_flight(&s, &case, &r).unwrap();
    for st in &a.stages {
        assert!(
            st.momentum_drift_rel <= 1e-5 && st.angular_momentum_drift_rel <= 1e-5,
            "{st:?}"
        );
        assert!(st.energy_rise_rel <= 1e-4, "{st:?}");
    }
    assert_eq!(a.separations.len(), 3);
    for sep in &a.separations {
        assert!(sep.rel_error() <= 1e-6, "{sep:?}");
    }
    let ac = asymmetry(&s, &case, &c.flight.trajectory, Some(&c.flight.covers)).unwrap();
    let ar = asymmetry(&s, &case, &r.trajectory, Some(&r.covers)).unwrap();
    let worst = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .map(|(a, b)| ((a - b) / a).abs())
            .fold(0.0, f64::max)
    };
    let (theta, spin) = (
        worst(&ac.nutation_rad, &ar.nutation_rad),
        worst(&ac.spin_rate_rad_s, &ar.spin_rate_rad_s),
    );
    println!("θ {theta:.2e}, spin rate {spin:.2e}");
    assert!(theta <= 1e-5 && spin <= 1e-7);
}
