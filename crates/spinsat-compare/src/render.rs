//! Markdown rendering of the tables, with deterministic formatting: every number goes
//! through [`fmt_sig`] (a fixed number of significant figures, Rust's exact decimal
//! formatting), so the same figures print the same text on every machine.

use std::fmt::Write;

use crate::audit::{Audit, AuditMetric, Scale, Tolerance};
use crate::events::{DeploymentDuration, Pulse};
use crate::metrics::{Impulses, LoadPeaks, Table, VectorPeaks};

/// `x` with `sig` significant figures: fixed notation when 1e-3 ≤ |x| < 1e5 (rounded
/// value), scientific `{:.(sig−1)e}` otherwise; `0` for zero, `NaN`, `inf`, `-inf`.
pub fn fmt_sig(x: f64, sig: usize) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if x == 0.0 {
        return "0".into();
    }
    let sig = sig.clamp(1, 17);
    let sci = format!("{:.*e}", sig - 1, x);
    let exp: i32 = sci
        .rsplit('e')
        .next()
        .and_then(|e| e.parse().ok())
        .unwrap_or(0);
    if (-3..5).contains(&exp) {
        let decimals = (sig as i32 - 1 - exp).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        sci
    }
}

/// [`fmt_sig`] with trailing zeros of the mantissa removed (`1.00000` → `1`,
/// `1.50e5` → `1.5e5`): for instants, where the zeros carry no information.
pub fn fmt_trim(x: f64, sig: usize) -> String {
    let s = fmt_sig(x, sig);
    let (mantissa, exp) = match s.split_once('e') {
        Some((m, e)) => (m.to_string(), format!("e{e}")),
        None => (s.clone(), String::new()),
    };
    if !mantissa.contains('.') {
        return s;
    }
    let m = mantissa.trim_end_matches('0').trim_end_matches('.');
    format!("{m}{exp}")
}

/// Escapes `|` for a markdown table cell.
fn esc(text: &str) -> String {
    text.replace('|', "\\|")
}

fn opt(x: Option<f64>, sig: usize) -> String {
    x.map_or_else(|| "—".into(), |v| fmt_sig(v, sig))
}

/// The Table-2-style comparison as a markdown table: per component the RMS of the
/// reference and of the model, the paper's percentage and NRMSE, then the vector NRMSE
/// of each quantity.
pub fn render_table(table: &Table, model: &str, reference: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Window t ∈ [{}, {}] s, {} samples. RMS = sqrt(∫x² dt / T) (trapezoid); Table 2 = |RMS_model − RMS_ref| / RMS_ref; NRMSE = RMS(model − ref) / RMS(ref).",
        fmt_trim(table.t_start_s, 6),
        fmt_trim(table.t_end_s, 6),
        table.nodes
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "| quantity | component | RMS {reference} | RMS {model} | Table 2 | NRMSE |"
    );
    let _ = writeln!(s, "|---|---|---:|---:|---:|---:|");
    for g in &table.groups {
        for r in &g.rows {
            let _ = writeln!(
                s,
                "| {} | {} | {} {} | {} {} | {} | {} |",
                g.quantity,
                r.component,
                fmt_sig(r.rms_reference, 4),
                r.unit,
                fmt_sig(r.rms_model, 4),
                r.unit,
                r.percent_diff
                    .map_or_else(|| "—".into(), |p| format!("{} %", fmt_sig(p, 4))),
                opt(r.nrmse, 3)
            );
        }
        let _ = writeln!(
            s,
            "| {} | ‖{}‖ (vector) | {} {} | {} {} | {} | {} |",
            g.quantity,
            g.quantity,
            fmt_sig(g.rms_norm_reference, 4),
            g.unit,
            fmt_sig(g.rms_norm_model, 4),
            g.unit,
            crate::metrics::table2_percent(g.rms_norm_model, g.rms_norm_reference)
                .map_or_else(|| "—".into(), |p| format!("{} %", fmt_sig(p, 4))),
            opt(g.vector_nrmse, 3)
        );
    }
    s
}

