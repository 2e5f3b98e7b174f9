//! Every model on every case, and the validation report made from the runs.

use std::path::Path;

use anyhow::{Context, Result};
use rayon::prelude::*;
use spinsat_newton_euler::{Model, Settings};
use spinsat_rapier::{ConvergenceTable, ReferenceAccuracy, ReferenceSettings};
use spinsat_report::{CaseRuns, ReportFile, ReportInput};
use spinsat_scenario::{Case, ModelKind, Scenario, Trajectory};

/// The four models' trajectories of one case.
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// The exact Newton–Euler model.
    pub coupled: Trajectory,
    /// The published equations.
    pub paper: Trajectory,
    /// Every IPS locked.
    pub free_flight: Trajectory,
    /// The rapier reference at its default settings (Richardson pair).
    pub reference: Trajectory,
}

/// Run the analytic models and the reference on `case`; `progress` gets the fraction
/// done (the reference is nearly all of the work). With a cache folder, the reference run
/// is read from it when it is there ([`crate::cache::reference_case`]), else computed and
/// stored.
pub fn run_case(
    scenario: &Scenario,
    case: &Case,
    cache: Option<&std::path::Path>,
    progress: &(dyn Fn(f64) + Sync),
) -> Result<(CaseResult, crate::cache::Outcome)> {
    let analytic = |model: Model| {
        spinsat_newton_euler::simulate(scenario, case, model, &Settings::default())
            .with_context(|| format!("{} model, case `{}`", model.as_str(), case.name))
    };
    let coupled = analytic(Model::Coupled)?;
    let paper = analytic(Model::Paper)?;
    let free_flight = analytic(Model::FreeFlight)?;
    let (reference, outcome) = crate::cache::reference_case(scenario, case, cache, || {
        spinsat_rapier::simulate_with_progress(
            scenario,
            case,
            &ReferenceSettings::default(),
            &|f| progress(f),
        )
        .with_context(|| format!("reference model, case `{}`", case.name))
    })?;
    progress(1.0);
    let result = CaseResult {
        case: case.clone(),
        coupled,
        paper,
        free_flight,
        reference,
    };
    Ok((result, outcome))
}

/// [`run_case`] on every case of the scenario, in parallel; `progress(i, f)` reports case
/// `i`. Results are in the fixture's order whatever the scheduling, each with what the
/// cache did.
pub fn run_all(
    scenario: &Scenario,
    cache: Option<&std::path::Path>,
    progress: &(dyn Fn(usize, f64) + Sync),
) -> Result<Vec<(CaseResult, crate::cache::Outcome)>> {
    scenario
        .cases
        .par_iter()
        .enumerate()
        .map(|(i, case)| run_case(scenario, case, cache, &|f| progress(i, f)))
        .collect()
}

/// Step sizes of the reference convergence study in the report: three decades for model
/// U; for model E the stop's stability bound (1.16e-4 s) caps the coarsest step, and the
/// finest is kept at 1e-5 s so the report stays within seconds (the crate's
/// `examples/convergence.rs` adds 1e-6 s).
pub fn convergence_steps(model: ModelKind) -> &'static [f64] {
    match model {
        ModelKind::Unfold => &[1e-3, 1e-4, 1e-5],
        ModelKind::Expand => &[1e-4, 3e-5, 1e-5],
    }
}

/// What the report says about the reference's own accuracy.
pub struct ReferenceStudies {
    /// Error against step size, measured order, Richardson pairs (first U and E case).
    pub convergence: Vec<ConvergenceTable>,
    /// The default reference's error against a finer one (first U and E case).
    pub accuracy: Vec<ReferenceAccuracy>,
}

/// The first case of each model.
fn first_cases(scenario: &Scenario) -> Vec<&Case> {
    [ModelKind::Unfold, ModelKind::Expand]
        .iter()
        .filter_map(|m| scenario.cases.iter().find(|c| c.model == *m))
        .collect()
}

/// The reference convergence study and the default reference's accuracy on the first U
/// and the first E case, in parallel.
pub fn convergence(scenario: &Scenario) -> Result<ReferenceStudies> {
    let cases = first_cases(scenario);
    let (convergence, accuracy) = rayon::join(
        || {
            cases
                .par_iter()
                .map(|case| {
                    spinsat_rapier::convergence_study(scenario, case, convergence_steps(case.model))
                        .with_context(|| {
                            format!("reference convergence study, case `{}`", case.name)
                        })
                })
                .collect::<Result<Vec<_>>>()
        },
        || {
            cases
                .par_iter()
                .map(|case| {
                    spinsat_rapier::reference_accuracy(scenario, case)
                        .with_context(|| format!("accuracy of the reference, case `{}`", case.name))
                })
                .collect::<Result<Vec<_>>>()
        },
    );
    Ok(ReferenceStudies {
        convergence: convergence?,
        accuracy: accuracy?,
    })
}

