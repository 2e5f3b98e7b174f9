//! The verdict of `spinsat compare`: two trajectories read, the case found, the bars set,
//! the Table-2-style tables and the verdict table. The command line prints what [`judge`]
//! returns; the Python package (crates/spinsat-py) returns it as objects, so both give
//! the same verdict and the same messages.

use std::path::Path;

use anyhow::{Context, Result};
use spinsat_compare::{self as compare, Bars, Comparison, Subject, VerdictTable};
use spinsat_scenario::{BodyState, Case, Columns, FlightTrajectory, Scenario, Trajectory};

/// A trajectory to judge: its name in the tables and messages, its rows, the column
/// groups it holds, and the covers' states when it has a flight's `cover<c>_*` columns
/// (docs/format.md).
pub struct Input {
    /// The name the tables and messages give it (the file's path for a file).
    pub name: String,
    /// Its rows.
    pub trajectory: Trajectory,
    /// The column groups it holds.
    pub columns: Columns,
    /// The covers' states, one vector per row (empty without `cover<c>_*` columns).
    pub covers: Vec<Vec<BodyState>>,
}

fn has_covers(header: &str) -> bool {
    header.split(',').any(|h| h.trim() == "cover1_rx")
}

impl Input {
    /// A trajectory CSV file.
    pub fn read(path: &Path) -> Result<Input> {
        let (trajectory, columns) = Trajectory::read_csv_partial(path)?;
        let header = std::fs::read_to_string(path)
            .with_context(|| format!("reading {}", path.display()))?
            .lines()
            .next()
            .unwrap_or("")
            .to_string();
        let covers = if has_covers(&header) {
            FlightTrajectory::read_csv(path)?.covers
        } else {
            Vec::new()
        };
        Ok(Input {
            name: path.display().to_string(),
            trajectory,
            columns,
            covers,
        })
    }

    /// The CSV text `csv` of a trajectory, read exactly as a file of that name would be
    /// (the same checks, the same messages).
    pub fn from_csv(name: &str, csv: &[u8]) -> Result<Input> {
        let label = Path::new(name);
        let (trajectory, columns) = Trajectory::read_csv_partial_from(csv, label)?;
        let header = csv.split(|b| *b == b'\n').next().unwrap_or(b"");
        let covers = if has_covers(&String::from_utf8_lossy(header)) {
            FlightTrajectory::read_csv_from(csv, label)?.covers
        } else {
            Vec::new()
        };
        Ok(Input {
            name: name.to_string(),
            trajectory,
            columns,
            covers,
        })
    }

    /// As the comparison takes it.
    pub fn subject(&self) -> Subject<'_> {
        Subject::with_columns(&self.name, &self.trajectory, self.columns)
    }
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

/// What `spinsat compare` computes.
pub struct Judged {
    /// The case both trajectories belong to.
    pub case: String,
    /// The verdict: every measure with its value, its bar, pass or FAIL.
    pub verdict: VerdictTable,
    /// Everything `spinsat compare` prints in its markdown form: the Table-2-style
    /// disturbance table, the deviations from free flight, then the verdict table.
    pub report: String,
}

/// Judge `a` (the model under test) against `b` (the reference) on `case` (default: the
/// one case both fit), at the case model's bars changed by `tolerance` and `bars` (as
/// `--tolerance` and `--bar KEY=VALUE`).
pub fn judge(
    scenario: &Scenario,
    a: &Input,
    b: &Input,
    case: Option<&str>,
    tolerance: Option<f64>,
    bars: &[String],
) -> Result<Judged> {
    let (an, bn) = (&a.name, &b.name);
    let case = match case {
        Some(name) => scenario.case(name)?,
        None => compare::infer_case(scenario, &[a.subject(), b.subject()])?,
    };
    let bars = self::bars(case, tolerance, bars)?;
    let ff = free_flight(scenario, case)?;
    let cmp = Comparison::new(scenario, case, &a.subject(), &b.subject(), &ff)?;
    let mut verdict = cmp.verdict(&bars)?;
    if case.flight.is_some() {
        let fa = FlightTrajectory {
            trajectory: a.trajectory.clone(),
            covers: a.covers.clone(),
        };
        let fb = FlightTrajectory {
            trajectory: b.trajectory.clone(),
            covers: b.covers.clone(),
        };
        let sa = compare::FlightSubject {
            name: an,
            flight: &fa,
            columns: a.columns,
        };
        let sb = compare::FlightSubject {
            name: bn,
            flight: &fb,
            columns: b.columns,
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
    let report = format!(
        "# {an} vs {bn} (case `{}`)\n\n## Disturbance (Table-2 style; reference = {bn})\n\n{}\n## Deviations from free flight\n\n{}\n## Verdict\n\n{}",
        case.name,
        compare::render_table(&cmp.disturbance_table()?, an, bn),
        compare::render_table(&cmp.deviation_table()?, an, bn),
        verdict.render_markdown()
    );
    Ok(Judged {
        case: case.name.clone(),
        verdict,
        report,
    })
}

/// The line `spinsat compare` prints on stderr when the verdict fails: each measure over
/// its bar with its value and its bar.
pub fn failure_line(v: &VerdictTable) -> String {
    let failed: Vec<String> = v
        .failures()
        .map(|l| {
            format!(
                "{} = {:.3e} (bar {:e})",
                l.measure.key(),
                l.value.unwrap_or(f64::NAN),
                l.bar.unwrap_or(f64::NAN)
            )
        })
        .collect();
    format!("FAIL: {}", failed.join(", "))
}