fn default_scale(metric: AuditMetric) -> Scale {
    match metric {
        AuditMetric::MomentumDrift => Scale::RelativeToMomentumScale,
        AuditMetric::AngularMomentumDrift => Scale::RelativeToH0,
        AuditMetric::EnergyRise | AuditMetric::EnergyDrift => Scale::RelativeToE0,
        AuditMetric::SpringEnergyMismatch => Scale::RelativeToE0,
        AuditMetric::QuaternionNorm => Scale::Absolute,
    }
}

const METRICS: [AuditMetric; 6] = [
    AuditMetric::MomentumDrift,
    AuditMetric::AngularMomentumDrift,
    AuditMetric::EnergyRise,
    AuditMetric::EnergyDrift,
    AuditMetric::QuaternionNorm,
    AuditMetric::SpringEnergyMismatch,
];

/// The conservation audit as a markdown table. Each metric is shown in its tolerance's
/// scale with limit and verdict when `tolerances` bounds it (one row per tolerance),
/// otherwise in its default scale with no verdict. Ends with the overall verdict.
pub fn render_audit(audit: &Audit, tolerances: &[Tolerance]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Conservation audit — case `{}` (model {}), {} samples, t ∈ [{}, {}] s. E(0) = {} J, |H(0)| = {} N·m·s, Σ m max|v| = {} N·s.",
        audit.case,
        audit.model,
        audit.samples,
        fmt_trim(audit.t_start_s, 6),
        fmt_trim(audit.t_end_s, 6),
        fmt_sig(audit.e0_j, 4),
        fmt_sig(audit.h0_n_m_s.norm(), 4),
        fmt_sig(audit.momentum_scale_n_s, 4),
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "| check | quantity | value | absolute | at t (s) | limit | verdict |"
    );
    let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---|");
    let (mut checked, mut failed) = (0, 0);
    for metric in METRICS {
        let (abs, at) = match metric {
            AuditMetric::MomentumDrift => (audit.max_dp_n_s, audit.t_max_dp_s),
            AuditMetric::AngularMomentumDrift => (audit.max_dh_n_m_s, audit.t_max_dh_s),
            AuditMetric::EnergyRise => (audit.max_rise_j, audit.rise_to_s),
            AuditMetric::EnergyDrift => (audit.max_de_j, audit.t_max_de_s),
            AuditMetric::QuaternionNorm => (audit.max_q_norm_error, audit.t_q_norm_s),
            AuditMetric::SpringEnergyMismatch => {
                (audit.max_spring_mismatch_j, audit.t_spring_mismatch_s)
            }
        };
        let abs_text = if metric.unit() == "1" {
            fmt_sig(abs, 3)
        } else {
            format!("{} {}", fmt_sig(abs, 3), metric.unit())
        };
        let mine: Vec<&Tolerance> = tolerances.iter().filter(|t| t.metric == metric).collect();
        if mine.is_empty() {
            let scale = default_scale(metric);
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | — | — |",
                metric.label(),
                esc(&format!("{}{}", metric.formula(), scale.label())),
                fmt_sig(audit.value(metric, scale), 3),
                abs_text,
                fmt_trim(at, 6)
            );
        }
        for tol in mine {
            let v = tol.check(audit);
            checked += 1;
            if !v.pass {
                failed += 1;
            }
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} |",
                metric.label(),
                esc(&v.quantity()),
                fmt_sig(v.measured, 3),
                abs_text,
                fmt_trim(at, 6),
                fmt_trim(v.limit, 2),
                if v.pass { "pass" } else { "**FAIL**" }
            );
        }
    }
    let _ = writeln!(s);
    if checked == 0 {
        let _ = writeln!(s, "No tolerance given: no verdict.");
    } else if failed == 0 {
        let _ = writeln!(s, "Verdict: **pass** ({checked} of {checked} checks).");
    } else {
        let _ = writeln!(s, "Verdict: **FAIL** ({failed} of {checked} checks fail).");
    }
    s
}

