//! The reference for the new cases (docs/physics.md §10, §11): the hinge latch and the whole
//! flights of models U and E, each the coupled model against the rapier reference at what the
//! reference's accuracy allows, and the reference's own conservation through them. (The
//! stuck IPS, `unfold-stuck3`, is a case of the fixture: `reference` judges it with the
//! others at the default bars.)

use spinsat_compare::{
    Bars, FlightSubject, Measure, Subject, VerdictTable, audit, audit_flight, judge, judge_flight,
    reference_tolerances,
};
use spinsat_newton_euler::{FlightRun, Model, Settings, simulate, simulate_flight};
use spinsat_rapier::ReferenceSettings;
use spinsat_scenario::{Case, FlightTrajectory, ModelKind, Scenario, Trajectory};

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

/// The coupled model's settings for a flight judged against the reference: model U at the
/// default tolerance, model E at rtol 1e-10 (its global error 10–100× below the tolerance,
/// docs/physics.md §8: far below the reference's).
fn coupled_settings(case: &Case) -> Settings {
    match case.model {
        ModelKind::Unfold => Settings::default(),
        ModelKind::Expand => Settings::adaptive(1e-10, 1e-11),
    }
}

/// Two wrong flight models, each the coupled model with one error of the separation or of
/// the covers: `m_c-impulse` ejects each cover with J = m_c ΔV (the reduced mass μ_c of
/// docs/physics.md §11 forgotten: the cover's speed relative to N instead of relative to
/// the satellite point it sat on, 0.3–0.5 % too fast); `cover-mass` carries cover 1 with
/// a mass 1 % heavy (the rest's recoil at each separation and the angular momentum the
/// cover takes away change with it).
fn wrong_flights(s: &Scenario, case: &Case, right: &FlightRun) -> Vec<(&'static str, FlightRun)> {
    let mut impulse = s.clone();
    for sep in &right.separations {
        let c = &mut impulse.covers[sep.cover];
        c.separation_speed_m_s *= c.mass_kg / sep.effective_mass_kg;
    }
    let mut heavy = s.clone();
    heavy.covers[0].mass_kg *= 1.01;
    [("m_c-impulse", impulse), ("cover-mass", heavy)]
        .into_iter()
        .map(|(name, w)| {
            let run = simulate_flight(&w, case, Model::Coupled, &coupled_settings(case)).unwrap();
            (name, run)
        })
        .collect()
}

fn flight_verdict(
    s: &Scenario,
    case: &Case,
    name: &str,
    model: &FlightTrajectory,
    reference: &FlightTrajectory,
    bars: &Bars,
) -> VerdictTable {
    let ff = simulate(s, case, Model::FreeFlight, &Settings::default()).unwrap();
    judge_flight(
        s,
        case,
        &FlightSubject::new(name, model),
        &FlightSubject::new("reference", reference),
        &ff,
        bars,
    )
    .unwrap()
}

/// The flight of model U through its stages — covers separating, the deployment from
/// 1.5 s, free flight to 4 s — passes the flight's default verdict against the reference (θ, the spin
/// rate, each departed cover's CoM velocity and rate besides the case's measures); the two
/// wrong flight models fail it on the measures their error moves (`m_c-impulse`: the
/// covers' velocity, 640× its bar, while every case measure passes; `cover-mass`: the
/// covers' velocity, 106×, and the satellite's F_d, 6.7e-3 against 1e-6). The
/// reference's audit of every stage (covers included) is within its tolerances and each
/// separation adds ½ μ ΔV² to 1e-6. (The values and bars are in the rustdoc of
/// `Bars::default_for_flight`; `cargo run --release --example flight_reference -- --wrong`
/// prints the tables.)
#[test]
fn reference_flight_agrees_and_conserves() {
    flight_agrees_and_conserves(
        "flight-unfold",
        4.0,
        &Bars::default_for_flight(ModelKind::Unfold),
    );
}

