//! Section 3: one case — figures, comparison tables, peaks, impulses, duration, pulses,
//! audit.

use std::fmt::Write;

use spinsat_compare::{LoadPeaks, Pulse, fmt_sig, fmt_trim, render_peaks};
use spinsat_scenario::ModelKind;

use crate::analysis::{CaseData, Role};
use crate::audit_section::audit_section;
use crate::case_figures::FigureOut;
use crate::markdown::{combined_table, image, pct};

pub(crate) fn pulses_section(o: &mut String, d: &CaseData<'_>) {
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

pub(crate) fn impulses_section(o: &mut String, d: &CaseData<'_>) {
    let _ = writeln!(
        o,
        "Two definitions. **B0 components** ∫F_d dt and ∫M_d dt, integrating the components in the rotating satellite frame — the paper's impulse and angular impulse (not a momentum change, because B0 rotates). **N frame** ‖∫R0·F_d dt‖ (in exact arithmetic the satellite's momentum change m0‖Δv0‖) and ‖∫R0·M_d dt‖. Jump-aware trapezoid on each run's own rows over t ∈ [{}, {}] s.\n",
        fmt_trim(d.coupled().imp.t_start_s, 6),
        fmt_trim(d.coupled().imp.t_end_s, 6)
    );
    let _ = writeln!(
        o,
        "| load | model | ∫x dt in B0 (x, y, z) | ‖∫x dt‖ B0 (paper's) | ‖∫R0·x dt‖ N frame | ∫‖x‖ dt |"
    );
    let _ = writeln!(o, "|---|---|---|---:|---:|---:|");
    for (load, unit) in [("F_d", "N·s"), ("M_d", "N·m·s")] {
        for r in &d.runs {
            let i = if load == "F_d" {
                &r.imp.force_n_s
            } else {
                &r.imp.torque_n_m_s
            };
            let _ = writeln!(
                o,
                "| {load} | {} | ({}, {}, {}) {unit} | {} {unit} | {} {unit} | {} {unit} |",
                r.role.name(),
                fmt_sig(i.b0.x, 3),
                fmt_sig(i.b0.y, 3),
                fmt_sig(i.b0.z, 3),
                fmt_sig(i.b0_norm, 3),
                fmt_sig(i.inertial_norm, 3),
                fmt_sig(i.of_norm, 3),
            );
        }
    }
}

pub(crate) fn duration_section(o: &mut String, d: &CaseData<'_>) {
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

pub(crate) struct CaseSummary {
    pub(crate) audits: Vec<(Role, bool)>,
}

pub(crate) fn case_section(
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
    if let Some(text) = pulse_note(d) {
        let _ = writeln!(o, "\n{text}");
    }
    let _ = writeln!(o, "\nDeviations from free flight, same metrics:\n");
    combined_table(o, &d.dev_c, &d.dev_p);
    let _ = writeln!(o, "\n#### Verdict against the reference\n");
    let _ = writeln!(
        o,
        "The verdict of `spinsat compare`, at its default bars for model {} (each line: the measure, its value, its bar):\n",
        case.model.as_str()
    );
    for (who, v) in [("coupled", &d.verdicts.0), ("paper form", &d.verdicts.1)] {
        match v {
            Ok(v) => {
                let _ = writeln!(o, "{}", v.render_markdown());
            }
            Err(e) => {
                let _ = writeln!(o, "The {who} cannot be judged: {e}.\n");
            }
        }
    }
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
    let rows: Vec<(&str, &str, &spinsat_compare::VectorPeaks)> = names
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

/// Model E: how large and how wide the reference's stop pulses are, measured, and what
/// that does to a pointwise comparison of the loads.
fn pulse_note(d: &CaseData<'_>) -> Option<String> {
    let pulses = &d.reference().pulses;
    let widths: Vec<f64> = pulses
        .iter()
        .filter_map(|p| p.t_end_s.map(|e| e - p.t_onset_s))
        .collect();
    let peak = pulses.iter().map(|p| p.peak_n).reduce(f64::max)?;
    let (lo, hi) = widths
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), w| {
            (a.min(*w), b.max(*w))
        });
    let width = if widths.is_empty() {
        "that stay taut".to_string()
    } else {
        format!(
            "{}–{} ms wide (the bounces that slacken)",
            fmt_sig(lo * 1e3, 2),
            fmt_sig(hi * 1e3, 2)
        )
    };
    Some(format!(
        "In this case the reference's {} stop pulses peak at up to {} N and are {width}: where they dominate ∫F² dt, the RMS and pointwise NRMSE of F_d and M_d measure how far the pulses are shifted, not how well they agree. The verdict below judges the pulses by onset, impulse and peak, and the loads outside the pulse windows.",
        pulses.len(),
        fmt_sig(peak, 3),
    ))
}
