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
//! * the paper's claims (SPEC §7) against the measured values, with an
//!   order-of-magnitude verdict, and a paragraph on what cannot hold at once;
//! * the reference's convergence table, the settings and the crate versions, as given.
//!
//! # Determinism
//! No timestamps, no absolute paths (the scenario's `source` is not printed; the caller's
//! `fixture_label` is), every number through [`fmt_sig`]/[`fmt_trim`], figures through
//! [`crate::figures`]: the same input gives the same bytes.

mod claims;
mod scenario_table;

use std::fmt::Write;
use std::path::PathBuf;

use nalgebra::Vector3;
use spinsat_scenario::{Case, ModelKind, Pose, Scenario, Trajectory};

use crate::audit::{Audit, AuditMetric, Scale, Tolerance, audit};
use crate::deviation::{Deviations, deviations};
use crate::error::CompareError;
use crate::events::{DeploymentDuration, Pulse, TieHistory, deployment_duration, tie_histories};
use crate::figures::{
    self, COUPLED, Curve, Figure, FigureError, PAPER, Panel, REFERENCE, Style, TimeAxis,
};
use crate::metrics::{
    Impulses, LoadConsistency, LoadPeaks, Loads, Table, deviation_table, disturbance_table_loads,
    e_omega_nrmse, impulses, load_consistency, load_peaks, table2_percent,
};
use crate::render::{fmt_sig, fmt_trim, render_peaks};
use crate::series::Series;

use claims::{CaseFacts, Measures, PaperCase};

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

/// Tolerances of the analytic models (coupled, paper form, free flight):
/// |ΔP| ≤ 1e-10 of Σ m_i max|v_i|, |ΔH|/|H(0)| ≤ 1e-10, largest energy rise ≤ 1e-10·E(0),
/// ||q| − 1| ≤ 1e-12.
pub fn analytic_tolerances() -> Vec<Tolerance> {
    vec![
        Tolerance::momentum(1e-10),
        Tolerance::angular_momentum(1e-10),
        Tolerance::energy_rise(1e-10),
        Tolerance::quaternion_norm(1e-12),
    ]
}

/// Tolerances of the reference, looser for a first-order (rapier) integration:
/// |ΔP| ≤ 1e-5 of Σ m_i max|v_i|, |ΔH|/|H(0)| ≤ 1e-5, largest energy rise ≤ 1e-4·E(0),
/// ||q| − 1| ≤ 1e-6.
pub fn reference_tolerances() -> Vec<Tolerance> {
    vec![
        Tolerance::momentum(1e-5),
        Tolerance::angular_momentum(1e-5),
        Tolerance::energy_rise(1e-4),
        Tolerance::quaternion_norm(1e-6),
    ]
}

/// The window of the zoom on model E's first tightening, relative to its onset, s.
pub const PULSE_WINDOW_S: (f64, f64) = (-0.2e-3, 1.5e-3);

/// The runs of a case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    Coupled,
    Paper,
    FreeFlight,
    Reference,
}

impl Role {
    fn name(self) -> &'static str {
        match self {
            Role::Coupled => "coupled",
            Role::Paper => "paper form",
            Role::FreeFlight => "free flight",
            Role::Reference => "reference",
        }
    }

    fn style(self) -> Style {
        match self {
            Role::Coupled => COUPLED,
            Role::Paper => PAPER,
            Role::Reference => REFERENCE,
            Role::FreeFlight => figures::OTHER,
        }
    }
}

/// Everything measured on one run that is compared (coupled, paper form, reference).
struct Run<'a> {
    role: Role,
    traj: &'a Trajectory,
    dev: Deviations,
    ea_unwrapped: Series<Vector3<f64>>,
    loads: Loads,
    imp: Impulses,
    peaks: LoadPeaks,
    consistency: LoadConsistency,
    duration: DeploymentDuration,
    pulses: Vec<Pulse>,
    ties: Vec<TieHistory>,
    measures: Measures,
}

struct CaseData<'a> {
    case: &'a Case,
    slug: String,
    runs: [Run<'a>; 3],
    audits: Vec<(Role, Audit)>,
    dev_c: Table,
    dev_p: Table,
    load_c: Table,
    load_p: Table,
    ew_nrmse: (Option<f64>, Option<f64>),
}

impl CaseData<'_> {
    fn coupled(&self) -> &Run<'_> {
        &self.runs[0]
    }
    fn paper(&self) -> &Run<'_> {
        &self.runs[1]
    }
    fn reference(&self) -> &Run<'_> {
        &self.runs[2]
    }
}

fn ctx(case: &Case, what: String) -> impl Fn(CompareError) -> ReportError + '_ {
    move |source| ReportError::Compare {
        case: case.name.clone(),
        what: what.clone(),
        source: Box::new(source),
    }
}