/// The default reference's error against the finer one, as markdown.
pub fn accuracy_markdown(rows: &[ReferenceAccuracy]) -> String {
    let mut md = String::from(
        "The reference the report uses, measured against a finer one on its own rows (every row; for model E the pulses matched per IPS in order, and F_d, M_d also outside the pulse windows):\n\n",
    );
    md += "| case | measured | against | e_ω NRMSE | F_d NRMSE | M_d NRMSE | F_d NRMSE outside pulses | M_d NRMSE outside pulses | max Δα (rad) | onset max (s) | impulse max (rel) | peak max (rel) | pulses |\n|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for a in rows {
        let e = a.model == ModelKind::Expand;
        let dash = |x: f64, show: bool| if show { sig(x) } else { "–".into() };
        md += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            a.case,
            a.measured,
            a.against,
            sig(a.e_omega_nrmse),
            sig(a.fd_nrmse),
            sig(a.md_nrmse),
            dash(a.fd_nrmse_outside_pulses, e),
            dash(a.md_nrmse_outside_pulses, e),
            dash(a.alpha_max_rad, !e),
            dash(a.onset_max_s, e),
            dash(a.impulse_max_rel, e),
            dash(a.peak_max_rel, e),
            if e {
                format!("{} / {}", a.pulses, a.pulses_finer)
            } else {
                "–".into()
            },
        );
    }
    md + "\n"
}

fn sig(x: f64) -> String {
    spinsat_compare::fmt_sig(x, 3)
}

/// The convergence tables as markdown: step, rapier steps, errors, order — no wall times,
/// so the report is byte-identical from run to run.
pub fn convergence_markdown(tables: &[ConvergenceTable]) -> String {
    let mut md = String::new();
    for t in tables {
        md += &format!(
            "**{}** ({}): errors against {}.\n\n",
            t.case,
            t.model.as_str(),
            t.reference
        );
        let e = t.model == ModelKind::Expand;
        md += if e {
            "| step (s) | rapier steps | e_ω NRMSE | order | impulse (rel) | peak (rel) | tightening (s) | F_d NRMSE | M_d NRMSE |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n"
        } else {
            "| step (s) | rapier steps | e_ω NRMSE | order | max Δα (rad) | F_d NRMSE | M_d NRMSE |\n|---:|---:|---:|---:|---:|---:|---:|\n"
        };
        let row = |label: String, steps: String, r: &spinsat_rapier::Errors, order: String| {
            if e {
                format!(
                    "| {label} | {steps} | {} | {order} | {} | {} | {} | {} | {} |\n",
                    sig(r.e_omega_nrmse),
                    sig(r.impulse_max_rel),
                    sig(r.peak_max_rel),
                    sig(r.tightening_max_s),
                    sig(r.fd_nrmse),
                    sig(r.md_nrmse)
                )
            } else {
                format!(
                    "| {label} | {steps} | {} | {order} | {} | {} | {} |\n",
                    sig(r.e_omega_nrmse),
                    sig(r.alpha_max_rad),
                    sig(r.fd_nrmse),
                    sig(r.md_nrmse)
                )
            }
        };
        for r in &t.rows {
            md += &row(
                sig(r.dt_s),
                r.steps.to_string(),
                &r.errors,
                r.order.map_or("–".into(), |o| format!("{o:.2}")),
            );
        }
        for r in &t.richardson {
            md += &row(
                format!("Richardson ({}, {})", sig(r.coarse_dt_s), sig(r.fine_dt_s)),
                "–".into(),
                &r.errors,
                "–".into(),
            );
        }
        md += "\n";
    }
    md
}

/// The analytic models' integration settings in words.
fn analytic_settings_text(settings: &Settings) -> String {
    let method = match settings.method {
        spinsat_newton_euler::Method::Dopri5 {
            rtol,
            atol,
            max_step_s,
        } => format!(
            "adaptive Dormand–Prince 5(4), rtol {}, atol {}, max step {} s",
            sig(rtol),
            sig(atol),
            sig(max_step_s)
        ),
        spinsat_newton_euler::Method::Rk4 { step_s } => {
            format!("classical RK4, step {} s", sig(step_s))
        }
        spinsat_newton_euler::Method::Radau5 {
            rtol,
            atol,
            max_step_s,
        } => format!(
            "adaptive Radau IIA order 5 (implicit), rtol {}, atol {}, max step {} s, model E in the satellite's frame",
            sig(rtol),
            sig(atol),
            sig(max_step_s)
        ),
    };
    format!("{method}; releases as hard stops, stop tightening/slackening located as events")
}

/// Version of `krate` as locked in Cargo.lock (compiled in).
fn locked_version(krate: &str) -> String {
    let lock = include_str!("../Cargo.lock");
    let needle = format!("name = \"{krate}\"\nversion = \"");
    lock.find(&needle)
        .and_then(|i| lock[i + needle.len()..].split('"').next())
        .unwrap_or("?")
        .to_string()
}

