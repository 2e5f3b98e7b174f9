//! The validation report: `validation.md` and its SVG figures, rendered from the
//! trajectories of every case by a pure function ([`render`]). The caller runs the
//! models and writes the files; nothing here touches the file system or the clock.
//!
//! # What the report contains
//! * the scenario (paper Table 1 beside the fixture, the defaults, derived inertias J0,
//!   I_h, the composite inertias stowed and deployed for U and E and the spin-axis ratio);
//! * a summary of every case and model (audit verdict, vector NRMSE against the
//!   reference, deployment duration);
//! * per case: the deviation figures e_r, e_v, e_a, e_ω (paper Figs 6/8/10/12) and the
//!   disturbance figures F_d, M_d (Figs 7/9/11/13), each overlaying the coupled model, the
//!   paper form and the reference (deviations against the one free-flight run); for
//!   model E a zoom on the first tightening, [`PULSE_WINDOW_S`] around its onset; the
//!   Table-2-style comparison against the reference with NRMSE; peaks; impulses (both
//!   definitions); the deployment duration with its definition; for model E every stop
//!   pulse, coupled against reference; the conservation audit of every model against
//!   stated tolerances ([`analytic_tolerances`], [`reference_tolerances`]);
//! * the paper's claims (the paper's §4 text) against the measured values, with an
//!   order-of-magnitude verdict, and a paragraph on what cannot hold at once;
//! * the reference's convergence table, the settings and the crate versions, as given.
//!
//! # Determinism
//! No timestamps, no absolute paths (the scenario's `source` is not printed; the caller's
//! `fixture_label` is), every number through [`fmt_sig`]/[`fmt_trim`], figures through
//! the figures module: the same input gives the same bytes.

mod analysis;
mod audit_section;
mod case_figures;
mod case_section;
mod claims;
pub mod figures;
mod flight;
pub mod heatmap;
mod markdown;
pub mod montecarlo_section;
mod scenario_table;
mod summary;
pub mod sweep_section;

use std::fmt::Write;
use std::path::PathBuf;

use spinsat_compare::{CompareError, analytic_tolerances, reference_tolerances};
use spinsat_scenario::{Case, Scenario, Trajectory};

use analysis::{CaseData, analyse_case, slug};
use case_figures::case_figures;
use case_section::case_section;
use claims::{CaseFacts, PaperCase};
use figures::FigureError;
use markdown::{esc, tolerance_text};
use summary::{claims_section, spin_facts, summary_section};

pub use case_figures::PULSE_WINDOW_S;
pub use flight::{FlightReport, FlightRuns, GrowthFacts, SinkRuns};

/// The four runs of one working condition.
#[derive(Clone, Copy, Debug)]
pub struct CaseRuns<'a> {
    /// The working condition.
    pub case: &'a Case,
    /// The exact Newton–Euler model.
    pub coupled: &'a Trajectory,
    /// The equations as published (paper eqs. 9 and 12).
    pub paper: &'a Trajectory,
    /// Every IPS locked: the baseline of the deviations.
    pub free_flight: &'a Trajectory,
    /// The independent reference (the role of the paper's finite-element model).
    pub reference: &'a Trajectory,
}

/// Everything the report is rendered from.
#[derive(Clone, Debug)]
pub struct ReportInput<'a> {
    /// The scenario the runs were made with.
    pub scenario: &'a Scenario,
    /// The cases, in report order.
    pub cases: Vec<CaseRuns<'a>>,
    /// The reference's convergence table, already rendered (markdown).
    pub convergence_md: String,
    /// Settings as (name, value), e.g. ("analytic integrator", "Dormand–Prince 5(4), …").
    pub settings: Vec<(String, String)>,
    /// Crate versions as (crate, version).
    pub versions: Vec<(String, String)>,
    /// How the fixture is named in the report, e.g. `embedded fixtures/paper.toml`.
    pub fixture_label: String,
    /// The flights, the stability of the spin and the energy sink (sections 7–9), if run.
    pub flight: Option<FlightReport<'a>>,
}

/// One file of the report.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ReportFile {
    /// Path relative to the report directory (`validation.md`, `figures/….svg`).
    pub path: PathBuf,
    /// Contents.
    pub bytes: Vec<u8>,
}

/// Why the report could not be rendered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReportError {
    /// A comparison failed on one case's input.
    #[error("case `{case}`, {what}: {source}")]
    Compare {
        /// The case.
        case: String,
        /// What was being computed (and for which run).
        what: String,
        /// The comparison's error.
        source: Box<CompareError>,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// The input itself is inconsistent (no case, duplicate case names, …).
    #[error("report input: {0}")]
    Input(String),
}