/// The stop tightenings (model E) as a markdown table.
pub fn render_pulses(pulses: &[Pulse]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Stop tightenings, detected from the tie stretch δ recomputed from the body states; T = k_stop·δ + c_stop·δ̇ while taut."
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "| IPS | # | onset (s) | end (s) | onset δ̇ (m/s) | peak T (N) | at (s) | impulse ∫T dt (N·s) | peak ‖F_d‖ reported (N) |"
    );
    let _ = writeln!(s, "|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for p in pulses {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            p.ips,
            p.index,
            fmt_trim(p.t_onset_s, 6),
            p.t_end_s
                .map_or_else(|| "taut at end".into(), |t| fmt_trim(t, 6)),
            fmt_sig(p.onset_rate_m_s, 4),
            fmt_sig(p.peak_n, 4),
            fmt_trim(p.t_peak_s, 6),
            fmt_sig(p.impulse_n_s, 4),
            fmt_sig(p.reported_fd_peak_n, 4)
        );
    }
    s
}

/// The deployment duration with its definition, one paragraph.
pub fn render_duration(d: &DeploymentDuration) -> String {
    let mut s = match (d.duration_s, d.t_settled_s) {
        (Some(dur), Some(t)) => format!(
            "Deployment duration (model {}): {} s (first release {} s → settled {} s).",
            d.model,
            fmt_sig(dur, 4),
            fmt_trim(d.t_first_release_s, 6),
            fmt_trim(t, 6)
        ),
        _ => format!(
            "Deployment duration (model {}): not settled within the trajectory (first release {} s).",
            d.model,
            fmt_trim(d.t_first_release_s, 6)
        ),
    };
    if let Some(t) = d.t_last_slackening_s {
        let _ = write!(s, " Last slackening: {} s.", fmt_trim(t, 6));
    }
    let _ = writeln!(s, " Definition: {}.", d.rule);
    s
}

/// Impulse and angular impulse as a markdown table.
pub fn render_impulses(imp: &Impulses) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Impulses over t ∈ [{}, {}] s (jump-aware trapezoid).",
        fmt_trim(imp.t_start_s, 6),
        fmt_trim(imp.t_end_s, 6)
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "| load | ∫x dt in B0 | ‖∫x dt‖ (B0) | ‖∫R0·x dt‖ (N) | ∫‖x‖ dt | unit |"
    );
    let _ = writeln!(s, "|---|---|---:|---:|---:|---|");
    for (name, i, unit) in [
        ("F_d", &imp.force_n_s, "N·s"),
        ("M_d", &imp.torque_n_m_s, "N·m·s"),
    ] {
        let _ = writeln!(
            s,
            "| {name} | ({}, {}, {}) | {} | {} | {} | {unit} |",
            fmt_sig(i.b0.x, 4),
            fmt_sig(i.b0.y, 4),
            fmt_sig(i.b0.z, 4),
            fmt_sig(i.b0_norm, 4),
            fmt_sig(i.inertial_norm, 4),
            fmt_sig(i.of_norm, 4)
        );
    }
    s
}

/// Peaks of a vector signal as markdown table rows (`| name | x | y | z | norm |`, each
/// value with its time), preceded by the header.
pub fn render_peaks(rows: &[(&str, &str, &VectorPeaks)]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| quantity | peak x (at s) | peak y (at s) | peak z (at s) | peak norm (at s) | unit |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---|");
    for (name, unit, p) in rows {
        let cell = |pk: &crate::series::Peak| {
            format!("{} ({})", fmt_sig(pk.value, 4), fmt_trim(pk.t_s, 6))
        };
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {} | {} | {unit} |",
            cell(&p.components[0]),
            cell(&p.components[1]),
            cell(&p.components[2]),
            cell(&p.norm)
        );
    }
    s
}

/// Peaks of F_d and M_d as a markdown table.
pub fn render_load_peaks(p: &LoadPeaks) -> String {
    render_peaks(&[("F_d", "N", &p.force_n), ("M_d", "N·m", &p.torque_n_m)])
}
