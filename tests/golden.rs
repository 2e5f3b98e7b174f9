//! Golden trajectories (fixtures/golden/, made by `spinsat golden`; see its README): the
//! analytic models at their default settings must reproduce their tight-accuracy goldens
//! to 1e-9 — the refactor check. The reference's own error (~1e-6) is far larger than a
//! refactor's drift, so this is what catches a change of the physics or the integrator.

use spinsat_compare::golden::{analytic_path, check};
use spinsat_newton_euler::Model;
use spinsat_scenario::Trajectory;

use crate::shared::{analytic, golden_dir, paper, reference_golden};

#[test]
fn golden_analytic_models_reproduce_their_goldens() {
    let s = paper();
    for case in &s.cases {
        for model in [Model::Coupled, Model::Paper, Model::FreeFlight] {
            let path = analytic_path(golden_dir(), case, model.as_str());
            let golden = Trajectory::read_csv(&path)
                .unwrap_or_else(|e| panic!("{e} (make it with `spinsat golden`)"));
            let traj = analytic(case, model);
            let d = check(&golden, traj).unwrap();
            assert!(
                d.rows >= 50,
                "{}: only {} golden rows",
                path.display(),
                d.rows
            );
            assert!(d.max_rel <= 1e-9, "{} {}: {d}", case.name, model.as_str());
        }
    }
}

/// The coupled models against the reference goldens (rapier, default settings, thinned,
/// every row of every stop pulse kept): the cross-check without rapier in the loop, by the
/// verdict of `spinsat compare` at its default bars — e_ω, F_d, M_d and the hinge angles
/// for model U; e_ω, every pulse's onset, impulse and peak and the loads outside the pulses
/// for model E — on the golden's own rows.
#[test]
fn golden_coupled_models_pass_their_verdict_against_the_reference_goldens() {
    use spinsat_compare::{Bars, Status, Subject, judge};
    let s = paper();
    for case in &s.cases {
        let golden = reference_golden(case);
        let ff = analytic(case, Model::FreeFlight);
        let coupled = analytic(case, Model::Coupled);
        let v = judge(
            s,
            case,
            &Subject::new("coupled", coupled),
            &Subject::new("reference golden", golden),
            ff,
            &Bars::default_for(case.model),
        )
        .unwrap();
        println!("{}", v.render_markdown());
        assert!(v.passed(), "{}", v.render_markdown());
        assert!(
            v.lines.iter().all(|l| l.status != Status::NotComputed),
            "{}: a measure was not computed",
            case.name
        );
    }
}

/// The published formulation against the same goldens fails its verdict on every case,
/// by orders of magnitude and not by a hair: its e_ω is an O(1) error (the live reference's
/// verdict on the paper form is the thorough tier's `reference_paper_form_fails_…`).
#[test]
fn golden_paper_form_fails_its_verdict_against_the_reference_goldens() {
    use spinsat_compare::{Bars, Measure, Subject, judge};
    let s = paper();
    for case in &s.cases {
        let v = judge(
            s,
            case,
            &Subject::new("paper form", analytic(case, Model::Paper)),
            &Subject::new("reference golden", reference_golden(case)),
            analytic(case, Model::FreeFlight),
            &Bars::default_for(case.model),
        )
        .unwrap();
        let failed: Vec<Measure> = v.failures().map(|l| l.measure).collect();
        println!("{}: paper form fails {failed:?}", case.name);
        assert!(!v.passed(), "{}", v.render_markdown());
        let ew = v.value(Measure::EOmega).unwrap();
        assert!(ew > 0.1, "{}: e_ω NRMSE {ew}", case.name);
        assert!(failed.contains(&Measure::EOmega), "{}", case.name);
    }
}
