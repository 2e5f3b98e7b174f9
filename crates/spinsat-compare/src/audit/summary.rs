//! The machine-stable summary of an audit, for snapshots.

use serde::Serialize;

/// Figures below this are reported as the decade `<1e-12`: they are round-off, and
/// round-off differs between machines.
pub const DECADE_FLOOR: f64 = 1e-12;

/// A dimensionless figure for snapshots: `value` with 3 significant figures, and
/// `decade`: `"0"`, `"<1e-12"` (below [`DECADE_FLOOR`]), `"1e-7"` for [1e-7, 1e-6), or
/// `"inf"`/`"NaN"`. Snapshot `decade`; blank `value` out if it is round-off.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Figure {
    /// `{:.2e}` of the figure.
    pub value: String,
    /// Its decade.
    pub decade: String,
}

impl Figure {
    /// The figure of `x`.
    pub fn of(x: f64) -> Figure {
        let decade = if x.is_nan() {
            "NaN".into()
        } else if x.is_infinite() {
            "inf".into()
        } else if x == 0.0 {
            "0".into()
        } else if x.abs() < DECADE_FLOOR {
            format!("<{DECADE_FLOOR:e}")
        } else {
            let s = format!("{:e}", x.abs());
            let exp = s.split('e').nth(1).unwrap_or("0");
            format!("1e{exp}")
        };
        Figure {
            value: format!("{x:.2e}"),
            decade,
        }
    }
}

/// Serializable summary of an [`Audit`] (for insta snapshots and reports).
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct AuditSummary {
    /// `unfold` or `expand`.
    pub model: String,
    /// Case name.
    pub case: String,
    /// Number of samples.
    pub samples: usize,
    /// Last time, s.
    pub t_end_s: String,
    /// E(0), J.
    pub e0_j: String,
    /// |H(0)|, N·m·s.
    pub h0_n_m_s: String,
    /// Σ m_i max|v_i|, N·s.
    pub momentum_scale_n_s: String,
    /// max |P − P(0)| / momentum scale.
    pub momentum_drift_rel: Figure,
    /// max |H − H(0)| / |H(0)|.
    pub angular_momentum_drift_rel: Figure,
    /// Largest energy rise / E(0).
    pub energy_rise_rel: Figure,
    /// max |E − E(0)| / E(0).
    pub energy_drift_rel: Figure,
    /// max ||q| − 1|.
    pub quaternion_norm_error: Figure,
    /// max |e_spring − recomputed| / E(0).
    pub spring_energy_mismatch_rel: Figure,
}