/// The file-name form of a case name: `[A-Za-z0-9._-]` kept, anything else `_`.
fn slug(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn esc(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

/// Largest norm over the samples whose time satisfies `keep`.
fn max_norm_where(s: &Series<Vector3<f64>>, keep: impl Fn(f64) -> bool) -> Option<f64> {
    s.t_s()
        .iter()
        .zip(s.values())
        .filter(|(t, _)| keep(**t))
        .map(|(_, v)| v.norm())
        .reduce(f64::max)
}

fn unwrap_components(s: &Series<Vector3<f64>>) -> Result<Series<Vector3<f64>>, CompareError> {
    let cols: Vec<Vec<f64>> = (0..3)
        .map(|i| figures::unwrap_deg(&s.values().iter().map(|v| v[i]).collect::<Vec<_>>()))
        .collect();
    let values = (0..s.len())
        .map(|j| Vector3::new(cols[0][j], cols[1][j], cols[2][j]))
        .collect();
    Series::new(s.t_s().to_vec(), values)
}

fn analyse<'a>(
    scenario: &Scenario,
    case: &Case,
    role: Role,
    traj: &'a Trajectory,
    free_flight: &Trajectory,
) -> Result<Run<'a>, ReportError> {
    let who = role.name();
    let dev =
        deviations(traj, free_flight).map_err(ctx(case, format!("deviations of the {who}")))?;
    let ea_unwrapped =
        unwrap_components(&dev.e_a_deg).map_err(ctx(case, format!("e_a of the {who}")))?;
    let loads =
        Loads::from_case(scenario, case, traj).map_err(ctx(case, format!("loads of the {who}")))?;
    let imp = impulses(&loads);
    let peaks = load_peaks(&loads);
    let consistency = load_consistency(scenario, traj, &loads)
        .map_err(ctx(case, format!("load consistency of the {who}")))?;
    let duration = deployment_duration(scenario, case, traj)
        .map_err(ctx(case, format!("deployment duration of the {who}")))?;
    let (ties, pulses) = if case.model == ModelKind::Expand {
        let ties = tie_histories(scenario, case, traj)
            .map_err(ctx(case, format!("stop ties of the {who}")))?;
        let mut pulses: Vec<Pulse> = ties.iter().flat_map(|h| h.pulses.clone()).collect();
        pulses.sort_by(|a, b| a.t_onset_s.total_cmp(&b.t_onset_s).then(a.ips.cmp(&b.ips)));
        (ties, pulses)
    } else {
        (Vec::new(), Vec::new())
    };
    let t_end = traj.samples.last().map_or(0.0, |s| s.t_s);
    let windows: Vec<(f64, f64)> = pulses
        .iter()
        .map(|p| (p.t_onset_s, p.t_end_s.unwrap_or(t_end)))
        .collect();
    let inside = |t: f64| windows.iter().any(|(a, b)| t >= *a && t <= *b);
    let expand = case.model == ModelKind::Expand;
    let level = |s: &Series<Vector3<f64>>| {
        if expand {
            max_norm_where(s, |t| !inside(t)).unwrap_or(0.0)
        } else {
            s.peak_norm().value
        }
    };
    let during = |s: &Series<Vector3<f64>>| {
        if expand && !windows.is_empty() {
            max_norm_where(s, inside)
        } else {
            None
        }
    };
    let measures = Measures {
        duration_s: duration.duration_s,
        er: dev.e_r_m.peak_norm().value,
        ev: level(&dev.e_v_m_s),
        ev_tight: during(&dev.e_v_m_s),
        ea: ea_unwrapped.peak_norm().value,
        ew: dev.e_w_rev_s().peak_norm().value,
        fd: level(&loads.fd_b0_n),
        fd_tight: during(&loads.fd_b0_n),
        md: level(&loads.md_b0_n_m),
        impulse: imp.force_n_s.b0_norm,
        angular_impulse: imp.torque_n_m_s.b0_norm,
    };
    Ok(Run {
        role,
        traj,
        dev,
        ea_unwrapped,
        loads,
        imp,
        peaks,
        consistency,
        duration,
        pulses,
        ties,
        measures,
    })
}

fn zero_ref_to_none(r: Result<f64, CompareError>) -> Result<Option<f64>, CompareError> {
    match r {
        Ok(x) => Ok(Some(x)),
        Err(CompareError::ZeroReference { .. }) => Ok(None),
        Err(e) => Err(e),
    }
}

fn analyse_case<'a>(scenario: &Scenario, runs: &CaseRuns<'a>) -> Result<CaseData<'a>, ReportError> {
    let case = runs.case;
    let ff = runs.free_flight;
    let coupled = analyse(scenario, case, Role::Coupled, runs.coupled, ff)?;
    let paper = analyse(scenario, case, Role::Paper, runs.paper, ff)?;
    let reference = analyse(scenario, case, Role::Reference, runs.reference, ff)?;
    let mut audits = Vec::with_capacity(4);
    for (role, traj) in [
        (Role::Coupled, runs.coupled),
        (Role::Paper, runs.paper),
        (Role::FreeFlight, runs.free_flight),
        (Role::Reference, runs.reference),
    ] {
        let a = audit(scenario, case, traj)
            .map_err(ctx(case, format!("audit of the {}", role.name())))?;
        audits.push((role, a));
    }
    let dev_c = deviation_table(runs.coupled, runs.reference, ff)
        .map_err(ctx(case, "deviation table of the coupled model".into()))?;
    let dev_p = deviation_table(runs.paper, runs.reference, ff)
        .map_err(ctx(case, "deviation table of the paper form".into()))?;
    let load_c = disturbance_table_loads(&coupled.loads, &reference.loads)
        .map_err(ctx(case, "disturbance table of the coupled model".into()))?;
    let load_p = disturbance_table_loads(&paper.loads, &reference.loads)
        .map_err(ctx(case, "disturbance table of the paper form".into()))?;
    let ew_c = zero_ref_to_none(e_omega_nrmse(runs.coupled, runs.reference, ff))
        .map_err(ctx(case, "e_ω NRMSE of the coupled model".into()))?;
    let ew_p = zero_ref_to_none(e_omega_nrmse(runs.paper, runs.reference, ff))
        .map_err(ctx(case, "e_ω NRMSE of the paper form".into()))?;
    Ok(CaseData {
        case,
        slug: slug(&case.name),
        runs: [coupled, paper, reference],
        audits,
        dev_c,
        dev_p,
        load_c,
        load_p,
        ew_nrmse: (ew_c, ew_p),
    })
}

