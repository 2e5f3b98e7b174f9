//! `spinsat compare A.csv B.csv`: judge trajectory A against reference B
//! ([`spinsat::judge`]) and print the verdict.

use std::path::Path;

use anyhow::Result;
use spinsat::judge::{self, Input};
use spinsat_compare::VerdictTable;
use spinsat_scenario::Scenario;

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

/// Compare A (the model under test) with B (the reference), print the tables and the
/// verdict, and return the verdict.
pub fn run(scenario: &Scenario, req: &Request<'_>) -> Result<VerdictTable> {
    let a = Input::read(req.a)?;
    let b = Input::read(req.b)?;
    let judged = judge::judge(scenario, &a, &b, req.case, req.tolerance, req.bars)?;
    match req.format {
        Format::Json => println!("{}", judged.verdict.to_json()),
        Format::Markdown => print!("{}", judged.report),
    }
    Ok(judged.verdict)
}
