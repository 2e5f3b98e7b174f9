//! The conservation-audit table of a case.

use std::fmt::Write;

use spinsat_compare::{
    AuditMetric, Scale, Tolerance, analytic_tolerances, fmt_sig, reference_tolerances,
};
use spinsat_scenario::ModelKind;

use crate::analysis::{CaseData, Role};
use crate::markdown::{fmt_drift, tolerance_text};

pub(crate) fn tolerances_for(role: Role) -> Vec<Tolerance> {
    match role {
        Role::Reference => reference_tolerances(),
        _ => analytic_tolerances(),
    }
}

pub(crate) const AUDIT_COLUMNS: [AuditMetric; 4] = [
    AuditMetric::MomentumDrift,
    AuditMetric::AngularMomentumDrift,
    AuditMetric::EnergyRise,
    AuditMetric::QuaternionNorm,
];

pub(crate) fn audit_section(o: &mut String, d: &CaseData<'_>) -> Vec<(Role, bool)> {
    let _ = writeln!(
        o,
        "Against the tolerances of section 2 — analytic models: {}; reference: {}. ✓ within, ✗ outside.\n",
        tolerance_text(&analytic_tolerances()),
        tolerance_text(&reference_tolerances())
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
