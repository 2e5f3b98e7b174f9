//! `spinsat golden` and `spinsat check`: golden trajectories of the analytic models (the
//! refactor check) and of the rapier reference (the cross-check without rapier in the
//! loop). The files live in `fixtures/golden/`; its README says how they were made.

use std::path::Path;

use anyhow::{Context, Result};
use spinsat_compare::golden::{self, GoldenDiff, analytic_path, decimation, reference_path};
use spinsat_newton_euler::{Model, Settings};
use spinsat_scenario::{Case, Scenario, Trajectory};

/// The analytic models that have goldens.
pub const MODELS: [Model; 3] = [Model::Coupled, Model::Paper, Model::FreeFlight];

/// Integration settings of the analytic goldens: ten times tighter than the default.
pub fn golden_settings() -> Settings {
    Settings::adaptive(1e-13, 1e-14)
}

/// Write the analytic goldens of every case and model.
pub fn write_analytic(s: &Scenario, dir: &Path) -> Result<()> {
    for case in &s.cases {
        for model in MODELS {
            let t = spinsat_newton_euler::simulate(s, case, model, &golden_settings())
                .with_context(|| format!("{} {}", case.name, model.as_str()))?;
            let path = analytic_path(dir, case, model.as_str());
            golden::decimate(&t, &decimation(case)).write_csv(&path)?;
            eprintln!("wrote {}", path.display());
        }
    }
    Ok(())
}

/// Write a reference golden (the trajectory is computed by the caller).
pub fn write_reference(case: &Case, traj: &Trajectory, dir: &Path) -> Result<()> {
    let path = reference_path(dir, case);
    golden::decimate(traj, &decimation(case)).write_csv(&path)?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

/// Check every analytic model at its default settings against its golden.
pub fn check_analytic(s: &Scenario, dir: &Path) -> Result<Vec<(String, GoldenDiff)>> {
    let mut out = Vec::new();
    for case in &s.cases {
        for model in MODELS {
            let path = analytic_path(dir, case, model.as_str());
            let g = Trajectory::read_csv(&path).with_context(|| {
                format!(
                    "golden of {} {} (make it with `spinsat golden`)",
                    case.name,
                    model.as_str()
                )
            })?;
            let t = spinsat_newton_euler::simulate(s, case, model, &Settings::default())?;
            let d = golden::check(&g, &t).with_context(|| path.display().to_string())?;
            out.push((format!("{} {}", case.name, model.as_str()), d));
        }
    }
    Ok(out)
}
