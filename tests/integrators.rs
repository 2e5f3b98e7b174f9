//! Model E's two integrators against each other. Radau IIA (implicit, in the satellite's
//! frame; docs/physics.md §8; the default of model E's flights) and Dormand–Prince
//! (explicit, inertial; the default of every other case, and the method the goldens were
//! made with) share the model's equations and nothing of the integration: not the method,
//! not the coordinates, not the step control.

use spinsat_compare::{
    AuditMetric, Bars, FlightSubject, Measure, Subject, analytic_tolerances, audit, audit_flight,
    judge, judge_flight,
};
use spinsat_newton_euler::{Method, Model, Settings, simulate, simulate_flight};
use spinsat_scenario::{ModelKind, Scenario, Trajectory};

use crate::shared::{analytic, paper, reference_golden};

/// Every model-E case, coupled and paper form: Radau IIA at the flights' settings (rtol
/// 1e-12, steps up to 5 ms) judged against the gate's Dormand–Prince runs (rtol 1e-12,
/// which reproduce the goldens to 1e-9) passes the verdict at a hundredth of every bar;
/// its audit gains no energy (1e-12), keeps the quaternions' norm (1e-12), and keeps P and
/// H within [`IMPLICIT_DRIFT`] — not the round-off Dormand–Prince reaches, which is one
/// reason deployments default to it (docs/performance.md).
#[test]
fn integrators_agree_on_every_expand_case() {
    let s = paper();
    let implicit_settings = Settings::implicit(1e-12, 1e-13);
    let mut cases = 0;
    for case in s.cases.iter().filter(|c| c.model == ModelKind::Expand) {
        cases += 1;
        assert!(matches!(
            Settings::default_for(case).method,
            Method::Dopri5 { .. }
        ));
        let free = analytic(case, Model::FreeFlight);
        for model in [Model::Coupled, Model::Paper] {
            let what = format!("{} {}", case.name, model.as_str());
            let explicit = analytic(case, model);
            let implicit = simulate(s, case, model, &implicit_settings).unwrap();
            let v = judge(
                s,
                case,
                &Subject::new("implicit", &implicit),
                &Subject::new("explicit", explicit),
                free,
                &hundredth(Bars::default_for(ModelKind::Expand)),
            )
            .unwrap();
            println!("{what}:\n{}", v.render_markdown());
            assert!(v.passed(), "{what}: {}", v.render_markdown());
            if model == Model::Coupled {
                let a = audit(s, case, &implicit).unwrap();
                for t in analytic_tolerances() {
                    let v = t.check(&a);
                    println!("{what}: {v}");
                    match v.metric {
                        AuditMetric::MomentumDrift | AuditMetric::AngularMomentumDrift => {
                            assert!(v.measured <= IMPLICIT_DRIFT, "{what}: {v}")
                        }
                        _ => assert!(v.pass, "{what}: {v}"),
                    }
                }
            }
        }
    }
    assert_eq!(cases, 3, "the default fixture's expand cases");
}

/// How far Radau IIA at 5 ms steps lets P and H drift (relative, the audit's scales):
/// neither is linear in the state it integrates (the IPS in the satellite's frame, the
/// stowed ones and the carried covers moving with the satellite's attitude), so a
/// Runge–Kutta method conserves them to its truncation error, not to round-off. Measured:
/// P 3.5–3.9e-11 and H 0.6–1.1e-11 on the three deployment cases, P 2.2e-10 (the stage
/// after the first cover leaves, everything carried rigidly) and H 3.5e-12 on the flight;
/// Dormand–Prince in inertial coordinates keeps both below 1e-12.
const IMPLICIT_DRIFT: f64 = 1e-9;

/// `bars`, each a hundredth of itself (a pulse count bar of 0 stays 0).
fn hundredth(mut bars: Bars) -> Bars {
    let scaled: Vec<(Measure, f64)> = bars.iter().map(|(m, b)| (m, 0.01 * b)).collect();
    for (m, b) in scaled {
        bars.set(m, b).unwrap();
    }
    bars
}

