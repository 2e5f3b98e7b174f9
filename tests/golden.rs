//! Golden trajectories (fixtures/golden/, made by `spinsat golden`; see its README): the
//! analytic models at their default settings must reproduce their tight-accuracy goldens
//! to 1e-9 — the refactor check. The reference's own error (~1e-6) is far larger than a
//! refactor's drift, so this is what catches a change of the physics or the integrator.

use std::path::Path;

use spinsat_compare::golden::{analytic_path, check};
use spinsat_newton_euler::{Model, Settings, simulate};
use spinsat_scenario::{Scenario, Trajectory};

fn golden_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/golden"))
}

#[test]
fn golden_analytic_models_reproduce_their_goldens() {
    let s = Scenario::paper();
    for case in &s.cases {
        for model in [Model::Coupled, Model::Paper, Model::FreeFlight] {
            let path = analytic_path(golden_dir(), case, model.as_str());
            let golden = Trajectory::read_csv(&path)
                .unwrap_or_else(|e| panic!("{e} (make it with `spinsat golden`)"));
            let traj = simulate(&s, case, model, &Settings::default()).unwrap();
            let d = check(&golden, &traj).unwrap();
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

/// The coupled models against the reference goldens (rapier, default settings, thinned):
/// the cross-check without rapier in the loop. Compared at the golden's own instants, so
/// no interpolation of the thinned file enters: the e_ω vector NRMSE must hold the live
/// reference bars (1e-5 for U, 1e-3 for E).
#[test]
fn golden_coupled_models_match_the_reference_goldens() {
    use spinsat_compare::golden::reference_path;
    use spinsat_compare::{deviations_on, vector_nrmse};
    let s = Scenario::paper();
    for case in &s.cases {
        let golden = Trajectory::read_csv(reference_path(golden_dir(), case)).unwrap();
        let grid = golden.times_s();
        let ff = simulate(&s, case, Model::FreeFlight, &Settings::default()).unwrap();
        let coupled = simulate(&s, case, Model::Coupled, &Settings::default()).unwrap();
        let dm = deviations_on(&coupled, &ff, &grid).unwrap();
        let dr = deviations_on(&golden, &ff, &grid).unwrap();
        let e_w = vector_nrmse(&dm.e_w_rad_s, &dr.e_w_rad_s).unwrap();
        let bar = match case.model {
            spinsat_scenario::ModelKind::Unfold => 1e-5,
            spinsat_scenario::ModelKind::Expand => 1e-3,
        };
        println!(
            "{}: e_ω NRMSE against the reference golden {e_w:.2e} ({} rows)",
            case.name,
            grid.len()
        );
        assert!(e_w <= bar, "{}: e_ω NRMSE {e_w:e} > {bar:e}", case.name);
    }
}
