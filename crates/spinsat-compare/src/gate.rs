//! The gate, for other crates' tests: hold *your* model's trajectory to the reference —
//! a rapier run you made, or the reference goldens spinsat keeps — and to the conservation
//! laws, with assertions that print the whole verdict table when they fail.
//!
//! ```
//! use spinsat_compare::gate::{Goldens, assert_agrees, verdict};
//! use spinsat_scenario::{Scenario, Trajectory};
//!
//! let scenario = Scenario::paper();
//! let case = scenario.case("unfold-te0.01")?;
//! let goldens = Goldens::in_dir(Goldens::repository_dir());
//!
//! // Another program's output, read from its CSV: here the published ("paper")
//! // formulation, which omits terms — it must fail, and the verdict says where.
//! let paper = Trajectory::read_csv(goldens.analytic_path(case, "paper"))?;
//! let v = verdict(&scenario, case, "paper form", &paper, &goldens)?;
//! assert!(!v.passed());
//! assert!(v.failures().any(|l| l.measure == spinsat_compare::Measure::EOmega));
//!
//! // The exact (coupled) model agrees.
//! let coupled = Trajectory::read_csv(goldens.analytic_path(case, "coupled"))?;
//! assert_agrees(&scenario, case, "coupled", &coupled, &goldens);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::path::{Path, PathBuf};

use spinsat_scenario::{Case, Columns, Scenario, Trajectory};

use crate::audit::{Audit, Tolerance, audit};
use crate::error::CompareError;
use crate::golden::{analytic_path, reference_path};
use crate::identity::Subject;
use crate::render::render_audit;
use crate::verdict::{Bars, VerdictTable, judge};

/// The goldens of a fixture: the reference (rapier) trajectory and the analytic free
/// flight of every case, as `spinsat golden` writes them (`reference/<case>.csv`,
/// `analytic/<case>.<model>.csv`).
#[derive(Clone, Debug)]
pub struct Goldens {
    dir: PathBuf,
}

/// Why a gate input could not be had.
#[derive(Debug, thiserror::Error)]
pub enum GateError {
    /// A golden or a trajectory file could not be read.
    #[error(transparent)]
    Read(#[from] spinsat_scenario::TrajectoryError),
    /// The comparison refused its input.
    #[error(transparent)]
    Compare(#[from] CompareError),
}

impl Goldens {
    /// The goldens in `dir` (the folder holding `analytic/` and `reference/`).
    pub fn in_dir(dir: impl Into<PathBuf>) -> Goldens {
        Goldens { dir: dir.into() }
    }

    /// `fixtures/golden` of the spinsat repository this crate was built from: the goldens
    /// of the embedded default fixture ([`Scenario::paper`]).
    pub fn repository_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/golden")
    }

    /// Path of the reference golden of `case`.
    pub fn reference_path(&self, case: &Case) -> PathBuf {
        reference_path(&self.dir, case)
    }

    /// Path of the analytic golden of `case` and `model` (`coupled`, `paper`,
    /// `free-flight`).
    pub fn analytic_path(&self, case: &Case, model: &str) -> PathBuf {
        analytic_path(&self.dir, case, model)
    }

    /// The reference golden of `case`.
    pub fn reference(&self, case: &Case) -> Result<Trajectory, GateError> {
        Ok(Trajectory::read_csv(self.reference_path(case))?)
    }

    /// The free flight of `case` (every IPS locked), the baseline of e_ω.
    pub fn free_flight(&self, case: &Case) -> Result<Trajectory, GateError> {
        Ok(Trajectory::read_csv(
            self.analytic_path(case, "free-flight"),
        )?)
    }
}

/// The verdict of `model` (named `name` in the table) against the reference golden of
/// `case`, at the default bars of the case's model.
pub fn verdict(
    scenario: &Scenario,
    case: &Case,
    name: &str,
    model: &Trajectory,
    goldens: &Goldens,
) -> Result<VerdictTable, GateError> {
    let reference = goldens.reference(case)?;
    let ff = goldens.free_flight(case)?;
    verdict_against(
        scenario,
        case,
        &Subject::new(name, model),
        &reference,
        &ff,
        &Bars::default_for(case.model),
    )
}

/// The verdict of `subject` against any `reference` trajectory (a rapier run of your
/// own, a golden) with the free flight `free_flight` and the bars `bars`.
pub fn verdict_against(
    scenario: &Scenario,
    case: &Case,
    subject: &Subject<'_>,
    reference: &Trajectory,
    free_flight: &Trajectory,
    bars: &Bars,
) -> Result<VerdictTable, GateError> {
    let r = Subject::with_columns("reference", reference, Columns::of(reference));
    Ok(judge(scenario, case, subject, &r, free_flight, bars)?)
}

/// Panic with the verdict table unless `v` passes.
#[track_caller]
pub fn assert_verdict(v: &VerdictTable) {
    if !v.passed() {
        panic!(
            "{} does not agree with {} in case `{}`:\n\n{}",
            v.subject,
            v.reference,
            v.case,
            v.render_markdown()
        );
    }
}

/// Assert that `model` agrees with the reference golden of `case` (see [`verdict`]);
/// panics with the verdict table, or with why it could not be judged.
#[track_caller]
pub fn assert_agrees(
    scenario: &Scenario,
    case: &Case,
    name: &str,
    model: &Trajectory,
    goldens: &Goldens,
) {
    match verdict(scenario, case, name, model, goldens) {
        Ok(v) => assert_verdict(&v),
        Err(e) => panic!("{name} in case `{}` cannot be judged: {e}", case.name),
    }
}

/// Assert that `traj` (every column of the format) keeps the conservation laws within
/// `tolerances` (e.g. [`crate::analytic_tolerances`]); panics with the audit table.
#[track_caller]
pub fn assert_conserves(
    scenario: &Scenario,
    case: &Case,
    traj: &Trajectory,
    tolerances: &[Tolerance],
) -> Audit {
    let a = match audit(scenario, case, traj) {
        Ok(a) => a,
        Err(e) => panic!(
            "case `{}`: the audit refused the trajectory: {e}",
            case.name
        ),
    };
    let failed: Vec<String> = tolerances
        .iter()
        .map(|t| t.check(&a))
        .filter(|v| !v.pass)
        .map(|v| v.to_string())
        .collect();
    if !failed.is_empty() {
        panic!(
            "case `{}`: the conservation audit fails: {}\n\n{}",
            case.name,
            failed.join("; "),
            render_audit(&a, tolerances)
        );
    }
    a
}
