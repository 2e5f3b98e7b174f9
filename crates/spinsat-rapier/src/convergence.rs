//! Convergence of the rapier reference with the step size: plain runs at several steps on
//! one common output grid, their errors against a reference, the measured order, and the
//! errors of Richardson pairs.
//!
//! Reference: the two finest runs as the default settings combine a pair — the Richardson
//! extrapolation (the measured first order makes it second order); for model E aligned on
//! the stop events, and only when the two runs' events match (the same per IPS in the same
//! order, each moved by less than a quarter pulse), else the finest run. Every run and pair
//! is evaluated on the reference's rows (model E: a run's rows never cut its steps, see
//! `expand::run`). Errors are time-weighted (trapezoid) over the case:
//! NRMSE = RMS‖x − x_ref‖ / RMS‖x_ref‖, e_ω normalized by RMS‖ω0,ref − ω0,free-flight‖ as
//! the accuracy bars are. Model E's pointwise F_d, M_d errors include the stop pulses shifted
//! by the runs' tightening errors; the pulses are compared by onset, impulse and peak. (A row
//! at a tightening of the reference holds the value just after it, and is compared with each
//! run's value just after its own matching tightening.)

use std::time::Instant;

use nalgebra::Vector3;
use spinsat_scenario::{Case, ModelKind, Sample, Scenario, Trajectory};

use crate::model::{ExpandModel, UnfoldModel};
use crate::run::{Pulse, RunOutput};
use crate::settings::Deadline;
use crate::simulate::{end_of, free_flight_run, output_times};
use crate::{ReferenceError, ReferenceSettings, expand, richardson, unfold};

/// Errors of one trajectory against the reference.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Errors {
    /// RMS‖ω0 − ω0,ref‖ / RMS‖ω0,ref − ω0,ff‖ (the e_ω NRMSE).
    pub e_omega_nrmse: f64,
    /// RMS‖ω0 − ω0,ref‖, rad/s.
    pub omega_rms_rad_s: f64,
    /// NRMSE of F_d.
    pub fd_nrmse: f64,
    /// NRMSE of M_d.
    pub md_nrmse: f64,
    /// Model U: largest |α − α_ref| over rows and hinges, rad (0 for E).
    pub alpha_max_rad: f64,
    /// Model E: largest relative error of a pulse impulse (pulses matched per IPS in order).
    pub impulse_max_rel: f64,
    /// Model E: largest relative error of a pulse peak.
    pub peak_max_rel: f64,
    /// Model E: largest error of a tightening instant, s.
    pub tightening_max_s: f64,
}

/// One plain run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ConvergenceRow {
    /// Step, s (model E: the base step; stop pulses use dt/pulse_refinement).
    pub dt_s: f64,
    /// rapier steps taken.
    pub steps: u64,
    /// Wall time of the run, s.
    pub wall_s: f64,
    /// Errors against the reference (all zero for the reference run itself).
    pub errors: Errors,
    /// Measured order of the e_ω error against the previous (coarser) row:
    /// log(e_prev/e)/log(dt_prev/dt).
    pub order: Option<f64>,
}

/// One Richardson pair (coarse, fine).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RichardsonRow {
    /// Coarse step, s.
    pub coarse_dt_s: f64,
    /// Fine step, s.
    pub fine_dt_s: f64,
    /// Errors of the extrapolation against the reference.
    pub errors: Errors,
}

/// Result of [`convergence_study`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ConvergenceTable {
    /// Case name.
    pub case: String,
    /// Model of the case.
    pub model: ModelKind,
    /// What the errors are measured against.
    pub reference: String,
    /// One row per step, coarsest first.
    pub rows: Vec<ConvergenceRow>,
    /// Richardson pairs of consecutive steps that are not the reference itself.
    pub richardson: Vec<RichardsonRow>,
}

/// Convergence of `case` over the steps `dts` (at least two, any order), with the default
/// settings otherwise ([`ReferenceSettings::default`]: multibody joints, 1 substep; model E's
/// pulse steps dt/1000, the ratio of each Richardson pair that of its two steps).
pub fn convergence_study(
    scenario: &Scenario,
    case: &Case,
    dts: &[f64],
) -> Result<ConvergenceTable, ReferenceError> {
    convergence_study_with(scenario, case, dts, &ReferenceSettings::default(), &|_| {})
}

