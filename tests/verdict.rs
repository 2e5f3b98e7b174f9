//! The verdict's edges, on the analytic models and the committed reference goldens: a
//! file must belong to its case (span, model columns, release instants) or it is refused;
//! the case is inferred for every case of the fixture, and refused with the candidates
//! when it cannot be; a minimal file (t, the satellite's state, F_d, M_d) is judged on
//! what it holds; a file too coarse to resolve the stop pulses is refused; the bars are
//! validated. The verdict's yes and no on right and wrong models is in `reference.rs`
//! (live rapier runs) and `golden.rs` (the goldens).

use std::path::Path;

use spinsat_compare::golden::{decimate, decimation};
use spinsat_compare::{
    Bars, CompareError, Measure, Status, Subject, VerdictTable, infer_case, judge,
};
use spinsat_newton_euler::{Model, Settings, simulate};
use spinsat_scenario::{Case, Columns, ModelKind, Scenario, Trajectory};

use crate::shared;

/// `model` on `case` at the default settings: the binary's shared run when the scenario is
/// the default fixture, else a run of its own.
fn run(s: &Scenario, case: &Case, model: Model) -> Trajectory {
    if s == shared::paper() && s.cases.contains(case) {
        shared::analytic(case, model).clone()
    } else {
        simulate(s, case, model, &Settings::default()).unwrap()
    }
}

fn reference_golden(case: &Case) -> Trajectory {
    shared::reference_golden(case).clone()
}

fn judge_against_golden(
    s: &Scenario,
    case: &Case,
    subject: &Subject<'_>,
) -> Result<VerdictTable, CompareError> {
    let g = reference_golden(case);
    let ff = run(s, case, Model::FreeFlight);
    judge(
        s,
        case,
        subject,
        &Subject::new("reference golden", &g),
        &ff,
        &Bars::default_for(case.model),
    )
}

/// The file with only t, the satellite's state, F_d and M_d (written and read back).
fn minimal(traj: &Trajectory) -> (Trajectory, Columns) {
    let mut text = Vec::new();
    traj.write_csv_to(&mut text).unwrap();
    let text = String::from_utf8(text).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| {
            **h == "t" || h.starts_with("sat_") || h.starts_with("fd_") || h.starts_with("md_")
        })
        .map(|(i, _)| i)
        .collect();
    let mut out = String::new();
    for line in std::iter::once(header.join(",").as_str()).chain(lines) {
        let cells: Vec<&str> = line.split(',').collect();
        let row: Vec<&str> = keep.iter().map(|&i| cells[i]).collect();
        out += &row.join(",");
        out.push('\n');
    }
    Trajectory::read_csv_partial_from(out.as_bytes(), Path::new("minimal.csv")).unwrap()
}

#[test]
fn verdict_refuses_a_file_that_does_not_cover_the_case() {
    let s = Scenario::paper();
    let case = s.case("unfold-te0.01").unwrap();
    let mut cut = reference_golden(case);
    cut.samples.retain(|x| x.t_s <= 0.1);
    let full = reference_golden(case);
    let ff = run(&s, case, Model::FreeFlight);
    for (a, b) in [(&cut, &full), (&full, &cut)] {
        let e = judge(
            &s,
            case,
            &Subject::new("a", a),
            &Subject::new("b", b),
            &ff,
            &Bars::default_for(case.model),
        )
        .unwrap_err();
        let text = e.to_string();
        assert!(
            matches!(e, CompareError::NotOfCase { .. }) && text.contains("spans [0, 0.1] s"),
            "{text}"
        );
    }
}

#[test]
fn verdict_refuses_a_model_u_file_in_a_model_e_case() {
    let s = Scenario::paper();
    let u = run(&s, s.case("unfold-te0.01").unwrap(), Model::Coupled);
    let e_case = s.case("expand-te0.01").unwrap();
    let err = judge_against_golden(&s, e_case, &Subject::new("u.csv", &u)).unwrap_err();
    assert!(err.to_string().contains("hinge columns"), "{err}");
}

#[test]
fn verdict_refuses_a_file_with_other_release_instants() {
    // The same case in a fixture that releases at 0.05 s intervals: the file must not be
    // judged as `unfold-te0.01` (0.01 s), and no case of the default fixture fits it.
    let s = Scenario::paper();
    let text =
        spinsat_scenario::PAPER_FIXTURE_TOML.replacen("interval_s = 0.01", "interval_s = 0.05", 1);
    let other = Scenario::from_toml_str(&text, "other.toml").unwrap();
    let traj = run(&other, other.case("unfold-te0.01").unwrap(), Model::Coupled);
    let subject = Subject::new("other.csv", &traj);
    let err = judge_against_golden(&s, s.case("unfold-te0.01").unwrap(), &subject).unwrap_err();
    assert!(
        err.to_string().contains("ips2") && err.to_string().contains("release"),
        "{err}"
    );
    let err = infer_case(&s, &[subject]).unwrap_err();
    assert!(err.to_string().contains("no case fits"), "{err}");
}

