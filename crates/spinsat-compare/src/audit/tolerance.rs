//! Audit metrics, their scales, tolerances and verdicts, and the tolerance sets of the
//! analytic models and the reference.

use std::fmt;

use serde::Serialize;

use super::Audit;

/// What a [`Tolerance`] bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum AuditMetric {
    /// max |P − P(0)|, N·s.
    MomentumDrift,
    /// max |H − H(0)|, N·m·s.
    AngularMomentumDrift,
    /// Largest energy rise max_t (E(t) − min_{s≤t} E(s)), J.
    EnergyRise,
    /// max |E − E(0)|, J.
    EnergyDrift,
    /// max ||q| − 1|, dimensionless.
    QuaternionNorm,
    /// max |e_spring(reported) − potential(recomputed)|, J.
    SpringEnergyMismatch,
}

impl AuditMetric {
    /// Short label for tables.
    pub fn label(self) -> &'static str {
        match self {
            AuditMetric::MomentumDrift => "linear momentum drift",
            AuditMetric::AngularMomentumDrift => "angular momentum drift",
            AuditMetric::EnergyRise => "largest energy rise",
            AuditMetric::EnergyDrift => "energy drift",
            AuditMetric::QuaternionNorm => "quaternion norm",
            AuditMetric::SpringEnergyMismatch => "e_spring consistency",
        }
    }

    /// The absolute figure as a formula.
    pub fn formula(self) -> &'static str {
        match self {
            AuditMetric::MomentumDrift => "max|P − P(0)|",
            AuditMetric::AngularMomentumDrift => "max|H − H(0)|",
            AuditMetric::EnergyRise => "max(E(t) − min_{s≤t} E(s))",
            AuditMetric::EnergyDrift => "max|E − E(0)|",
            AuditMetric::QuaternionNorm => "max||q| − 1|",
            AuditMetric::SpringEnergyMismatch => "max|e_spring − V(states)|",
        }
    }

    /// Unit of the absolute figure.
    pub fn unit(self) -> &'static str {
        match self {
            AuditMetric::MomentumDrift => "N·s",
            AuditMetric::AngularMomentumDrift => "N·m·s",
            AuditMetric::EnergyRise | AuditMetric::EnergyDrift => "J",
            AuditMetric::SpringEnergyMismatch => "J",
            AuditMetric::QuaternionNorm => "1",
        }
    }
}

/// The scale a tolerance is expressed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Scale {
    /// In the metric's own unit ([`AuditMetric::unit`]).
    Absolute,
    /// Relative to Σ_i m_i max_t |v_i|.
    RelativeToMomentumScale,
    /// Relative to |H(0)|.
    RelativeToH0,
    /// Relative to E(0).
    RelativeToE0,
}

impl Scale {
    /// The denominator as text.
    pub fn label(self) -> &'static str {
        match self {
            Scale::Absolute => "",
            Scale::RelativeToMomentumScale => " / Σ m max|v|",
            Scale::RelativeToH0 => " / |H(0)|",
            Scale::RelativeToE0 => " / E(0)",
        }
    }
}

/// A bound on one audit metric, in a stated scale.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Tolerance {
    /// What is bounded.
    pub metric: AuditMetric,
    /// The bound (≥ the measured value passes).
    pub value: f64,
    /// The scale of `value`.
    pub scale: Scale,
}

impl Tolerance {
    /// A bound on `metric` in `scale`.
    pub fn new(metric: AuditMetric, value: f64, scale: Scale) -> Tolerance {
        Tolerance {
            metric,
            value,
            scale,
        }
    }

    /// max |P − P(0)| / Σ m max|v| ≤ value.
    pub fn momentum(value: f64) -> Tolerance {
        Tolerance::new(
            AuditMetric::MomentumDrift,
            value,
            Scale::RelativeToMomentumScale,
        )
    }

    /// max |H − H(0)| / |H(0)| ≤ value.
    pub fn angular_momentum(value: f64) -> Tolerance {
        Tolerance::new(
            AuditMetric::AngularMomentumDrift,
            value,
            Scale::RelativeToH0,
        )
    }

    /// Largest energy rise / E(0) ≤ value.
    pub fn energy_rise(value: f64) -> Tolerance {
        Tolerance::new(AuditMetric::EnergyRise, value, Scale::RelativeToE0)
    }

    /// max |E − E(0)| / E(0) ≤ value (for zero damping).
    pub fn energy_drift(value: f64) -> Tolerance {
        Tolerance::new(AuditMetric::EnergyDrift, value, Scale::RelativeToE0)
    }

    /// max ||q| − 1| ≤ value.
    pub fn quaternion_norm(value: f64) -> Tolerance {
        Tolerance::new(AuditMetric::QuaternionNorm, value, Scale::Absolute)
    }

    /// max |e_spring − V(states)| / E(0) ≤ value.
    pub fn spring_energy_mismatch(value: f64) -> Tolerance {
        Tolerance::new(
            AuditMetric::SpringEnergyMismatch,
            value,
            Scale::RelativeToE0,
        )
    }

    /// Checks the audit: pass when the measured value is finite and ≤ the bound.
    pub fn check(&self, audit: &Audit) -> Verdict {
        let measured = audit.value(self.metric, self.scale);
        Verdict {
            metric: self.metric,
            scale: self.scale,
            measured,
            limit: self.value,
            pass: measured.is_finite() && measured <= self.value,
        }
    }
}

/// The outcome of a [`Tolerance::check`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Verdict {
    /// What was checked.
    pub metric: AuditMetric,
    /// In which scale.
    pub scale: Scale,
    /// The measured value in that scale.
    pub measured: f64,
    /// The bound.
    pub limit: f64,
    /// Whether it passes.
    pub pass: bool,
}

impl Verdict {
    /// The checked quantity as text, e.g. `max|H − H(0)| / |H(0)|`.
    pub fn quantity(&self) -> String {
        let unit = if self.scale == Scale::Absolute && self.metric.unit() != "1" {
            format!(" [{}]", self.metric.unit())
        } else {
            String::new()
        };
        format!("{}{}{}", self.metric.formula(), self.scale.label(), unit)
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} = {:.3e} (limit {:.1e}): {}",
            self.metric.label(),
            self.quantity(),
            self.measured,
            self.limit,
            if self.pass { "pass" } else { "FAIL" }
        )
    }
}

/// Tolerances of the analytic models (coupled, paper form, free flight):
/// |ΔP| ≤ 1e-11 of Σ m_i max|v_i|, |ΔH|/|H(0)| ≤ 1e-12, largest energy rise ≤ 1e-12·E(0),
/// ||q| − 1| ≤ 1e-12. About ten times the round-off the coupled models and free flight
/// reach at their default settings on the default fixture (largest ΔP 8e-13, ΔH 9e-14,
/// energy rise 7e-16): a relative error of 1e-6 in one Dormand–Prince weight already
/// breaks them 15× (ΔP 1.5e-10) and 80× (ΔH 7.9e-11).
pub fn analytic_tolerances() -> Vec<Tolerance> {
    vec![
        Tolerance::momentum(1e-11),
        Tolerance::angular_momentum(1e-12),
        Tolerance::energy_rise(1e-12),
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