/// [`convergence_study`] with explicit settings (joints, substeps, pulse refinement; the
/// steps and the Richardson flags and ratio of `settings` are not used) and a progress
/// callback (fraction done).
pub fn convergence_study_with(
    scenario: &Scenario,
    case: &Case,
    dts: &[f64],
    settings: &ReferenceSettings,
    progress: &dyn Fn(f64),
) -> Result<ConvergenceTable, ReferenceError> {
    if dts.len() < 2 {
        return Err(ReferenceError::BadSettings {
            field: "dts",
            message: format!("need at least two step sizes, got {}", dts.len()),
        });
    }
    let mut dts = dts.to_vec();
    dts.sort_by(|a, b| b.total_cmp(a));
    for w in dts.windows(2) {
        if w[1] >= w[0] {
            return Err(ReferenceError::BadSettings {
                field: "dts",
                message: format!("step sizes must differ, got {} twice", w[0]),
            });
        }
    }
    let mut checked = settings.clone();
    for &dt in &dts {
        checked.dt_s = dt;
        checked.expand_dt_s = dt;
        checked.richardson = false;
        checked.expand_richardson = false;
        checked.validate().map_err(|e| match e {
            ReferenceError::BadSettings { message, .. } => ReferenceError::BadSettings {
                field: "dts",
                message,
            },
            other => other,
        })?;
    }
    // Work ∝ 1/dt.
    let work: Vec<f64> = dts.iter().map(|dt| 1.0 / dt).collect();
    let total: f64 = work.iter().sum();
    let mut done = 0.0;
    let finest = *dts.last().unwrap_or(&dts[0]);
    match case.model {
        ModelKind::Unfold => {
            let mut runs: Vec<(RunOutput, f64)> = Vec::new();
            let mut model = UnfoldModel::new(scenario, case);
            model.deadline = Deadline::start(&settings.budget);
            let outputs = output_times(case, &model.release_s, finest);
            for (i, &dt) in dts.iter().enumerate() {
                let t0 = Instant::now();
                let w = work[i] / total;
                let run = unfold::run(
                    &model,
                    settings.joints,
                    &outputs,
                    dt,
                    settings.substeps,
                    &|f| progress(done + w * f),
                )?;
                done += w;
                runs.push((run, t0.elapsed().as_secs_f64()));
            }
            let ff = free_flight_run(scenario, case, &outputs, finest, settings.substeps)?.samples;
            let n = runs.len();
            let ratio = dts[n - 2] / dts[n - 1];
            let reference =
                richardson::extrapolate(&runs[n - 1].0.samples, &runs[n - 2].0.samples, ratio)?;
            let plain: Vec<(Errors, u64, f64)> = runs
                .iter()
                .map(|(run, wall)| {
                    (
                        errors(&run.samples, &reference, &ff, &[], &[]),
                        run.steps,
                        *wall,
                    )
                })
                .collect();
            let rows = rows_from(&dts, &plain);
            let mut rich = Vec::new();
            for i in 0..n.saturating_sub(2) {
                let r = dts[i] / dts[i + 1];
                let ex = richardson::extrapolate(&runs[i + 1].0.samples, &runs[i].0.samples, r)?;
                rich.push(RichardsonRow {
                    coarse_dt_s: dts[i],
                    fine_dt_s: dts[i + 1],
                    errors: errors(&ex, &reference, &ff, &[], &[]),
                });
            }
            Ok(ConvergenceTable {
                case: case.name.clone(),
                model: case.model,
                reference: format!(
                    "Richardson extrapolation of the runs at {:e} s and {:e} s",
                    dts[n - 2],
                    dts[n - 1]
                ),
                rows,
                richardson: rich,
            })
        }
        ModelKind::Expand => {
            let mut model = ExpandModel::new(scenario, case);
            model.deadline = Deadline::start(&settings.budget);
            let refine = settings.expand_pulse_refinement;
            let end_s = end_of(case);
            let n = dts.len();
            let mut runs = Vec::with_capacity(n);
            let mut walls = Vec::with_capacity(n);
            for (i, &dt) in dts.iter().enumerate() {
                let t0 = Instant::now();
                let w = work[i] / total;
                let (run, _) =
                    expand::run(&model, dt, refine, end_s, &[], &|f| progress(done + w * f))?;
                done += w;
                walls.push(t0.elapsed().as_secs_f64());
                runs.push(run);
            }
            // Reference: the two finest runs as the default delivers them (aligned
            // extrapolation, or the finest run if their events do not match).
            let r = dts[n - 2] / dts[n - 1];
            let reference =
                expand::deliver(&model, case, &runs[n - 1], Some((&runs[n - 2], r)), None)?;
            let described = if reference.extrapolated {
                format!(
                    "Richardson extrapolation of the runs at {:e} s and {:e} s aligned on their stop events (pulses at dt/{refine})",
                    dts[n - 2],
                    dts[n - 1]
                )
            } else {
                format!("the finest run, {finest:e} s (pulses at dt/{refine})")
            };
            let grid: Vec<f64> = reference.samples.iter().map(|s| s.t_s).collect();
            let given = expand::GivenRows {
                times_s: &grid,
                events: &reference.events,
            };
            // The free flight only normalizes e_ω: 1e-5 s is plenty (and a single body).
            let ff = free_flight_run(scenario, case, &grid, finest.max(1e-5), 1)?.samples;
            let mut plain = Vec::with_capacity(n);
            for (i, run) in runs.iter().enumerate() {
                let t0 = Instant::now();
                let d = expand::deliver(&model, case, run, None, Some(given))?;
                let e = errors(
                    &d.samples,
                    &reference.samples,
                    &ff,
                    &d.pulses,
                    &reference.pulses,
                );
                plain.push((e, run.steps, walls[i] + t0.elapsed().as_secs_f64()));
            }
            let rows = rows_from(&dts, &plain);
            let mut rich = Vec::new();
            for i in 0..n.saturating_sub(2) {
                let r = dts[i] / dts[i + 1];
                let d =
                    expand::deliver(&model, case, &runs[i + 1], Some((&runs[i], r)), Some(given))?;
                rich.push(RichardsonRow {
                    coarse_dt_s: dts[i],
                    fine_dt_s: dts[i + 1],
                    errors: errors(
                        &d.samples,
                        &reference.samples,
                        &ff,
                        &d.pulses,
                        &reference.pulses,
                    ),
                });
            }
            Ok(ConvergenceTable {
                case: case.name.clone(),
                model: case.model,
                reference: described,
                rows,
                richardson: rich,
            })
        }
    }
}