/// Render the report files of `results` (and of the flight study, sections 7–9, if given).
pub fn report_files(
    scenario: &Scenario,
    results: &[CaseResult],
    studies: &ReferenceStudies,
    flight: Option<&crate::flight::FlightStudy>,
    fixture_label: &str,
) -> Result<Vec<ReportFile>> {
    let r = ReferenceSettings::default();
    let input = ReportInput {
        scenario,
        cases: results
            .iter()
            .map(|c| CaseRuns {
                case: &c.case,
                coupled: &c.coupled,
                paper: &c.paper,
                free_flight: &c.free_flight,
                reference: &c.reference,
            })
            .collect(),
        convergence_md: accuracy_markdown(&studies.accuracy)
            + &convergence_markdown(&studies.convergence),
        settings: vec![
            (
                "analytic models".into(),
                analytic_settings_text(&Settings::default()),
            ),
            (
                "reference, model U".into(),
                format!(
                    "rapier multibody revolute joints, {} substep(s), Richardson extrapolation of steps {} s and {} s",
                    r.substeps,
                    sig(r.dt_s * r.richardson_ratio as f64),
                    sig(r.dt_s)
                ),
            ),
            (
                "reference, model E".into(),
                format!(
                    "rapier free bodies with the connection forces applied each step, Richardson of steps {} s and {} s{}, stop pulses at step/{}",
                    sig(r.expand_dt_s * r.richardson_ratio as f64),
                    sig(r.expand_dt_s),
                    if r.expand_richardson { "" } else { " (off)" },
                    r.expand_pulse_refinement
                ),
            ),
        ],
        versions: ["rapier3d-f64", "parry3d-f64", "nalgebra", "plotters"]
            .iter()
            .map(|k| (k.to_string(), locked_version(k)))
            .chain([("spinsat".to_string(), env!("CARGO_PKG_VERSION").to_string())])
            .collect(),
        fixture_label: fixture_label.into(),
        flight: flight.map(crate::flight::report_input),
    };
    let mut files = spinsat_report::render(&input)?;
    files.push(ReportFile {
        path: REPORT_MARKER.into(),
        bytes: b"This folder is a spinsat validation report: `spinsat report --out` replaces it whole.\n"
            .to_vec(),
    });
    Ok(files)
}

/// The file that marks a folder as a spinsat report, written with every report.
pub const REPORT_MARKER: &str = ".spinsat-report";

/// Whether `dir` may receive output marked by `marker`: it does not exist, is empty, or
/// holds that marker (a previous output of the same command). Anything else may be a
/// user's own folder, which spinsat never replaces.
pub fn check_output_dir(dir: &Path, marker: &str, what: &str, option: &str) -> Result<()> {
    if !dir.exists() {
        return Ok(());
    }
    if !dir.is_dir() {
        anyhow::bail!("{} is a file, not a folder for {what}", dir.display());
    }
    let empty = std::fs::read_dir(dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .next()
        .is_none();
    if !empty && !dir.join(marker).exists() {
        anyhow::bail!(
            "{} holds files that spinsat did not write (no {marker} marker in it): {what} goes only into a new or empty folder or over a previous one; give another {option}, or empty this folder yourself",
            dir.display()
        );
    }
    Ok(())
}

/// Write the report into `dir` so that an interrupted run leaves the previous report
/// intact: everything goes into a fresh sibling directory first, which then replaces
/// `dir` by two renames (an interruption waits for them: see
/// `spinsat_scenario::io::commit`). A `dir` that holds anything but a previous report is
/// refused ([`check_output_dir`]).
pub fn write_report(dir: &Path, files: &[ReportFile]) -> Result<()> {
    check_output_dir(dir, REPORT_MARKER, "a report", "--out")?;
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent)?;
    let name = dir
        .file_name()
        .map_or("report".into(), |n| n.to_string_lossy().into_owned());
    let staging = tempfile::Builder::new()
        .prefix(&format!(".{name}.new-"))
        .tempdir_in(&parent)?;
    spinsat_scenario::io::register_temporary(staging.path());
    for f in files {
        let path = staging.path().join(&f.path);
        if let Some(p) = path.parent() {
            std::fs::create_dir_all(p)?;
        }
        std::fs::write(&path, &f.bytes).with_context(|| format!("writing {}", path.display()))?;
    }
    let staged = staging.keep();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&staged, std::fs::Permissions::from_mode(0o755))?;
    }
    let old = parent.join(format!(".{name}.old-{}", std::process::id()));
    spinsat_scenario::io::commit(&[&staged], || -> Result<()> {
        if dir.exists() {
            std::fs::rename(dir, &old)
                .with_context(|| format!("moving the old {} aside", dir.display()))?;
        }
        std::fs::rename(&staged, dir)
            .with_context(|| format!("moving the new report into {}", dir.display()))?;
        if old.exists() {
            std::fs::remove_dir_all(&old)?;
        }
        Ok(())
    })
}
