//! `spinsat compare A.csv B.csv`: judge trajectory A against reference B.

use std::path::Path;

use anyhow::{Context, Result};
use spinsat_compare::{self as compare, Bars, Comparison, Subject, VerdictTable};
use spinsat_scenario::{BodyState, Case, Columns, FlightTrajectory, Scenario, Trajectory};

/// How the verdict is printed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Markdown tables: Table-2 style disturbance and deviations, then the verdict.
    Markdown,
    /// The verdict table as JSON (for another team's CI).
    Json,
}

/// What `spinsat compare` is asked.
pub struct Request<'a> {
    pub a: &'a Path,
    pub b: &'a Path,
    pub case: Option<&'a str>,
    pub tolerance: Option<f64>,
    pub bars: &'a [String],
    pub format: Format,
}

/// A file: the trajectory's columns it holds, and the covers' states when its header has
/// a flight's `cover<c>_*` columns (docs/format.md).
fn read(path: &Path) -> Result<(Trajectory, Columns, Vec<Vec<BodyState>>)> {
    let (t, c) = Trajectory::read_csv_partial(path)?;
    let header = std::fs::read_to_string(path)
        .with_context(|| format!("reading {}", path.display()))?
        .lines()
        .next()
        .unwrap_or("")
        .to_string();
    let covers = if header.split(',').any(|h| h.trim() == "cover1_rx") {
        FlightTrajectory::read_csv(path)?.covers
    } else {
        Vec::new()
    };
    Ok((t, c, covers))
}

/// The free-flight baseline of `case` (the analytic rigid composite).
pub fn free_flight(scenario: &Scenario, case: &Case) -> Result<Trajectory> {
    spinsat_newton_euler::simulate(
        scenario,
        case,
        spinsat_newton_euler::Model::FreeFlight,
        &spinsat_newton_euler::Settings::default(),
    )
    .with_context(|| format!("free flight of case `{}`", case.name))
}

/// The bars of `case`: its model's defaults (a flight's with its own measures),
/// `--tolerance` on every NRMSE, then each `--bar KEY=VALUE`.
pub fn bars(case: &Case, tolerance: Option<f64>, assignments: &[String]) -> Result<Bars> {
    let mut bars = if case.flight.is_some() {
        Bars::default_for_flight(case.model)
    } else {
        Bars::default_for(case.model)
    };
    if let Some(x) = tolerance {
        bars.set_nrmse(x).context("--tolerance")?;
    }
    for a in assignments {
        bars.set_assignment(a)?;
    }
    Ok(bars)
}

/// Compare A (the model under test) with B (the reference), print the tables and the
/// verdict, and return the verdict.
pub fn run(scenario: &Scenario, req: &Request<'_>) -> Result<VerdictTable> {
    let (ta, ca, va) = read(req.a)?;
    let (tb, cb, vb) = read(req.b)?;
    let (an, bn) = (req.a.display().to_string(), req.b.display().to_string());
    let a = Subject::with_columns(&an, &ta, ca);
    let b = Subject::with_columns(&bn, &tb, cb);
    let case = match req.case {
        Some(name) => scenario.case(name)?,
        None => compare::infer_case(scenario, &[a, b])?,
    };
    let bars = bars(case, req.tolerance, req.bars)?;
    let ff = free_flight(scenario, case)?;
    let cmp = Comparison::new(scenario, case, &a, &b, &ff)?;
    let mut verdict = cmp.verdict(&bars)?;
    if case.flight.is_some() {
        let fa = FlightTrajectory {
            trajectory: ta.clone(),
            covers: va,
        };
        let fb = FlightTrajectory {
            trajectory: tb.clone(),
            covers: vb,
        };
        let sa = compare::FlightSubject {
            name: &an,
            flight: &fa,
            columns: ca,
        };
        let sb = compare::FlightSubject {
            name: &bn,
            flight: &fb,
            columns: cb,
        };
        verdict.lines.extend(compare::flight_lines(
            scenario,
            case,
            &sa,
            &sb,
            &cmp.pulse_windows(),
            &bars,
        )?);
    }
    match req.format {
        Format::Json => println!("{}", verdict.to_json()),
        Format::Markdown => {
            println!("# {an} vs {bn} (case `{}`)\n", case.name);
            println!("## Disturbance (Table-2 style; reference = {bn})\n");
            println!(
                "{}",
                compare::render_table(&cmp.disturbance_table()?, &an, &bn)
            );
            println!("## Deviations from free flight\n");
            println!(
                "{}",
                compare::render_table(&cmp.deviation_table()?, &an, &bn)
            );
            println!("## Verdict\n");
            print!("{}", verdict.render_markdown());
        }
    }
    Ok(verdict)
}