/// Renders the report: `validation.md` first, then every figure it links, in the order
/// they appear. Pure: the same input gives the same files, byte for byte.
pub fn render(input: &ReportInput<'_>) -> Result<Vec<ReportFile>, ReportError> {
    if input.cases.is_empty() {
        return Err(ReportError::Input("no case to report".into()));
    }
    for (i, c) in input.cases.iter().enumerate() {
        if let Some(j) = input.cases[..i]
            .iter()
            .position(|d| slug(&d.case.name) == slug(&c.case.name))
        {
            return Err(ReportError::Input(format!(
                "cases {j} (`{}`) and {i} (`{}`) would write the same figure files",
                input.cases[j].case.name, c.case.name
            )));
        }
    }
    let scenario = input.scenario;
    let data: Vec<CaseData<'_>> = input
        .cases
        .iter()
        .map(|r| analyse_case(scenario, r))
        .collect::<Result<_, _>>()?;

    let mut md = String::new();
    let _ = writeln!(md, "# spinsat validation report\n");
    let _ = writeln!(
        md,
        "Shang et al., \"Modeling and Disturbance Analysis of Spinning Satellites with Inflatable Protective Structures\", Aerospace 10 (2023) 971, reproduced and checked. Scenario: {}.\n",
        input.fixture_label
    );
    let _ = writeln!(
        md,
        "Runs of every case: **coupled** — the exact Newton–Euler model (constraint forces eliminated, conserves momentum and angular momentum); **paper form** — the equations as published (eqs. 9 and 12), kept to show what their omissions cost; **free flight** — every IPS locked for the whole run, the baseline of the deviations; **reference** — the independent reference, in the role of the paper's finite-element model. Sections 2, 3 and 5 are computed from the trajectories (spinsat-compare), printed to fixed significant figures; section 1 shows the fixture and what follows from it in closed form; the paper's own numbers are quoted as the paper gives them.\n"
    );
    let _ = writeln!(
        md,
        "Contents: 1. Scenario · 2. Summary · 3. Cases ({}) · 4. The paper's claims vs ours · 5. Reference convergence · 6. Settings and versions{}\n",
        data.iter()
            .map(|d| format!("`{}`", d.case.name))
            .collect::<Vec<_>>()
            .join(", "),
        if input.flight.is_some() {
            " · 7. Off-nominal deployments · 8. The whole flight and the stability of the spin · 9. The energy sink verified"
        } else {
            ""
        }
    );
    md.push_str(&scenario_table::render(scenario, &input.fixture_label));
    md.push('\n');

    let paper_cases: Vec<Option<PaperCase>> = data
        .iter()
        .map(|d| claims::paper_case(d.case.model, d.case.interval_s))
        .collect();
    let figs: Vec<_> = data
        .iter()
        .zip(&paper_cases)
        .map(|(d, p)| case_figures(scenario, d, p.as_ref()))
        .collect();
    let mut cases_md = String::new();
    let mut summaries = Vec::new();
    for (i, (d, f)) in data.iter().zip(&figs).enumerate() {
        summaries.push(case_section(&mut cases_md, i + 1, d, f));
    }
    summary_section(&mut md, &data, &summaries);
    let _ = writeln!(md, "## 3. Cases\n");
    md.push_str(&cases_md);

    let facts: Vec<CaseFacts> = data
        .iter()
        .zip(&paper_cases)
        .filter_map(|(d, p)| p.clone().map(|p| spin_facts(scenario, d, p)))
        .collect();
    claims_section(&mut md, &facts, &data);

    let _ = writeln!(md, "## 5. Reference convergence\n");
    let conv = input.convergence_md.trim_end();
    if conv.is_empty() {
        let _ = writeln!(md, "Not given.\n");
    } else {
        let _ = writeln!(md, "{conv}\n");
    }
    let _ = writeln!(md, "## 6. Settings and versions\n");
    let _ = writeln!(md, "| setting | value |");
    let _ = writeln!(md, "|---|---|");
    for (k, v) in &input.settings {
        let _ = writeln!(md, "| {} | {} |", esc(k), esc(v));
    }
    let _ = writeln!(
        md,
        "| audit tolerances (analytic) | {} |",
        esc(&tolerance_text(&analytic_tolerances()))
    );
    let _ = writeln!(
        md,
        "| audit tolerances (reference) | {} |",
        esc(&tolerance_text(&reference_tolerances()))
    );
    let _ = writeln!(md, "\n| crate | version |");
    let _ = writeln!(md, "|---|---|");
    for (k, v) in &input.versions {
        let _ = writeln!(md, "| {} | {} |", esc(k), esc(v));
    }

    let flight_figures = match &input.flight {
        Some(f) => flight::render(&mut md, 7, scenario, &data, f)?,
        None => Vec::new(),
    };
    let mut files = vec![ReportFile {
        path: PathBuf::from("validation.md"),
        bytes: md.into_bytes(),
    }];
    for (dev, loads, pulse) in &figs {
        for f in dev.iter().chain(loads).chain(pulse) {
            files.push(ReportFile {
                path: f.path.clone(),
                bytes: figures::svg(&f.figure)?.into_bytes(),
            });
        }
    }
    for f in &flight_figures {
        files.push(ReportFile {
            path: f.path.clone(),
            bytes: figures::svg(&f.figure)?.into_bytes(),
        });
    }
    Ok(files)
}