/// The same on the whole minute of flight (the reference ≈ 75 s of one core), at the bars
/// of the long flight: e_ω 1e-5 and M_d 2e-5 NRMSE, θ 2.5e-6 rad and the covers' rate
/// 1e-5, about four times the difference the reference's own O(h²) error makes over the
/// minute (measured in the rustdoc of examples/flight_reference.rs).
#[test]
#[ignore = "thorough tier: the minute-long flight against the reference"]
fn reference_whole_flight_agrees_and_conserves() {
    let mut bars = Bars::default_for_flight(ModelKind::Unfold);
    bars.set(Measure::EOmega, 1e-5).unwrap();
    bars.set(Measure::Md, 2e-5).unwrap();
    bars.set(Measure::Nutation, 2.5e-6).unwrap();
    bars.set(Measure::CoverRate, 1e-5).unwrap();
    flight_agrees_and_conserves("flight-unfold", 60.0, &bars);
}

/// The flight of model E to 2 s — the covers separating, the deployment with every stop
/// pulse, the first half second after it — passes the flight's default verdict against the
/// reference, and the two wrong flight models fail it (as for model U).
#[test]
fn reference_expand_flight_agrees_and_conserves() {
    flight_agrees_and_conserves(
        "flight-expand",
        2.0,
        &Bars::default_for_flight(ModelKind::Expand),
    );
}

/// The flight of model E to 12 s: 10.5 s after the deployment with the ties taut (the
/// reference ≈ 16 s of one core). θ is judged at 2e-7 rad, four times the 4.9e-8 rad the
/// reference's own error makes by 12 s (halving its step divides it by 4.1: its O(h²)
/// error, measured in the rustdoc of `Bars::default_for_flight`); every other bar is the
/// flight's default.
#[test]
#[ignore = "thorough tier: 12 s of model E's flight against the reference (the stiff taut ties)"]
fn reference_long_expand_flight_agrees_and_conserves() {
    let mut bars = Bars::default_for_flight(ModelKind::Expand);
    bars.set(Measure::Nutation, 2e-7).unwrap();
    flight_agrees_and_conserves("flight-expand", 12.0, &bars);
}

fn flight_agrees_and_conserves(name: &str, end_s: f64, bars: &Bars) {
    let s = Scenario::paper();
    let mut case = s.case(name).unwrap().clone();
    assert!(end_s <= case.end_s);
    case.end_s = end_s;
    let c = simulate_flight(&s, &case, Model::Coupled, &coupled_settings(&case)).unwrap();
    let r = spinsat_rapier::simulate_flight(&s, &case, &Default::default()).unwrap();
    let v = flight_verdict(&s, &case, "coupled", &c.flight, &r, bars);
    println!("{name} to {end_s} s:\n{}", v.render_markdown());
    assert!(v.passed(), "{}", v.render_markdown());
    for m in [
        Measure::Nutation,
        Measure::SpinRate,
        Measure::CoverVelocity,
        Measure::CoverRate,
    ] {
        assert!(
            v.value(m).is_some(),
            "{m:?} not computed: {}",
            v.render_markdown()
        );
    }
    for (wrong, w) in wrong_flights(&s, &case, &c) {
        let v = flight_verdict(&s, &case, wrong, &w.flight, &r, bars);
        println!("{wrong}:\n{}", v.render_markdown());
        // Both errors show on the covers' velocity (106× and 640× its bar at every length
        // measured); only the mass moves the satellite (its loads, 60× and more over their
        // bars): m_c ΔV passes every line of the case.
        assert!(
            v.failures().any(|l| l.measure == Measure::CoverVelocity),
            "{wrong} does not fail on the covers' velocity: {}",
            v.render_markdown()
        );
        let case_line_fails = v.failures().any(|l| !l.measure.is_flight());
        assert_eq!(
            case_line_fails,
            wrong == "cover-mass",
            "{wrong}: {}",
            v.render_markdown()
        );
    }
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
}