/// Rows of the table from (errors, steps, wall time) per step, with the measured order.
fn rows_from(dts: &[f64], runs: &[(Errors, u64, f64)]) -> Vec<ConvergenceRow> {
    let mut rows: Vec<ConvergenceRow> = Vec::new();
    for (i, &(e, steps, wall_s)) in runs.iter().enumerate() {
        let order = rows.last().and_then(|prev| {
            let (a, b) = (prev.errors.e_omega_nrmse, e.e_omega_nrmse);
            (a > 0.0 && b > 0.0).then(|| (a / b).ln() / (dts[i - 1] / dts[i]).ln())
        });
        rows.push(ConvergenceRow {
            dt_s: dts[i],
            steps,
            wall_s,
            errors: e,
            order,
        });
    }
    rows
}

/// Time-weighted (trapezoid) mean of `f` over the rows.
pub(crate) fn time_mean(t: &[f64], f: &[f64]) -> f64 {
    if t.len() < 2 {
        return f.first().copied().unwrap_or(0.0);
    }
    let mut acc = 0.0;
    for i in 0..t.len() - 1 {
        acc += 0.5 * (f[i] + f[i + 1]) * (t[i + 1] - t[i]);
    }
    acc / (t[t.len() - 1] - t[0])
}

fn rms_of(t: &[f64], v: impl Iterator<Item = Vector3<f64>>) -> f64 {
    let sq: Vec<f64> = v.map(|x| x.norm_squared()).collect();
    time_mean(t, &sq).sqrt()
}

/// NRMSE over the intervals between rows whose both ends are kept.
pub(crate) fn nrmse_where(t: &[f64], keep: &[bool], a: &[Vector3<f64>], r: &[Vector3<f64>]) -> f64 {
    let mean = |f: &dyn Fn(usize) -> f64| {
        let (mut acc, mut span) = (0.0, 0.0);
        for i in 0..t.len().saturating_sub(1) {
            if keep[i] && keep[i + 1] {
                acc += 0.5 * (f(i) + f(i + 1)) * (t[i + 1] - t[i]);
                span += t[i + 1] - t[i];
            }
        }
        if span > 0.0 { acc / span } else { 0.0 }
    };
    let num = mean(&|i| (a[i] - r[i]).norm_squared()).sqrt();
    let den = mean(&|i| r[i].norm_squared()).sqrt();
    if den > 0.0 { num / den } else { num }
}

fn nrmse(t: &[f64], a: &[Vector3<f64>], r: &[Vector3<f64>]) -> f64 {
    let num = rms_of(t, a.iter().zip(r).map(|(a, r)| a - r));
    let den = rms_of(t, r.iter().copied());
    if den > 0.0 { num / den } else { num }
}

