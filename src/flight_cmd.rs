//! `spinsat run` for a whole flight (docs/physics.md §11): the run held in memory and its
//! CSV written with the covers' columns, atomically.

use std::path::Path;

use anyhow::{Context, Result};
use spinsat_newton_euler::{Model, Settings};
use spinsat_scenario::{Case, Scenario};

/// The coupled model or free flight of a flight case to `csv`.
pub fn run(
    scenario: &Scenario,
    case: &Case,
    model: Model,
    csv: &Path,
    settings: Settings,
) -> Result<()> {
    spinsat::preflight::check_disk(scenario, case, csv, 1.0)?;
    spinsat::preflight::check_memory(scenario, std::slice::from_ref(case), 1.5)?;
    let start = std::time::Instant::now();
    let run = spinsat_newton_euler::simulate_flight(scenario, case, model, &settings)
        .with_context(|| format!("{} model, flight `{}`", model.as_str(), case.name))?;
    let elapsed = start.elapsed().as_secs_f64();
    run.flight
        .write_csv(csv)
        .with_context(|| format!("writing {}", csv.display()))?;
    eprintln!(
        "{} {}: {} rows to {} ({} covers separated, {} steps, {} rejected, {} events; {:.2} ms per simulated second)",
        case.name,
        model.as_str(),
        run.flight.trajectory.samples.len(),
        csv.display(),
        run.separations.len(),
        run.stats.steps,
        run.stats.rejected,
        run.stats.events,
        1e3 * elapsed / case.end_s
    );
    Ok(())
}

/// The reference of a flight case (model U or E) to `csv`.
pub fn run_reference(
    scenario: &Scenario,
    case: &Case,
    csv: &Path,
    settings: &spinsat_rapier::ReferenceSettings,
) -> Result<()> {
    spinsat::preflight::check_memory(scenario, std::slice::from_ref(case), 3.0)?;
    let start = std::time::Instant::now();
    let flight = spinsat_rapier::simulate_flight(scenario, case, settings)
        .with_context(|| format!("reference model, flight `{}`", case.name))?;
    let elapsed = start.elapsed().as_secs_f64();
    flight
        .write_csv(csv)
        .with_context(|| format!("writing {}", csv.display()))?;
    eprintln!(
        "{} reference: {} rows to {} ({:.2} ms per simulated second)",
        case.name,
        flight.trajectory.samples.len(),
        csv.display(),
        1e3 * elapsed / case.end_s
    );
    Ok(())
}