// ---------------------------------------------------------------------------------------
// Figures
// ---------------------------------------------------------------------------------------

/// A figure of a vector quantity: one panel per component, one curve per run.
fn vector_figure(
    title: String,
    note: String,
    components: [(&str, &str); 3],
    unit: &str,
    curves: &[(Role, &Series<Vector3<f64>>)],
    markers_s: &[f64],
) -> Figure {
    let panels = components
        .iter()
        .enumerate()
        .map(|(i, (caption, quantity))| {
            let mut p = Panel::new(
                *caption,
                *quantity,
                unit,
                curves
                    .iter()
                    .map(|(role, s)| Curve::from_series(role.name(), role.style(), &s.component(i)))
                    .collect(),
            );
            p.markers_s = markers_s.to_vec();
            p
        })
        .collect();
    Figure {
        title,
        note: Some(note),
        panels,
    }
}

struct FigureOut {
    path: PathBuf,
    alt: String,
    figure: Figure,
}

fn fig_path(slug: &str, what: &str) -> PathBuf {
    PathBuf::from("figures").join(format!("{slug}-{what}.svg"))
}

fn first_pulse<'r>(d: &'r CaseData<'_>) -> Option<&'r Pulse> {
    d.reference()
        .pulses
        .first()
        .or_else(|| d.coupled().pulses.first())
}

