//! The report's sections on the off-nominal deployments, the whole flight with the
//! long-term stability of the spin, and the energy sink verified (docs/physics.md §10–§13):
//! what their input is and how they are rendered.

mod offnominal;
mod sink;
mod stages;

use spinsat_compare::Law;
use spinsat_scenario::{Case, FlightTrajectory, ModelKind, Scenario, Trajectory};

use crate::ReportError;
use crate::analysis::CaseData;
use crate::case_figures::FigureOut;

/// One flight of the fixture as the coupled model ran it.
#[derive(Clone, Copy, Debug)]
pub struct FlightRuns<'a> {
    /// The flight.
    pub case: &'a Case,
    /// The coupled model's flight (trajectory and covers).
    pub coupled: &'a FlightTrajectory,
}

/// How fast one model kind's deployed composite loses its spin axis: numbers the caller
/// measured with the models (the report has none).
#[derive(Clone, Debug, PartialEq)]
pub struct GrowthFacts {
    /// The model kind.
    pub model: ModelKind,
    /// Spin rate of the linearised steady spin, rad/s.
    pub spin_rate_rad_s: f64,
    /// The deployed composite's moments (spin, transverse), kg·m².
    pub moments_kg_m2: (f64, f64),
    /// The rigid body's body-frame nutation rate, rad/s.
    pub rigid_rate_rad_s: f64,
    /// The nutation mode's eigenvalue (Re, Im), 1/s and rad/s.
    pub eigenvalue: (f64, f64),
    /// The law of the growth.
    pub law: Law,
    /// σ (linear law, 1/s) or κ (cubic law, 1/(s·rad²)).
    pub rate: f64,
    /// The long runs behind the rate or its cross-check: (mean θ, slope of ln θ).
    pub runs: Vec<(f64, f64)>,
    /// θ after the deployment of the flight, rad.
    pub theta_deployed_rad: f64,
    /// Times from it to 5°, 10° and 85°, s.
    pub times_s: [f64; 3],
}

/// The tuned energy-sink fixture's run.
#[derive(Clone, Copy, Debug)]
pub struct SinkRuns<'a> {
    /// The tuned fixture.
    pub scenario: &'a Scenario,
    /// Its case.
    pub case: &'a Case,
    /// The coupled model through the flip.
    pub trajectory: &'a Trajectory,
    /// How the fixture is named.
    pub label: &'a str,
    /// The linearised growth rate of its deployed composite, 1/s.
    pub growth_rate_per_s: f64,
}

/// Everything the flight sections are rendered from.
#[derive(Clone, Debug)]
pub struct FlightReport<'a> {
    /// The fixture's flights.
    pub flights: Vec<FlightRuns<'a>>,
    /// The growth of the nutation per model kind.
    pub growth: Vec<GrowthFacts>,
    /// The energy-sink check.
    pub sink: SinkRuns<'a>,
}

/// The three sections, numbered from `first`, appended to `md`; their figures returned.
pub(crate) fn render(
    md: &mut String,
    first: usize,
    scenario: &Scenario,
    cases: &[CaseData<'_>],
    input: &FlightReport<'_>,
) -> Result<Vec<FigureOut>, ReportError> {
    let mut figures = offnominal::section(md, first, scenario, cases)?;
    figures.extend(stages::section(md, first + 1, scenario, input)?);
    figures.extend(sink::section(md, first + 2, &input.sink)?);
    Ok(figures)
}

/// A duration as a person reads it: s below an hour, else h or days beside the seconds.
pub(crate) fn duration(t_s: f64) -> String {
    let s = spinsat_compare::fmt_sig(t_s, 3);
    if !t_s.is_finite() {
        "never".into()
    } else if t_s < 3600.0 {
        format!("{s} s")
    } else if t_s < 86_400.0 * 2.0 {
        format!("{s} s ({} h)", spinsat_compare::fmt_sig(t_s / 3600.0, 3))
    } else {
        format!(
            "{s} s ({} days)",
            spinsat_compare::fmt_sig(t_s / 86_400.0, 3)
        )
    }
}

fn compare_error(case: &str, what: &str, e: spinsat_compare::CompareError) -> ReportError {
    ReportError::Compare {
        case: case.into(),
        what: what.into(),
        source: Box::new(e),
    }
}