#[test]
fn verdict_infers_every_case_of_the_fixture() {
    let s = Scenario::paper();
    for case in &s.cases {
        let traj = run(&s, case, Model::Coupled);
        let found = infer_case(&s, &[Subject::new("coupled", &traj)]).unwrap();
        assert_eq!(found.name, case.name);
        // Named explicitly, a case the file does not belong to is refused.
        for other in s.cases.iter().filter(|c| c.name != case.name) {
            let g = reference_golden(other);
            let ff = run(&s, other, Model::FreeFlight);
            let e = judge(
                &s,
                other,
                &Subject::new("coupled", &traj),
                &Subject::new("golden", &g),
                &ff,
                &Bars::default_for(other.model),
            );
            assert!(
                matches!(e, Err(CompareError::NotOfCase { .. })),
                "{} judged as {}",
                case.name,
                other.name
            );
        }
    }
}

#[test]
fn verdict_judges_a_minimal_file_on_what_it_holds() {
    let s = Scenario::paper();
    for name in ["unfold-te0.01", "expand-te0.01"] {
        let case = s.case(name).unwrap();
        let (t, cols) = minimal(&run(&s, case, Model::Coupled));
        assert_eq!(
            cols,
            Columns {
                ips_states: 0,
                hinges: 0,
                e_spring: false
            }
        );
        let subject = Subject::with_columns("minimal.csv", &t, cols);
        // Its case cannot be told from its release instants …
        let err = infer_case(&s, &[subject]).unwrap_err().to_string();
        assert!(
            err.contains("all fit") && err.contains("release instants"),
            "{err}"
        );
        // … but named, it is judged on e_ω (and F_d, M_d for U).
        let v = judge_against_golden(&s, case, &subject).unwrap();
        println!("{}", v.render_markdown());
        assert!(v.passed(), "{}", v.render_markdown());
        assert_eq!(v.line(Measure::EOmega).unwrap().status, Status::Pass);
        let not_computed: Vec<Measure> = v
            .lines
            .iter()
            .filter(|l| l.status == Status::NotComputed)
            .map(|l| l.measure)
            .collect();
        match case.model {
            ModelKind::Unfold => {
                assert_eq!(v.line(Measure::Fd).unwrap().status, Status::Pass);
                assert_eq!(v.line(Measure::Md).unwrap().status, Status::Pass);
                assert_eq!(not_computed, vec![Measure::HingeAngle]);
            }
            ModelKind::Expand => {
                // The pulses need the IPS states; the loads outside them are judged with the
                // reference's pulse windows.
                assert!(not_computed.contains(&Measure::PulseOnset));
                assert_eq!(
                    v.line(Measure::FdOutsidePulses).unwrap().status,
                    Status::Pass
                );
                assert_eq!(
                    v.line(Measure::MdOutsidePulses).unwrap().status,
                    Status::Pass
                );
            }
        }
        assert!(v.not_checked.iter().any(|n| n.contains("release instants")));
        // A minimal paper form still fails on what it holds.
        let (p, pc) = minimal(&run(&s, case, Model::Paper));
        let v =
            judge_against_golden(&s, case, &Subject::with_columns("paper.csv", &p, pc)).unwrap();
        assert!(!v.passed() && v.failures().any(|l| l.measure == Measure::EOmega));
    }
}

#[test]
fn verdict_refuses_a_file_that_does_not_resolve_the_pulses() {
    // The coupled model thinned like an analytic golden (0.25 ms in the bursts): too few
    // rows inside a 0.3 ms pulse to measure its impulse and peak.
    let s = Scenario::paper();
    let case = s.case("expand-te0.01").unwrap();
    let traj = run(&s, case, Model::Coupled);
    let thin = decimate(&traj, &decimation(&s, case, &traj, false).unwrap());
    let err = judge_against_golden(&s, case, &Subject::new("thin.csv", &thin)).unwrap_err();
    assert!(
        matches!(err, CompareError::CannotJudge { .. }) && err.to_string().contains("rows"),
        "{err}"
    );
}

#[test]
fn verdict_bars_are_validated() {
    let mut u = Bars::default_for(ModelKind::Unfold);
    for bad in [f64::NAN, f64::INFINITY, -1e-3, 0.0] {
        assert!(u.set_nrmse(bad).is_err(), "{bad}");
    }
    assert!(
        u.set_assignment("pulse-onset=2e-7").is_err(),
        "not a model-U measure"
    );
    assert!(u.set_assignment("e-omega").is_err());
    assert!(u.set_assignment("nonsense=1").is_err());
    assert!(u.set_assignment("e-omega=x").is_err());
    u.set_assignment("e-omega=2e-6").unwrap();
    assert_eq!(u.get(Measure::EOmega), Some(2e-6));
    let mut e = Bars::default_for(ModelKind::Expand);
    e.set_assignment("pulse-onset=2e-7").unwrap();
    assert_eq!(e.get(Measure::PulseOnset), Some(2e-7));
    assert!(e.set_assignment("hinge-angle=1e-6").is_err());
}
