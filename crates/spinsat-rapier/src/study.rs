//! The reference's own error: a reference computed with some settings (the defaults)
//! measured against one computed with finer settings, row by row on the first one's rows.
//!
//! The finer reference is evaluated on the rows of the one under test (for model E in its
//! own regimes: its own extrapolated events; a row at a tightening, which holds the value
//! just after it, at the finer reference's matching tightening), so the pointwise errors of
//! F_d, M_d include the stop pulses shifted by the difference of their tightening instants
//! — hence the errors outside the pulse windows beside them, and the pulses compared by
//! onset, impulse and peak.

use nalgebra::Vector3;
use spinsat_scenario::{Case, ModelKind, Sample, Scenario};

use crate::convergence::{errors, nrmse_where};
use crate::run::Pulse;
use crate::simulate::{check_case, free_flight_run, simulate_on};
use crate::{ReferenceError, ReferenceSettings};

/// The error of a reference against a finer one ([`reference_accuracy`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReferenceAccuracy {
    /// Case name.
    pub case: String,
    /// Model of the case.
    pub model: ModelKind,
    /// The reference under test, in words.
    pub measured: String,
    /// The finer reference it is measured against, in words.
    pub against: String,
    /// RMS‖ω0 − ω0,finer‖ / RMS‖ω0,finer − ω0,free flight‖ (the e_ω NRMSE).
    pub e_omega_nrmse: f64,
    /// NRMSE of F_d over every row.
    pub fd_nrmse: f64,
    /// NRMSE of M_d over every row.
    pub md_nrmse: f64,
    /// NRMSE of F_d over the rows outside the stop pulse windows (every row for model U).
    pub fd_nrmse_outside_pulses: f64,
    /// NRMSE of M_d over the rows outside the stop pulse windows.
    pub md_nrmse_outside_pulses: f64,
    /// Model U: largest |α − α_finer|, rad (0 for model E).
    pub alpha_max_rad: f64,
    /// Model E: largest |t_onset − t_onset,finer| over the pulses (matched per IPS in
    /// order), s.
    pub onset_max_s: f64,
    /// Model E: largest relative error of a pulse impulse (∞ if the pulse counts differ).
    pub impulse_max_rel: f64,
    /// Model E: largest relative error of a pulse peak.
    pub peak_max_rel: f64,
    /// Model E: stop pulses of the reference under test.
    pub pulses: usize,
    /// Model E: stop pulses of the finer reference.
    pub pulses_finer: usize,
    /// rapier steps of the reference under test.
    pub steps: u64,
    /// rapier steps of the finer reference.
    pub steps_finer: u64,
}

/// The finer settings [`reference_accuracy`] measures the defaults against: every step
/// 10/3 times smaller — the Richardson pairs 3e-5 s / 3e-6 s, whose extrapolation error
/// (second order, ∝ h_coarse·h_fine) is about a tenth of the defaults'.
pub fn finer_settings() -> ReferenceSettings {
    ReferenceSettings {
        dt_s: 3e-6,
        expand_dt_s: 3e-6,
        ..ReferenceSettings::default()
    }
}

/// The default reference's own error on `case`, measured against [`finer_settings`].
pub fn reference_accuracy(
    scenario: &Scenario,
    case: &Case,
) -> Result<ReferenceAccuracy, ReferenceError> {
    reference_accuracy_with(
        scenario,
        case,
        &ReferenceSettings::default(),
        &finer_settings(),
        &|_| {},
    )
}

/// [`reference_accuracy`] of the reference computed with `settings` against the one
/// computed with `finer`, with a progress callback (fraction done).
pub fn reference_accuracy_with(
    scenario: &Scenario,
    case: &Case,
    settings: &ReferenceSettings,
    finer: &ReferenceSettings,
    progress: &dyn Fn(f64),
) -> Result<ReferenceAccuracy, ReferenceError> {
    settings.validate()?;
    finer.validate()?;
    check_case(scenario, case)?;
    let step = |s: &ReferenceSettings| match case.model {
        ModelKind::Unfold => s.dt_s,
        ModelKind::Expand => s.expand_dt_s,
    };
    // Work ∝ 1/dt.
    let w = (1.0 / step(settings)) / (1.0 / step(settings) + 1.0 / step(finer));
    let tested = simulate_on(scenario, case, settings, None, &|f| progress(w * f))?;
    let rows = tested.trajectory.times_s();
    let reference = simulate_on(scenario, case, finer, Some((&rows, &tested.events)), &|f| {
        progress(w + (1.0 - w) * f)
    })?;
    // The free flight only normalizes e_ω: 1e-5 s is plenty (a single rigid body).
    let ff = free_flight_run(scenario, case, &rows, 1e-5, settings.substeps)?.samples;
    let (x, r) = (&tested.trajectory.samples, &reference.trajectory.samples);
    let e = errors(x, r, &ff, &tested.pulses, &reference.pulses);
    // Rows outside the pulses of either, with two event steps of margin.
    let margin = 2.0 * case.event_step_s.unwrap_or(case.output_step_s);
    let windows: Vec<(f64, f64)> = tested
        .pulses
        .iter()
        .chain(&reference.pulses)
        .map(|p: &Pulse| (p.t_start_s - margin, p.t_end_s + margin))
        .collect();
    let outside: Vec<bool> = rows
        .iter()
        .map(|&t| !windows.iter().any(|&(a, b)| t >= a && t <= b))
        .collect();
    let col = |s: &[Sample], f: fn(&Sample) -> Vector3<f64>| s.iter().map(f).collect::<Vec<_>>();
    let fd = |s: &Sample| s.fd_n;
    let md = |s: &Sample| s.md_n_m;
    Ok(ReferenceAccuracy {
        case: case.name.clone(),
        model: case.model,
        measured: describe(case.model, settings, tested.extrapolated),
        against: describe(case.model, finer, reference.extrapolated),
        e_omega_nrmse: e.e_omega_nrmse,
        fd_nrmse: e.fd_nrmse,
        md_nrmse: e.md_nrmse,
        fd_nrmse_outside_pulses: nrmse_where(&rows, &outside, &col(x, fd), &col(r, fd)),
        md_nrmse_outside_pulses: nrmse_where(&rows, &outside, &col(x, md), &col(r, md)),
        alpha_max_rad: e.alpha_max_rad,
        onset_max_s: e.tightening_max_s,
        impulse_max_rel: e.impulse_max_rel,
        peak_max_rel: e.peak_max_rel,
        pulses: tested.pulses.len(),
        pulses_finer: reference.pulses.len(),
        steps: tested.steps,
        steps_finer: reference.steps,
    })
}

/// The settings of a reference of `model`, in words.
fn describe(model: ModelKind, s: &ReferenceSettings, extrapolated: bool) -> String {
    let r = s.richardson_ratio as f64;
    match model {
        ModelKind::Unfold if extrapolated => format!(
            "Richardson pair {:.3e} s / {:.3e} s ({:?} joints, {} substep(s))",
            s.dt_s * r,
            s.dt_s,
            s.joints,
            s.substeps
        ),
        ModelKind::Unfold => format!("one run at {:.3e} s ({:?} joints)", s.dt_s, s.joints),
        ModelKind::Expand if extrapolated => format!(
            "Richardson pair {:.3e} s / {:.3e} s aligned on its stop events, pulses at dt/{}",
            s.expand_dt_s * r,
            s.expand_dt_s,
            s.expand_pulse_refinement
        ),
        ModelKind::Expand => format!(
            "one run at {:.3e} s, pulses at dt/{}",
            s.expand_dt_s, s.expand_pulse_refinement
        ),
    }
}
