//! What the report measures on every run of a case.

use nalgebra::Vector3;
use spinsat_compare::{
    Audit, Bars, CompareError, Comparison, DeploymentDuration, Deviations, Impulses, LoadPeaks,
    Loads, Measure, Pulse, Series, Subject, Table, TieHistory, VerdictTable, audit,
    deployment_duration, deviations, impulses, load_peaks, tie_histories,
};
use spinsat_scenario::{Case, ModelKind, Scenario, Trajectory};

use crate::claims::Measures;
use crate::figures::{self, COUPLED, PAPER, REFERENCE, Style};
use crate::{CaseRuns, ReportError};

/// The runs of a case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Role {
    Coupled,
    Paper,
    FreeFlight,
    Reference,
}

impl Role {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Role::Coupled => "coupled",
            Role::Paper => "paper form",
            Role::FreeFlight => "free flight",
            Role::Reference => "reference",
        }
    }

    pub(crate) fn style(self) -> Style {
        match self {
            Role::Coupled => COUPLED,
            Role::Paper => PAPER,
            Role::Reference => REFERENCE,
            Role::FreeFlight => figures::OTHER,
        }
    }
}

/// Everything measured on one run that is compared (coupled, paper form, reference).
pub(crate) struct Run<'a> {
    pub(crate) role: Role,
    pub(crate) traj: &'a Trajectory,
    pub(crate) dev: Deviations,
    pub(crate) ea_unwrapped: Series<Vector3<f64>>,
    pub(crate) loads: Loads,
    pub(crate) imp: Impulses,
    pub(crate) peaks: LoadPeaks,
    pub(crate) duration: DeploymentDuration,
    pub(crate) pulses: Vec<Pulse>,
    pub(crate) ties: Vec<TieHistory>,
    pub(crate) measures: Measures,
}

pub(crate) struct CaseData<'a> {
    pub(crate) case: &'a Case,
    pub(crate) slug: String,
    pub(crate) runs: [Run<'a>; 3],
    pub(crate) audits: Vec<(Role, Audit)>,
    pub(crate) dev_c: Table,
    pub(crate) dev_p: Table,
    pub(crate) load_c: Table,
    pub(crate) load_p: Table,
    pub(crate) ew_nrmse: (Option<f64>, Option<f64>),
    /// The verdicts of the coupled model and of the paper form against the reference, or
    /// why they cannot be had.
    pub(crate) verdicts: (Result<VerdictTable, String>, Result<VerdictTable, String>),
}

impl CaseData<'_> {
    pub(crate) fn coupled(&self) -> &Run<'_> {
        &self.runs[0]
    }
    pub(crate) fn paper(&self) -> &Run<'_> {
        &self.runs[1]
    }
    pub(crate) fn reference(&self) -> &Run<'_> {
        &self.runs[2]
    }
}

pub(crate) fn ctx(case: &Case, what: String) -> impl Fn(CompareError) -> ReportError + '_ {
    move |source| ReportError::Compare {
        case: case.name.clone(),
        what: what.clone(),
        source: Box::new(source),
    }
}

/// The file-name form of a case name: `[A-Za-z0-9._-]` kept, anything else `_`.
pub(crate) fn slug(name: &str) -> String {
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

/// Largest norm over the samples whose time satisfies `keep`.
pub(crate) fn max_norm_where(s: &Series<Vector3<f64>>, keep: impl Fn(f64) -> bool) -> Option<f64> {
    s.t_s()
        .iter()
        .zip(s.values())
        .filter(|(t, _)| keep(**t))
        .map(|(_, v)| v.norm())
        .reduce(f64::max)
}

pub(crate) fn unwrap_components(
    s: &Series<Vector3<f64>>,
) -> Result<Series<Vector3<f64>>, CompareError> {
    let cols: Vec<Vec<f64>> = (0..3)
        .map(|i| figures::unwrap_deg(&s.values().iter().map(|v| v[i]).collect::<Vec<_>>()))
        .collect();
    let values = (0..s.len())
        .map(|j| Vector3::new(cols[0][j], cols[1][j], cols[2][j]))
        .collect();
    Series::new(s.t_s().to_vec(), values)
}

pub(crate) fn analyse<'a>(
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
        duration,
        pulses,
        ties,
        measures,
    })
}

pub(crate) fn analyse_case<'a>(
    scenario: &Scenario,
    runs: &CaseRuns<'a>,
) -> Result<CaseData<'a>, ReportError> {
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
    // The comparisons with the reference: the same code path, rows and bars as `spinsat
    // compare`.
    let bars = Bars::default_for(case.model);
    let reference_subject = Subject::new("reference", runs.reference);
    let compare = |role: Role, traj: &Trajectory| {
        let who = role.name();
        let c = Comparison::new(
            scenario,
            case,
            &Subject::new(who, traj),
            &reference_subject,
            ff,
        )
        .map_err(ctx(
            case,
            format!("comparison of the {who} with the reference"),
        ))?;
        // A verdict that cannot be had (input too coarse to judge) is reported as such.
        let verdict = c.verdict(&bars).map_err(|e| e.to_string());
        match (c.deviation_table(), c.disturbance_table()) {
            (Ok(d), Ok(l)) => Ok((d, l, verdict)),
            (Err(e), _) | (_, Err(e)) => Err(ctx(
                case,
                format!("comparison of the {who} with the reference"),
            )(e)),
        }
    };
    let (dev_c, load_c, verdict_c) = compare(Role::Coupled, runs.coupled)?;
    let (dev_p, load_p, verdict_p) = compare(Role::Paper, runs.paper)?;
    let ew =
        |v: &Result<VerdictTable, String>| v.as_ref().ok().and_then(|v| v.value(Measure::EOmega));
    let (ew_c, ew_p) = (ew(&verdict_c), ew(&verdict_p));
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
        verdicts: (verdict_c, verdict_p),
    })
}