fn case_figures(
    scenario: &Scenario,
    d: &CaseData<'_>,
    paper: Option<&PaperCase>,
) -> (Vec<FigureOut>, Vec<FigureOut>, Option<FigureOut>) {
    let case = d.case;
    let releases = case.release_times_s(scenario.ips.count);
    let figs = paper.map(|p| p.figures);
    let dev_fig = figs.map_or(String::new(), |f| format!(" (paper Fig. {})", f.0));
    let dist_fig = figs.map_or(String::new(), |f| format!(" (paper Fig. {})", f.1));
    let runs = &d.runs;
    let dev_note = "deviation from the free-flight run; grey lines: releases".to_string();
    let n_frame = [
        ("x (N frame)", "x"),
        ("y (N frame)", "y"),
        ("z (N frame)", "z"),
    ];
    let with = |q: &str, parts: [(&'static str, &'static str); 3]| -> [(String, String); 3] {
        parts.map(|(c, s)| (c.to_string(), format!("{q},{s}")))
    };
    let mk = |what: &str,
              title: String,
              note: String,
              comps: [(String, String); 3],
              unit: &str,
              pick: &dyn Fn(&Run<'_>) -> Series<Vector3<f64>>| {
        let series: Vec<(Role, Series<Vector3<f64>>)> =
            runs.iter().map(|r| (r.role, pick(r))).collect();
        let refs: Vec<(Role, &Series<Vector3<f64>>)> =
            series.iter().map(|(r, s)| (*r, s)).collect();
        let comps_ref = [
            (comps[0].0.as_str(), comps[0].1.as_str()),
            (comps[1].0.as_str(), comps[1].1.as_str()),
            (comps[2].0.as_str(), comps[2].1.as_str()),
        ];
        FigureOut {
            path: fig_path(&d.slug, what),
            alt: title.clone(),
            figure: vector_figure(title, note, comps_ref, unit, &refs, &releases),
        }
    };
    let name = &case.name;
    let deviations = vec![
        mk(
            "e_r",
            format!("{name}: position deviation e_r = r0 − r0,ff{dev_fig}"),
            dev_note.clone(),
            with("e_r", n_frame),
            "m",
            &|r| r.dev.e_r_m.clone(),
        ),
        mk(
            "e_v",
            format!("{name}: velocity deviation e_v = v0 − v0,ff{dev_fig}"),
            dev_note.clone(),
            with("e_v", n_frame),
            "m/s",
            &|r| r.dev.e_v_m_s.clone(),
        ),
        mk(
            "e_a",
            format!("{name}: attitude deviation e_a (Euler z-y′-x″){dev_fig}"),
            format!("{dev_note}; angles unwrapped across ±180°"),
            [
                ("yaw".into(), "e_a,yaw".into()),
                ("pitch".into(), "e_a,pitch".into()),
                ("roll (spin phase)".into(), "e_a,roll".into()),
            ],
            "deg",
            &|r| r.ea_unwrapped.clone(),
        ),
        mk(
            "e_w",
            format!("{name}: angular-velocity deviation e_ω = ω0 − ω0,ff{dev_fig}"),
            format!("{dev_note}; in B0"),
            with(
                "e_ω",
                [("x (B0, spin axis)", "x"), ("y (B0)", "y"), ("z (B0)", "z")],
            ),
            "rev/s",
            &|r| r.dev.e_w_rev_s(),
        ),
    ];
    let b0 = [("x (B0, spin axis)", "x"), ("y (B0)", "y"), ("z (B0)", "z")];
    let load_note = "on the satellite, in B0; jumps at releases and tightenings drawn as steps; grey lines: releases".to_string();
    let loads = vec![
        mk(
            "f_d",
            format!("{name}: disturbance force F_d{dist_fig}"),
            load_note.clone(),
            with("F_d", b0),
            "N",
            &|r| r.loads.fd_b0_n.clone(),
        ),
        mk(
            "m_d",
            format!("{name}: disturbance torque M_d about the satellite CoM{dist_fig}"),
            load_note,
            with("M_d", b0),
            "N·m",
            &|r| r.loads.md_b0_n_m.clone(),
        ),
    ];
    let mut loads = loads;
    for (f, (q, unit, pick)) in loads.iter_mut().zip([
        (
            "‖F_d‖",
            "N",
            (|r: &Run<'_>| r.loads.fd_b0_n.norm()) as fn(&Run<'_>) -> Series<f64>,
        ),
        ("‖M_d‖", "N·m", |r: &Run<'_>| r.loads.md_b0_n_m.norm()),
    ]) {
        let mut p = Panel::new(
            format!("{q} (logarithmic scale)"),
            q,
            unit,
            runs.iter()
                .map(|r| Curve::from_series(r.role.name(), r.role.style(), &pick(r)))
                .collect(),
        );
        p.log_y = true;
        p.markers_s = releases.clone();
        f.figure.panels.push(p);
    }
    let pulse = first_pulse(d).map(|p| {
        let t_on = p.t_onset_s;
        let k = p.ips;
        let (lo, hi) = (t_on + PULSE_WINDOW_S.0, t_on + PULSE_WINDOW_S.1);
        let axis = TimeAxis::ms_from(t_on, "t − t_on (ms)");
        let window = |s: &Series<f64>| -> Option<(f64, f64)> {
            Some((lo.max(s.start_s()), hi.min(s.end_s())))
        };
        let mut panels = Vec::new();
        let tension: Vec<Curve> = runs
            .iter()
            .filter_map(|r| {
                r.ties
                    .get(k - 1)
                    .map(|h| Curve::from_series(r.role.name(), r.role.style(), &h.tension_n))
            })
            .collect();
        let stretch: Vec<Curve> = runs
            .iter()
            .filter_map(|r| {
                r.ties.get(k - 1).map(|h| {
                    Curve::from_series(r.role.name(), r.role.style(), &h.stretch_m.map(|x| x * 1e3))
                })
            })
            .collect();
        let fd: Vec<Curve> = runs
            .iter()
            .map(|r| Curve::from_series(r.role.name(), r.role.style(), &r.loads.fd_b0_n.norm()))
            .collect();
        let w = window(&d.reference().loads.fd_b0_n.norm());
        for (caption, quantity, unit, curves) in [
            (
                format!("stop tension of IPS {k}, recomputed from the states"),
                format!("T_{k}"),
                "N",
                tension,
            ),
            (
                format!("tie stretch of IPS {k} (taut above 0)"),
                format!("δ_{k}"),
                "mm",
                stretch,
            ),
            (
                "‖F_d‖ as reported (all connections)".to_string(),
                "‖F_d‖".to_string(),
                "N",
                fd,
            ),
        ] {
            let mut panel = Panel::new(caption, quantity, unit, curves);
            panel.window_s = w;
            panel.axis = axis.clone();
            panel.markers_s = vec![t_on];
            panels.push(panel);
        }
        let title = format!(
            "{name}: first tightening (IPS {k}, onset t_on = {} s in the reference)",
            fmt_trim(t_on, 6)
        );
        FigureOut {
            path: fig_path(&d.slug, "pulse"),
            alt: title.clone(),
            figure: Figure {
                title,
                note: Some(format!(
                    "window [t_on − {} ms, t_on + {} ms]; grey line: the reference's onset",
                    fmt_trim(-PULSE_WINDOW_S.0 * 1e3, 3),
                    fmt_trim(PULSE_WINDOW_S.1 * 1e3, 3)
                )),
                panels,
            },
        }
    });
    (deviations, loads, pulse)
}

// ---------------------------------------------------------------------------------------
// Markdown
// ---------------------------------------------------------------------------------------

fn pct(model: f64, reference: f64) -> String {
    table2_percent(model, reference).map_or_else(|| "—".into(), |p| format!("{} %", fmt_sig(p, 3)))
}

fn opt(x: Option<f64>, sig: usize) -> String {
    x.map_or_else(|| "—".into(), |v| fmt_sig(v, sig))
}

/// Table-2 style, coupled and paper form side by side against the reference.
fn combined_table(o: &mut String, tc: &Table, tp: &Table) {
    let _ = writeln!(
        o,
        "| quantity | component | RMS reference (≙ the paper's FE column) | RMS coupled (Table-2 %) | RMS paper form (Table-2 %) | NRMSE coupled | NRMSE paper form |"
    );
    let _ = writeln!(o, "|---|---|---:|---:|---:|---:|---:|");
    for (gc, gp) in tc.groups.iter().zip(&tp.groups) {
        for (rc, rp) in gc.rows.iter().zip(&gp.rows) {
            let u = &rc.unit;
            let _ = writeln!(
                o,
                "| {} | {} | {} {u} | {} {u} ({}) | {} {u} ({}) | {} | {} |",
                gc.quantity,
                rc.component,
                fmt_sig(rc.rms_reference, 4),
                fmt_sig(rc.rms_model, 4),
                pct(rc.rms_model, rc.rms_reference),
                fmt_sig(rp.rms_model, 4),
                pct(rp.rms_model, rp.rms_reference),
                opt(rc.nrmse, 3),
                opt(rp.nrmse, 3),
            );
        }
        let u = &gc.unit;
        let _ = writeln!(
            o,
            "| {q} | ‖{q}‖ (vector) | {} {u} | {} {u} ({}) | {} {u} ({}) | {} | {} |",
            fmt_sig(gc.rms_norm_reference, 4),
            fmt_sig(gc.rms_norm_model, 4),
            pct(gc.rms_norm_model, gc.rms_norm_reference),
            fmt_sig(gp.rms_norm_model, 4),
            pct(gp.rms_norm_model, gp.rms_norm_reference),
            opt(gc.vector_nrmse, 3),
            opt(gp.vector_nrmse, 3),
            q = gc.quantity,
        );
    }
}

fn image(o: &mut String, f: &FigureOut) {
    // Paths are relative and use '/' on every platform.
    let path: Vec<String> = f
        .path
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let _ = writeln!(o, "![{}]({})\n", esc(&f.alt), path.join("/"));
}

fn tolerance_text(t: &[Tolerance]) -> String {
    t.iter()
        .map(|x| {
            format!(
                "{}{} ≤ {}",
                x.metric.formula(),
                x.scale.label(),
                fmt_trim(x.value, 2)
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn tolerances_for(role: Role) -> Vec<Tolerance> {
    match role {
        Role::Reference => reference_tolerances(),
        _ => analytic_tolerances(),
    }
}

const AUDIT_COLUMNS: [AuditMetric; 4] = [
    AuditMetric::MomentumDrift,
    AuditMetric::AngularMomentumDrift,
    AuditMetric::EnergyRise,
    AuditMetric::QuaternionNorm,
];

fn audit_section(o: &mut String, d: &CaseData<'_>) -> Vec<(Role, bool)> {
    let _ = writeln!(
        o,
        "Against the tolerances of section 2: analytic models ≤ 1e-10 (|q| ≤ 1e-12), the reference looser. ✓ within, ✗ outside.\n"
    );
    let _ = writeln!(
        o,
        "| model | max\\|ΔP\\| / Σ m max\\|v\\| | max\\|ΔH\\| / \\|H(0)\\| | energy rise / E(0) | max\\|\\|q\\| − 1\\| | max\\|E − E(0)\\| / E(0) | e_spring consistency / E(0) | verdict |"
    );
    let _ = writeln!(o, "|---|---:|---:|---:|---:|---:|---:|---|");
    let mut verdicts = Vec::new();
    for (role, a) in &d.audits {
        let tols = tolerances_for(*role);
        let mut failed = Vec::new();
        let mut cells = Vec::new();
        for m in AUDIT_COLUMNS {
            match tols.iter().find(|t| t.metric == m) {
                Some(t) => {
                    let v = t.check(a);
                    if !v.pass {
                        failed.push(m.label());
                    }
                    cells.push(format!(
                        "{} {}",
                        fmt_drift(v.measured),
                        if v.pass { "✓" } else { "✗" }
                    ));
                }
                None => cells.push(fmt_drift(a.value(m, Scale::Absolute))),
            }
        }
        let verdict = if failed.is_empty() {
            "pass".to_string()
        } else {
            format!("**FAIL** ({})", failed.join(", "))
        };
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {verdict} |",
            role.name(),
            cells.join(" | "),
            fmt_drift(a.energy_drift_rel()),
            fmt_drift(a.spring_mismatch_rel()),
        );
        verdicts.push((*role, failed.is_empty()));
    }
    if let Some((_, a)) = d.audits.iter().find(|(r, _)| *r == Role::Paper) {
        let t = Tolerance::angular_momentum(1e-10).check(a);
        let why = match d.case.model {
            ModelKind::Unfold => {
                "J_ua has no parallel-axis terms and the rotational equation no moment arms of the hinge forces (eq. 9)"
            }
            ModelKind::Expand => {
                "the satellite's torque is only the rotated spring torque; no connection force contributes a moment arm (eq. 12)"
            }
        };
        if t.pass {
            let _ = writeln!(
                o,
                "\nThe paper form is expected to FAIL the angular-momentum check ({why}), but here it passes (|ΔH|/|H(0)| = {}): the run is too short or too symmetric to show the omission.",
                fmt_sig(t.measured, 3)
            );
        } else {
            let _ = writeln!(
                o,
                "\nThe paper form FAILS the angular-momentum check, as expected: {why}. That is the point of keeping it — |ΔH|/|H(0)| = {}, {}× the tolerance.",
                fmt_sig(t.measured, 3),
                fmt_sig(t.measured / t.limit, 2)
            );
        }
    }
    verdicts
}

fn pulses_section(o: &mut String, d: &CaseData<'_>) {
    let (c, r, p) = (
        &d.coupled().pulses,
        &d.reference().pulses,
        &d.paper().pulses,
    );
    let _ = writeln!(
        o,
        "Every tightening of every tie, detected from the tie stretch δ recomputed from the body states (T = k_stop·δ + c_stop·δ̇ while taut; impulse ∫T dt over the pulse). Coupled {} pulses, reference {}, paper form {}. Matched by IPS and number; Δ = coupled − reference, % = |coupled − reference| / reference.\n",
        c.len(),
        r.len(),
        p.len()
    );
    let _ = writeln!(
        o,
        "| IPS | # | onset coupled (s) | onset reference (s) | Δ onset (µs) | impulse coupled (N·s) | impulse reference (N·s) | % | peak coupled (N) | peak reference (N) | % |"
    );
    let _ = writeln!(
        o,
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    let key = |x: &Pulse| (x.ips, x.index);
    let mut rows: Vec<(Option<&Pulse>, Option<&Pulse>)> = r
        .iter()
        .map(|rp| (c.iter().find(|cp| key(cp) == key(rp)), Some(rp)))
        .collect();
    rows.extend(
        c.iter()
            .filter(|cp| !r.iter().any(|rp| key(rp) == key(cp)))
            .map(|cp| (Some(cp), None)),
    );
    for (cp, rp) in rows {
        let any = cp.or(rp).map_or((0, 0), key);
        let on = |x: Option<&Pulse>| x.map_or_else(|| "—".into(), |p| fmt_trim(p.t_onset_s, 7));
        let both = |f: fn(&Pulse) -> f64| match (cp, rp) {
            (Some(a), Some(b)) => (fmt_sig(f(a), 4), fmt_sig(f(b), 4), pct(f(a), f(b))),
            (Some(a), None) => (fmt_sig(f(a), 4), "—".into(), "—".into()),
            (None, Some(b)) => ("—".into(), fmt_sig(f(b), 4), "—".into()),
            (None, None) => ("—".into(), "—".into(), "—".into()),
        };
        let dt = match (cp, rp) {
            (Some(a), Some(b)) => fmt_sig((a.t_onset_s - b.t_onset_s) * 1e6, 3),
            _ => "—".into(),
        };
        let (ic, ir, ip) = both(|p| p.impulse_n_s);
        let (pc, pr, pp) = both(|p| p.peak_n);
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {dt} | {ic} | {ir} | {ip} | {pc} | {pr} | {pp} |",
            any.0,
            any.1,
            on(cp),
            on(rp)
        );
    }
}

fn impulses_section(o: &mut String, d: &CaseData<'_>) {
    let _ = writeln!(
        o,
        "Two definitions. **B0 components** ∫F_d dt and ∫M_d dt, integrating the components in the rotating satellite frame — the paper's impulse and angular impulse (not a momentum change, because B0 rotates). **N frame** ‖∫R0·F_d dt‖ = m0‖Δv0‖ (the satellite's momentum change) and ‖∫R0·M_d dt‖ = ‖Δ(R0·J0·ω0)‖ (the change of its own angular momentum); the last column checks those identities against the satellite's motion (mismatch relative to ∫‖x‖ dt). Jump-aware trapezoid over t ∈ [{}, {}] s.\n",
        fmt_trim(d.coupled().imp.t_start_s, 6),
        fmt_trim(d.coupled().imp.t_end_s, 6)
    );
    let _ = writeln!(
        o,
        "| load | model | ∫x dt in B0 (x, y, z) | ‖∫x dt‖ B0 (paper's) | ‖∫R0·x dt‖ N frame | satellite's own change | mismatch | ∫‖x‖ dt |"
    );
    let _ = writeln!(o, "|---|---|---|---:|---:|---:|---:|---:|");
    for (load, unit) in [("F_d", "N·s"), ("M_d", "N·m·s")] {
        for r in &d.runs {
            let (i, own, mis) = if load == "F_d" {
                (
                    &r.imp.force_n_s,
                    r.consistency.momentum_change_n_s.norm(),
                    r.consistency.force_mismatch_rel,
                )
            } else {
                (
                    &r.imp.torque_n_m_s,
                    r.consistency.angular_momentum_change_n_m_s.norm(),
                    r.consistency.torque_mismatch_rel,
                )
            };
            let _ = writeln!(
                o,
                "| {load} | {} | ({}, {}, {}) {unit} | {} {unit} | {} {unit} | {} {unit} | {} | {} {unit} |",
                r.role.name(),
                fmt_sig(i.b0.x, 3),
                fmt_sig(i.b0.y, 3),
                fmt_sig(i.b0.z, 3),
                fmt_sig(i.b0_norm, 3),
                fmt_sig(i.inertial_norm, 3),
                fmt_sig(own, 3),
                fmt_sig(mis, 2),
                fmt_sig(i.of_norm, 3),
            );
        }
    }
}

fn duration_section(o: &mut String, d: &CaseData<'_>) {
    let rule = match d.case.model {
        ModelKind::Unfold => {
            "U: from the first release until every hinge angle stays within 2 % of α0 of its rest (α = 0)"
        }
        ModelKind::Expand => {
            "E: from the first release until every stop tie stays taut to the end of the run (the onset of the final tightening); the last slackening — the end of the last bounce — is given beside it"
        }
    };
    let _ = writeln!(
        o,
        "Definition — {rule}. In detail: {}.\n",
        d.coupled().duration.rule
    );
    let _ = writeln!(
        o,
        "| model | duration (s) | settled at (s) | last slackening (s) |"
    );
    let _ = writeln!(o, "|---|---:|---:|---:|");
    for r in &d.runs {
        let du = &r.duration;
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} |",
            r.role.name(),
            du.duration_s
                .map_or_else(|| "not settled".into(), |x| fmt_sig(x, 4)),
            du.t_settled_s
                .map_or_else(|| "—".into(), |x| fmt_trim(x, 6)),
            du.t_last_slackening_s
                .map_or_else(|| "—".into(), |x| fmt_trim(x, 6)),
        );
    }
}

struct CaseSummary {
    audits: Vec<(Role, bool)>,
}

fn case_section(
    o: &mut String,
    index: usize,
    d: &CaseData<'_>,
    figs: &(Vec<FigureOut>, Vec<FigureOut>, Option<FigureOut>),
) -> CaseSummary {
    let case = d.case;
    let model = match case.model {
        ModelKind::Unfold => "model U, spring-hinge unfolding",
        ModelKind::Expand => "model E, spring expansion",
    };
    let _ = writeln!(
        o,
        "### 3.{index}. Case `{}` ({model}, te = {} s)\n",
        case.name,
        fmt_trim(case.interval_s, 6)
    );
    let _ = writeln!(
        o,
        "Rows: coupled {}, paper form {}, free flight {}, reference {}; t ∈ [0, {}] s.\n",
        d.coupled().traj.samples.len(),
        d.paper().traj.samples.len(),
        d.audits
            .iter()
            .find(|(r, _)| *r == Role::FreeFlight)
            .map_or(0, |(_, a)| a.samples),
        d.reference().traj.samples.len(),
        fmt_trim(case.end_s, 6)
    );
    let _ = writeln!(o, "#### Deviations from free flight\n");
    for f in &figs.0 {
        image(o, f);
    }
    let _ = writeln!(o, "#### Disturbance on the satellite\n");
    for f in &figs.1 {
        image(o, f);
    }
    if let Some(f) = &figs.2 {
        let _ = writeln!(
            o,
            "Zoom on the first tightening, where the reference and the coupled model can be compared pulse by pulse:\n"
        );
        image(o, f);
    } else if case.model == ModelKind::Expand {
        let _ = writeln!(o, "No tightening in any run: no pulse zoom.\n");
    }
    let _ = writeln!(o, "#### Comparison with the reference (Table-2 style)\n");
    let _ = writeln!(
        o,
        "Window t ∈ [{}, {}] s. RMS = sqrt(∫x² dt / T), jump-aware trapezoid on the union of the sample times; Table-2 % = |RMS_model − RMS_ref| / RMS_ref (the paper's metric, blind to phase and shape); NRMSE = RMS(model − ref) / RMS(ref) per component, and RMS‖model − ref‖ / RMS‖ref‖ for the vector. The reference plays the role of the paper's finite-element model.\n",
        fmt_trim(d.load_c.t_start_s, 6),
        fmt_trim(d.load_c.t_end_s, 6)
    );
    combined_table(o, &d.load_c, &d.load_p);
    if case.model == ModelKind::Expand {
        let _ = writeln!(
            o,
            "\nFor model E the RMS and NRMSE of F_d and M_d are dominated by the stop pulses (≈ 0.3 ms wide, ≈ 1.5e5 N): a pulse shifted by a fraction of its width already counts as a large pointwise difference. Compare the pulses by their impulse and peak (\"Stop pulses\" below) and by the motion they cause (the deviations).",
        );
    }
    let _ = writeln!(o, "\nDeviations from free flight, same metrics:\n");
    combined_table(o, &d.dev_c, &d.dev_p);
    let vec_nrmse = |t: &Table, q: &str| t.group(q).and_then(|g| g.vector_nrmse);
    let _ = writeln!(
        o,
        "\nVector NRMSE against the reference — e_ω: coupled {}, paper form {}; F_d: coupled {}, paper form {}; M_d: coupled {}, paper form {}.\n",
        opt(d.ew_nrmse.0, 3),
        opt(d.ew_nrmse.1, 3),
        opt(vec_nrmse(&d.load_c, "F_d"), 3),
        opt(vec_nrmse(&d.load_p, "F_d"), 3),
        opt(vec_nrmse(&d.load_c, "M_d"), 3),
        opt(vec_nrmse(&d.load_p, "M_d"), 3),
    );
    let _ = writeln!(o, "#### Peaks\n");
    let names: Vec<(String, String, &LoadPeaks)> = d
        .runs
        .iter()
        .flat_map(|r| {
            [
                (format!("F_d {}", r.role.name()), "N".to_string(), &r.peaks),
                (
                    format!("M_d {}", r.role.name()),
                    "N·m".to_string(),
                    &r.peaks,
                ),
            ]
        })
        .collect();
    let rows: Vec<(&str, &str, &crate::metrics::VectorPeaks)> = names
        .iter()
        .map(|(n, u, p)| {
            let v = if n.starts_with("F_d") {
                &p.force_n
            } else {
                &p.torque_n_m
            };
            (n.as_str(), u.as_str(), v)
        })
        .collect();
    let _ = writeln!(
        o,
        "Largest |component| (signed) and largest norm of the loads, with their instants (s).\n"
    );
    let _ = writeln!(o, "{}", render_peaks(&rows));
    let _ = writeln!(o, "#### Impulses\n");
    impulses_section(o, d);
    let _ = writeln!(o, "\n#### Deployment duration\n");
    duration_section(o, d);
    if case.model == ModelKind::Expand {
        let _ = writeln!(o, "\n#### Stop pulses\n");
        pulses_section(o, d);
    }
    let _ = writeln!(o, "\n#### Conservation audit\n");
    let audits = audit_section(o, d);
    let _ = writeln!(o);
    CaseSummary { audits }
}

fn spin_facts(scenario: &Scenario, d: &CaseData<'_>, paper: PaperCase) -> CaseFacts {
    let (_, _, js) = scenario.composite(d.case.model, Pose::Stowed);
    let (_, _, jd) = scenario.composite(d.case.model, Pose::Deployed);
    let w0 = scenario.satellite.omega0_rad_s.x;
    let rel = js[(0, 0)] / jd[(0, 0)] - 1.0;
    let end = |r: &Run<'_>| {
        let ew = r.dev.e_w_rev_s();
        let ewx = ew.values().last().map_or(0.0, |v| v.x);
        let roll = r.ea_unwrapped.values().last().map_or(0.0, |v| v.z);
        (ewx, roll)
    };
    let (c, p) = (end(d.coupled()), end(d.paper()));
    CaseFacts {
        name: d.case.name.clone(),
        model: d.case.model,
        te_s: d.case.interval_s,
        n_ips: scenario.ips.count,
        paper,
        coupled: d.coupled().measures,
        paper_form: d.paper().measures,
        predicted_dw_rev_s: w0 * rel / std::f64::consts::TAU,
        predicted_dw_rel: rel,
        end_ewx_rev_s: (c.0, p.0),
        end_roll_deg: (c.1, p.1),
        t_end_s: d.coupled().dev.e_w_rad_s.end_s(),
        ew_nrmse: d.ew_nrmse,
        max_onset_rate_m_s: d
            .coupled()
            .pulses
            .iter()
            .map(|p| p.onset_rate_m_s.abs())
            .reduce(f64::max),
        mass_ratio: scenario.ips.mass_kg / scenario.satellite.mass_kg,
        ev_max_m_s: d.coupled().dev.e_v_m_s.peak_norm().value,
    }
}

fn claims_section(o: &mut String, facts: &[CaseFacts], data: &[CaseData<'_>]) {
    let _ = writeln!(o, "## 4. The paper's claims vs ours\n");
    if facts.is_empty() {
        let _ = writeln!(
            o,
            "No case of this scenario is one of the paper's working conditions (U with te = 0.01 s or 0.4 s, E with te = 0.01 s or 0.08 s): nothing to compare.\n"
        );
        return;
    }
    let _ = writeln!(
        o,
        "One row per claim of SPEC §7 (the paper's §4 text). Verdict: \"same order\" when |log10(measured / claimed)| < 0.5, otherwise ×10^k with k the rounded decade; the duration also with its signed difference. Measured values to 3 significant figures; the measure used is stated per row (\"stop pulses\": from each tightening to its slackening, detected from the run's own states).\n"
    );
    let _ = writeln!(
        o,
        "| case | claim | measured as | paper | coupled | paper form | reference | verdict coupled | verdict paper form |"
    );
    let _ = writeln!(o, "|---|---|---|---|---:|---:|---:|---|---|");
    for f in facts {
        let reference = data
            .iter()
            .find(|d| d.case.name == f.name)
            .map(|d| d.reference().measures);
        for c in &f.paper.claims {
            let q = c.quantity;
            let (mc, mp) = (f.coupled.get(q), f.paper_form.get(q));
            let _ = writeln!(
                o,
                "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} |",
                f.name,
                q.label(),
                q.measure(f.model),
                claims::claim_text(c),
                claims::measured_text(q, mc),
                claims::measured_text(q, mp),
                claims::measured_text(q, reference.and_then(|r| r.get(q))),
                claims::verdict(q, mc, c.value),
                claims::verdict(q, mp, c.value),
            );
        }
    }
    let _ = writeln!(o);
    let _ = writeln!(o, "{}", claims::inconsistency_text(facts));
}

fn summary_section(o: &mut String, data: &[CaseData<'_>], summaries: &[CaseSummary]) {
    let _ = writeln!(o, "## 2. Summary\n");
    let _ = writeln!(
        o,
        "Conservation audit verdict of every run against its tolerances (details per case in section 3, \"Conservation audit\"), vector NRMSE against the reference, and deployment duration.\n"
    );
    let _ = writeln!(
        o,
        "Audit tolerances — analytic models (coupled, paper form, free flight): {}. Reference (a first-order rapier integration, so looser): {}. ΔP is relative to the momentum scale Σ m_i max_t|v_i|, H is about the system CoM, the energy rise is max_t (E(t) − min_{{s≤t}} E(s)) with the spring and stop potential recomputed from the body states; max|E − E(0)|/E(0) (with damping the energy must fall) and the consistency of the reported e_spring are shown without a limit. The paper form is expected to fail the angular-momentum check: that is the point of keeping it.\n",
        tolerance_text(&analytic_tolerances()),
        tolerance_text(&reference_tolerances())
    );
    let _ = writeln!(
        o,
        "| case | model | audit | e_ω NRMSE | F_d NRMSE | M_d NRMSE | duration (s) |"
    );
    let _ = writeln!(o, "|---|---|---|---:|---:|---:|---:|");
    for (d, s) in data.iter().zip(summaries) {
        for (role, pass) in &s.audits {
            let verdict = if *pass { "pass" } else { "**FAIL**" };
            let (ew, fd, md, dur) = match role {
                Role::Coupled | Role::Paper => {
                    let (t, ew, r) = if *role == Role::Coupled {
                        (&d.load_c, d.ew_nrmse.0, d.coupled())
                    } else {
                        (&d.load_p, d.ew_nrmse.1, d.paper())
                    };
                    (
                        opt(ew, 3),
                        opt(t.group("F_d").and_then(|g| g.vector_nrmse), 3),
                        opt(t.group("M_d").and_then(|g| g.vector_nrmse), 3),
                        opt(r.duration.duration_s, 4),
                    )
                }
                Role::Reference => (
                    "—".into(),
                    "—".into(),
                    "—".into(),
                    opt(d.reference().duration.duration_s, 4),
                ),
                Role::FreeFlight => ("—".into(), "—".into(), "—".into(), "—".into()),
            };
            let _ = writeln!(
                o,
                "| `{}` | {} | {verdict} | {ew} | {fd} | {md} | {dur} |",
                d.case.name,
                role.name()
            );
        }
    }
    let _ = writeln!(o);
}

/// A relative drift as text: below 1e-12 it is round-off, whose digits depend on the
/// machine's libm (FMA or not), so only its bucket is printed and the report stays
/// byte-identical across machines.
fn fmt_drift(x: f64) -> String {
    if x.abs() < 1e-12 {
        "<1e-12".into()
    } else {
        fmt_sig(x, 3)
    }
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
        "Runs of every case: **coupled** — the exact Newton–Euler model (constraint forces eliminated, conserves momentum and angular momentum); **paper form** — the equations as published (eqs. 9 and 12), kept to show what their omissions cost; **free flight** — every IPS locked for the whole run, the baseline of the deviations; **reference** — the independent reference, in the role of the paper's finite-element model. Every number is measured from the trajectories by spinsat-compare and printed to fixed significant figures.\n"
    );
    let _ = writeln!(
        md,
        "Contents: 1. Scenario · 2. Summary · 3. Cases ({}) · 4. The paper's claims vs ours · 5. Reference convergence · 6. Settings and versions\n",
        data.iter()
            .map(|d| format!("`{}`", d.case.name))
            .collect::<Vec<_>>()
            .join(", ")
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
    Ok(files)
}
