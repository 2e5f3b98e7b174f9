//! `spinsat compare A.csv B.csv`: judge trajectory A against reference B.

use std::path::Path;

use anyhow::{Context, Result};
use spinsat_compare::{self as compare, Bars, Comparison, Subject, VerdictTable};
use spinsat_scenario::{Case, Columns, Scenario, Trajectory};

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

fn read(path: &Path) -> Result<(Trajectory, Columns)> {
    Ok(Trajectory::read_csv_partial(path)?)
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

/// The bars of `case`: its model's defaults, `--tolerance` on every NRMSE, then each
/// `--bar KEY=VALUE`.
pub fn bars(case: &Case, tolerance: Option<f64>, assignments: &[String]) -> Result<Bars> {
    let mut bars = Bars::default_for(case.model);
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
    let (ta, ca) = read(req.a)?;
    let (tb, cb) = read(req.b)?;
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
    let verdict = cmp.verdict(&bars)?;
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