/// Errors of trajectory `x` against `reference` (same rows), e_ω normalized with the
/// free flight `free_flight` (same rows, or its base-grid rows are matched by time). Pulses
/// are not known from a trajectory: the pulse fields are 0.
pub fn trajectory_errors(
    x: &Trajectory,
    reference: &Trajectory,
    free_flight: &Trajectory,
) -> Result<Errors, ReferenceError> {
    let times = |t: &Trajectory| -> Vec<f64> { t.samples.iter().map(|s| s.t_s).collect() };
    let (tx, tr) = (times(x), times(reference));
    let same = tx.len() == tr.len()
        && tx
            .iter()
            .zip(&tr)
            .all(|(a, b)| (a - b).abs() <= 1e-12 * b.abs().max(1.0));
    if !same || tr.is_empty() {
        return Err(ReferenceError::BadSettings {
            field: "x",
            message: "the trajectories must have the same rows".into(),
        });
    }
    // Free flight on the reference's rows: rows matched by time, else linear interpolation
    // of ω0 (the free flight is smooth).
    let ff = &free_flight.samples;
    if ff.is_empty() {
        return Err(ReferenceError::BadSettings {
            field: "free_flight",
            message: "no rows".into(),
        });
    }
    let mut matched = Vec::with_capacity(tr.len());
    for s in &reference.samples {
        let i = ff.partition_point(|f| f.t_s < s.t_s).min(ff.len() - 1);
        let mut row = ff[i].clone();
        if i > 0 && (ff[i].t_s - s.t_s).abs() > 1e-12 {
            let (a, b) = (&ff[i - 1], &ff[i]);
            let w = ((s.t_s - a.t_s) / (b.t_s - a.t_s)).clamp(0.0, 1.0);
            row.bodies[0].w_rad_s = a.bodies[0].w_rad_s * (1.0 - w) + b.bodies[0].w_rad_s * w;
        }
        row.t_s = s.t_s;
        matched.push(row);
    }
    Ok(errors(&x.samples, &reference.samples, &matched, &[], &[]))
}

pub(crate) fn errors(
    x: &[Sample],
    reference: &[Sample],
    ff: &[Sample],
    pulses: &[Pulse],
    ref_pulses: &[Pulse],
) -> Errors {
    let t: Vec<f64> = reference.iter().map(|s| s.t_s).collect();
    let w = |s: &[Sample]| -> Vec<Vector3<f64>> { s.iter().map(|s| s.bodies[0].w_rad_s).collect() };
    let (wx, wr, wf) = (w(x), w(reference), w(ff));
    let e_omega_ref: Vec<Vector3<f64>> = wr.iter().zip(&wf).map(|(r, f)| r - f).collect();
    let omega_rms_rad_s = rms_of(&t, wx.iter().zip(&wr).map(|(a, b)| a - b));
    let denom = rms_of(&t, e_omega_ref.iter().copied());
    let fd = |s: &[Sample]| -> Vec<Vector3<f64>> { s.iter().map(|s| s.fd_n).collect() };
    let md = |s: &[Sample]| -> Vec<Vector3<f64>> { s.iter().map(|s| s.md_n_m).collect() };
    let alpha_max_rad = x
        .iter()
        .zip(reference)
        .flat_map(|(a, r)| {
            a.hinges
                .iter()
                .zip(&r.hinges)
                .map(|(a, r)| (a.alpha_rad - r.alpha_rad).abs())
        })
        .fold(0.0, f64::max);
    let mut impulse_max_rel: f64 = 0.0;
    let mut peak_max_rel: f64 = 0.0;
    let mut tightening_max_s: f64 = 0.0;
    let n_ips = reference.first().map_or(0, |s| s.bodies.len() - 1);
    for k in 1..=n_ips {
        let a = pulses.iter().filter(|p| p.ips == k);
        let b = ref_pulses.iter().filter(|p| p.ips == k);
        for (p, q) in a.zip(b) {
            impulse_max_rel =
                impulse_max_rel.max(((p.impulse_n_s - q.impulse_n_s) / q.impulse_n_s).abs());
            peak_max_rel = peak_max_rel.max(((p.peak_n - q.peak_n) / q.peak_n).abs());
            tightening_max_s = tightening_max_s.max((p.t_start_s - q.t_start_s).abs());
        }
        let (na, nb) = (
            pulses.iter().filter(|p| p.ips == k).count(),
            ref_pulses.iter().filter(|p| p.ips == k).count(),
        );
        if na != nb {
            impulse_max_rel = f64::INFINITY;
        }
    }
    Errors {
        e_omega_nrmse: if denom > 0.0 {
            omega_rms_rad_s / denom
        } else {
            omega_rms_rad_s
        },
        omega_rms_rad_s,
        fd_nrmse: nrmse(&t, &fd(x), &fd(reference)),
        md_nrmse: nrmse(&t, &md(x), &md(reference)),
        alpha_max_rad,
        impulse_max_rel,
        peak_max_rel,
        tightening_max_s,
    }
}
