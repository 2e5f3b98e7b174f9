//! `spinsat golden` and `spinsat check`: golden trajectories of the analytic models (the
//! refactor check) and of the rapier reference (the cross-check without rapier in the
//! loop). The files live in `fixtures/golden/`; its README says how they were made.

use std::path::Path;

use anyhow::{Context, Result, bail};
use spinsat_compare::golden::{self, GoldenDiff, analytic_path, decimation, reference_path};
use spinsat_compare::{Subject, VerdictTable};
use spinsat_newton_euler::{Model, Settings};
use spinsat_scenario::{Case, Scenario, Trajectory};

/// The analytic models that have goldens.
pub const MODELS: [Model; 3] = [Model::Coupled, Model::Paper, Model::FreeFlight];

/// Integration settings of the analytic goldens: ten times tighter than the default.
pub fn golden_settings() -> Settings {
    Settings::adaptive(1e-13, 1e-14)
}

/// The file that marks a folder as spinsat goldens.
pub const GOLDEN_MARKER: &str = ".spinsat-golden";

/// Refuse a `dir` that holds anything but goldens, and mark it as a golden folder.
pub fn prepare_dir(dir: &Path) -> Result<()> {
    spinsat::pipeline::check_output_dir(dir, GOLDEN_MARKER, "goldens", "--dir")?;
    spinsat_scenario::io::write_atomic(
        &dir.join(GOLDEN_MARKER),
        b"This folder holds spinsat golden trajectories: `spinsat golden` rewrites them.\n",
    )
    .with_context(|| format!("marking {}", dir.display()))
}

/// Write the analytic goldens of every case and model.
pub fn write_analytic(s: &Scenario, dir: &Path) -> Result<()> {
    for case in &s.cases {
        for model in MODELS {
            let t = spinsat_newton_euler::simulate(s, case, model, &golden_settings())
                .with_context(|| format!("{} {}", case.name, model.as_str()))?;
            let path = analytic_path(dir, case, model.as_str());
            golden::decimate(&t, &decimation(s, case, &t, false)?).write_csv(&path)?;
            eprintln!("wrote {}", path.display());
        }
    }
    Ok(())
}

/// Write a reference golden (the trajectory is computed by the caller).
pub fn write_reference(s: &Scenario, case: &Case, traj: &Trajectory, dir: &Path) -> Result<()> {
    let path = reference_path(dir, case);
    golden::decimate(traj, &decimation(s, case, traj, true)?).write_csv(&path)?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

/// Check every analytic model at its default settings against its golden.
pub fn check_analytic(s: &Scenario, dir: &Path) -> Result<Vec<(String, GoldenDiff)>> {
    let mut out = Vec::new();
    for case in &s.cases {
        for model in MODELS {
            let path = analytic_path(dir, case, model.as_str());
            let g = Trajectory::read_csv(&path)
                .with_context(|| format!("golden of {} {}", case.name, model.as_str()))?;
            let t = spinsat_newton_euler::simulate(s, case, model, &Settings::default())?;
            let d = golden::check(&g, &t).with_context(|| path.display().to_string())?;
            out.push((format!("{} {}", case.name, model.as_str()), d));
        }
    }
    Ok(out)
}

/// `dir` holds goldens (its `analytic/` and `reference/` folders), or an error saying how
/// to point at them.
pub fn require_dir(dir: &Path) -> Result<()> {
    for sub in ["analytic", "reference"] {
        if !dir.join(sub).is_dir() {
            bail!(
                "{} has no `{sub}` folder of goldens; give the folder that holds them with --dir DIR (`spinsat golden --dir DIR` writes them)",
                dir.display()
            );
        }
    }
    Ok(())
}

/// Judge the coupled model, at its default settings, against the reference golden of
/// every case: the verdict of `spinsat compare` at its default bars.
pub fn check_reference(s: &Scenario, dir: &Path) -> Result<Vec<(String, VerdictTable)>> {
    let mut out = Vec::new();
    for case in &s.cases {
        let path = reference_path(dir, case);
        let g = Trajectory::read_csv(&path)
            .with_context(|| format!("reference golden of {}", case.name))?;
        let t = spinsat_newton_euler::simulate(s, case, Model::Coupled, &Settings::default())?;
        let ff = spinsat_newton_euler::simulate(s, case, Model::FreeFlight, &Settings::default())?;
        let (gn, tn) = (path.display().to_string(), format!("coupled {}", case.name));
        let bars = spinsat_compare::Bars::default_for(case.model);
        let v = spinsat_compare::judge(
            s,
            case,
            &Subject::new(&tn, &t),
            &Subject::new(&gn, &g),
            &ff,
            &bars,
        )?;
        out.push((format!("{} coupled vs the reference golden", case.name), v));
    }
    Ok(out)
}