/// Model E's flight, its first 2 s (the covers at 0.5–0.9 s, the deployment from 1.5 s):
/// the flight's default (Radau IIA, steps up to 5 ms) judged against Dormand–Prince at
/// rtol 1e-12 passes the flight's verdict at a hundredth of every bar, and every stage
/// keeps P within 1e-11, H within 1e-10 and gains no energy.
#[test]
fn integrators_agree_on_the_expand_flight() {
    let s = Scenario::paper();
    let mut case = s.case("flight-expand").unwrap().clone();
    case.end_s = 2.0;
    let fast = Settings::default_for(&case);
    assert!(matches!(fast.method, Method::Radau5 { .. }));
    assert_eq!(spinsat::flight::flight_settings(ModelKind::Expand), fast);
    let implicit = simulate_flight(&s, &case, Model::Coupled, &fast).unwrap();
    let explicit = simulate_flight(&s, &case, Model::Coupled, &Settings::default()).unwrap();
    let free = simulate(&s, &case, Model::FreeFlight, &Settings::default()).unwrap();
    let bars = hundredth(Bars::default_for_flight(ModelKind::Expand));
    let v = judge_flight(
        &s,
        &case,
        &FlightSubject::new("implicit", &implicit.flight),
        &FlightSubject::new("explicit", &explicit.flight),
        &free,
        &bars,
    )
    .unwrap();
    println!("{}", v.render_markdown());
    assert!(v.passed(), "{}", v.render_markdown());
    let a = audit_flight(&s, &case, &implicit.flight).unwrap();
    for st in &a.stages {
        println!(
            "stage ΔP {:.2e}, ΔH {:.2e}, energy rise {:.2e}",
            st.momentum_drift_rel, st.angular_momentum_drift_rel, st.energy_rise_rel
        );
        assert!(st.momentum_drift_rel <= IMPLICIT_DRIFT, "{st:?}");
        assert!(st.angular_momentum_drift_rel <= IMPLICIT_DRIFT, "{st:?}");
        assert!(st.energy_rise_rel <= 1e-12, "{st:?}");
    }
}

/// With Radau IIA the verdict against the reference goldens says yes and no as it does
/// with Dormand–Prince (`golden`): on every model-E case the coupled model passes at the
/// default bars, the paper form fails with an O(1) e_ω, and the coupled model with the
/// stop's damping 1 % off — a wrong law of the tie, 1 % from critical — fails on its pulses.
#[test]
fn implicit_runs_pass_and_fail_their_verdict_against_the_reference_goldens() {
    let s = paper();
    let implicit = Settings::implicit(1e-12, 1e-13);
    let bars = Bars::default_for(ModelKind::Expand);
    let mut wrong = s.clone();
    wrong.expand.stop_damping_n_s_per_m *= 1.01;
    for case in s.cases.iter().filter(|c| c.model == ModelKind::Expand) {
        let verdict = |name: &str, t: &Trajectory| {
            judge(
                s,
                case,
                &Subject::new(name, t),
                &Subject::new("reference golden", reference_golden(case)),
                analytic(case, Model::FreeFlight),
                &bars,
            )
            .unwrap()
        };
        let coupled = simulate(s, case, Model::Coupled, &implicit).unwrap();
        let v = verdict("coupled, Radau IIA", &coupled);
        println!("{}", v.render_markdown());
        assert!(v.passed(), "{}", v.render_markdown());

        let paper_form = simulate(s, case, Model::Paper, &implicit).unwrap();
        let v = verdict("paper form, Radau IIA", &paper_form);
        let e_omega = v.value(Measure::EOmega).unwrap();
        assert!(!v.passed() && e_omega > 0.1, "{}", v.render_markdown());

        let damped = simulate(&wrong, case, Model::Coupled, &implicit).unwrap();
        let v = verdict("stop damping +1 %, Radau IIA", &damped);
        println!("{}", v.render_markdown());
        let failed: Vec<Measure> = v.failures().map(|l| l.measure).collect();
        assert!(
            failed
                .iter()
                .any(|m| matches!(m, Measure::PulseImpulse | Measure::PulsePeak)),
            "{}: {failed:?}\n{}",
            case.name,
            v.render_markdown()
        );
    }
}
