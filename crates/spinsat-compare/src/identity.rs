//! Does a trajectory belong to a case? Before anything is judged, a file must cover the
//! case's horizon, carry the columns of the case's model, have the scenario's number of
//! IPS and release them at the case's instants. [`check_identity`] runs every check the
//! file's columns allow and lists the ones they do not; [`infer_case`] finds the one case
//! of a fixture a set of files belongs to, or says why it cannot.
//!
//! # The checks
//! * **Coverage**: the first row at t ≤ one output step, the last at t ≥ end − one output
//!   step (the case's `output_step_s`).
//! * **Model columns**: hinge columns (`alpha<k>`) only in a model-U case, and then one
//!   pair per IPS; IPS states for none or all of the scenario's IPS.
//! * **Hinge constraint** (model U, IPS states present): every IPS CoM on its hinge,
//!   r_k = r0 + R0 (P_k + Rx(α_k) c_k) with α_k read from δq_k, within [`HINGE_TOL_M`].
//! * **Release instants** (IPS states or hinge columns present): IPS k stays in its stowed
//!   pose (within [`STOWED_TOL`]) at every row before t_k = k·te, and leaves it (by more
//!   than [`DEPARTED_TOL`]) at a row in (t_k, t_k + w], w = max(10 ms, two row spacings).
//!   The stowed pose is model U's α = α0, or model E's CoM at stowed_radius·e_k with the
//!   satellite's attitude. A released IPS starts with zero relative velocity, so it departs
//!   like ½at²: 1e-5 is passed within a millisecond in every case of the default fixture
//!   (hinge: ≈ 0.3 ms at α̈ ≈ 300 rad/s²; sphere: ≈ 0.5 ms at ≈ 80 m/s²).

use nalgebra::{UnitQuaternion, Vector3};
use spinsat_scenario::{Case, Columns, ModelKind, Sample, Scenario, Trajectory};

use crate::error::CompareError;
use crate::kinematics::{attitude_error_rad, hinge_angle_rad, relative, unit};
use crate::resample::validate;

/// A locked IPS is within this of its stowed pose (m for positions, rad for angles). The
/// models place a locked IPS exactly; a Richardson-extrapolated reference misses by the
/// square of its error (≈ 1e-8 at the coarsest useful steps).
pub const STOWED_TOL: f64 = 1e-6;
/// A released IPS has left its stowed pose when it is farther than this (m or rad).
pub const DEPARTED_TOL: f64 = 1e-5;
/// A model-U pack's CoM is within this of the point its hinge angle gives, m: the identity
/// check of a model-U file, not an accuracy bar (an extrapolated reference misses by the
/// square of its error, ≈ 1e-7 m at 1e-3/1e-4 s steps; a free IPS by centimetres).
pub const HINGE_TOL_M: f64 = 1e-4;

/// A trajectory to judge, with the name it goes by in messages (a file path, `model`,
/// `reference`) and the column groups it holds.
#[derive(Clone, Copy, Debug)]
pub struct Subject<'a> {
    /// How the trajectory is named in messages.
    pub name: &'a str,
    /// The trajectory.
    pub traj: &'a Trajectory,
    /// What it holds (a file may hold only part of the format).
    pub columns: Columns,
}

impl<'a> Subject<'a> {
    /// An in-memory trajectory: every column group its samples carry.
    pub fn new(name: &'a str, traj: &'a Trajectory) -> Subject<'a> {
        Subject {
            name,
            traj,
            columns: Columns::of(traj),
        }
    }

    /// A trajectory read from a file that held `columns`.
    pub fn with_columns(name: &'a str, traj: &'a Trajectory, columns: Columns) -> Subject<'a> {
        Subject {
            name,
            traj,
            columns,
        }
    }

    /// Whether the states of every IPS are present.
    pub fn has_ips_states(&self) -> bool {
        self.columns.ips_states > 0
    }
}

/// The outcome of [`check_identity`]: the checks made, and the ones the file's columns did
/// not allow, with the reason.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Identity {
    /// Checks that passed.
    pub checked: Vec<&'static str>,
    /// Checks that could not be made, with why.
    pub not_checked: Vec<(&'static str, String)>,
}

fn not_of(s: &Subject<'_>, case: &Case, reason: String) -> CompareError {
    CompareError::NotOfCase {
        what: s.name.to_string(),
        case: case.name.clone(),
        reason,
    }
}

/// Check that `subject` belongs to `case` of `scenario` (see the module docs). An
/// [`CompareError::NotOfCase`] names the first check that fails and why.
pub fn check_identity(
    scenario: &Scenario,
    case: &Case,
    subject: &Subject<'_>,
) -> Result<Identity, CompareError> {
    validate(subject.traj, subject.name)?;
    let mut id = Identity::default();
    let samples = &subject.traj.samples;
    let (t0, t1) = (samples[0].t_s, samples[samples.len() - 1].t_s);
    let step = case.output_step_s;
    if t0 > step + 1e-12 || t1 < case.end_s - step - 1e-12 {
        return Err(not_of(
            subject,
            case,
            format!(
                "it spans [{}, {}] s, the case [0, {}] s (allowed: one output step, {} s, at either end)",
                crate::fmt_trim(t0, 9),
                crate::fmt_trim(t1, 9),
                crate::fmt_trim(case.end_s, 9),
                crate::fmt_trim(step, 6)
            ),
        ));
    }
    id.checked.push("coverage");

    let n = scenario.ips.count;
    let cols = subject.columns;
    match (case.model, cols.hinges) {
        (ModelKind::Expand, h) if h > 0 => {
            return Err(not_of(
                subject,
                case,
                format!(
                    "it has hinge columns (alpha1 … alpha{h}), as model U writes, but the case runs model E"
                ),
            ));
        }
        (ModelKind::Unfold, h) if h > 0 && h != n => {
            return Err(not_of(
                subject,
                case,
                format!("it has hinge columns for {h} IPS, the scenario has {n}"),
            ));
        }
        _ => {}
    }
    if cols.ips_states > 0 && cols.ips_states != n {
        return Err(not_of(
            subject,
            case,
            format!(
                "it has the states of {} IPS, the scenario has {n}",
                cols.ips_states
            ),
        ));
    }
    id.checked.push("model columns");

    if cols.ips_states == 0 && cols.hinges == 0 {
        let why = "the file holds neither IPS states nor hinge columns".to_string();
        id.not_checked.push(("release instants", why));
        return Ok(id);
    }
    if case.model == ModelKind::Unfold && cols.ips_states > 0 {
        hinge_constraint(scenario, case, subject)?;
        id.checked.push("hinge constraint");
    }
    release_instants(scenario, case, subject)?;
    id.checked.push("release instants");
    Ok(id)
}

/// Every IPS CoM on its hinge line at the lever the hinge angle gives.
fn hinge_constraint(
    scenario: &Scenario,
    case: &Case,
    subject: &Subject<'_>,
) -> Result<(), CompareError> {
    for s in &subject.traj.samples {
        for k in 0..scenario.ips.count {
            let (q0, qk) = attitudes(subject, s, k)?;
            let alpha = hinge_angle_rad(&relative(&q0, &qk));
            let rho = scenario.unfold_pack_com_m(k, alpha);
            let expected = s.bodies[0].r_m + q0 * rho;
            let gap = (s.bodies[k + 1].r_m - expected).norm();
            if gap.is_nan() || gap > HINGE_TOL_M {
                return Err(not_of(
                    subject,
                    case,
                    format!(
                        "at t = {} s the CoM of ips{} is {gap:.3e} m off the point its hinge angle α = {alpha:.6} rad gives: the IPS is not on a model-U hinge",
                        s.t_s,
                        k + 1
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn attitudes(
    subject: &Subject<'_>,
    s: &Sample,
    k: usize,
) -> Result<(UnitQuaternion<f64>, UnitQuaternion<f64>), CompareError> {
    let degenerate = |b: usize| CompareError::DegenerateQuaternion {
        what: subject.name.to_string(),
        body: spinsat_scenario::body_name(b),
        t_s: s.t_s,
    };
    let q0 = unit(&s.bodies[0].q).ok_or_else(|| degenerate(0))?;
    let qk = unit(&s.bodies[k + 1].q).ok_or_else(|| degenerate(k + 1))?;
    Ok((q0, qk))
}

/// Distance of IPS `k` from its stowed pose in `s`: model U the angle from α0 (and the
/// attitude gap to Rx(α0) when states are present), model E the CoM offset from its
/// stowed point plus the attitude gap to the satellite's.
fn stowed_gap(
    scenario: &Scenario,
    case: &Case,
    subject: &Subject<'_>,
    s: &Sample,
    k: usize,
) -> Result<f64, CompareError> {
    if subject.has_ips_states() {
        let (q0, qk) = attitudes(subject, s, k)?;
        let dq = relative(&q0, &qk);
        let rho: Vector3<f64> = q0.inverse() * (s.bodies[k + 1].r_m - s.bodies[0].r_m);
        Ok(match case.model {
            ModelKind::Unfold => {
                let a0 = Scenario::unfold_relative_attitude(scenario.unfold.stowed_angle_rad);
                let stowed = scenario.unfold_pack_com_m(k, scenario.unfold.stowed_angle_rad);
                attitude_error_rad(&dq, &a0).max((rho - stowed).norm())
            }
            ModelKind::Expand => {
                let d = (rho - scenario.expand_stowed_com_m(k)).norm();
                d.max(attitude_error_rad(&dq, &UnitQuaternion::identity()))
            }
        })
    } else {
        Ok((s.hinges[k].alpha_rad - scenario.unfold.stowed_angle_rad).abs())
    }
}

fn release_instants(
    scenario: &Scenario,
    case: &Case,
    subject: &Subject<'_>,
) -> Result<(), CompareError> {
    let samples = &subject.traj.samples;
    let releases = case.release_times_s(scenario.ips.count);
    let t_last = samples[samples.len() - 1].t_s;
    for (k, &tk) in releases.iter().enumerate() {
        // A stuck IPS (never released, tk = +∞) must be stowed in every row.
        let eps = if tk.is_finite() {
            1e-9 * tk.abs().max(1.0)
        } else {
            0.0
        };
        for s in samples.iter().filter(|s| s.t_s < tk - eps) {
            let gap = stowed_gap(scenario, case, subject, s, k)?;
            if gap > STOWED_TOL {
                return Err(not_of(
                    subject,
                    case,
                    format!(
                        "ips{} has left its stowed pose by {gap:.3e} at t = {} s, before its release at {} s in this case",
                        k + 1,
                        crate::fmt_trim(s.t_s, 9),
                        crate::fmt_trim(tk, 9)
                    ),
                ));
            }
        }
        let after: Vec<&Sample> = samples.iter().filter(|s| s.t_s > tk + eps).collect();
        let Some(first) = after.first() else {
            continue;
        };
        let spacing = after.get(1).map_or(0.0, |b| b.t_s - first.t_s);
        let w = 0.01f64.max(2.0 * (first.t_s - tk).max(spacing));
        if tk + w > t_last {
            // Released too close to the end to see it leave.
            continue;
        }
        let mut departed = None;
        for s in &after {
            if stowed_gap(scenario, case, subject, s, k)? > DEPARTED_TOL {
                departed = Some(s.t_s);
                break;
            }
        }
        match departed {
            Some(t) if t <= tk + w => {}
            Some(t) => {
                return Err(not_of(
                    subject,
                    case,
                    format!(
                        "ips{} leaves its stowed pose at t = {} s; the case releases it at {} s (expected within {} s after)",
                        k + 1,
                        crate::fmt_trim(t, 9),
                        crate::fmt_trim(tk, 9),
                        crate::fmt_trim(w, 6)
                    ),
                ));
            }
            None => {
                return Err(not_of(
                    subject,
                    case,
                    format!(
                        "ips{} never leaves its stowed pose; the case releases it at {} s",
                        k + 1,
                        crate::fmt_trim(tk, 9)
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The one case or flight of `scenario` every subject belongs to ([`check_identity`] on
/// each), or [`CompareError::CaseUnknown`] naming the candidates and why each was ruled out
/// or why several remain.
pub fn infer_case<'s>(
    scenario: &'s Scenario,
    subjects: &[Subject<'_>],
) -> Result<&'s Case, CompareError> {
    let mut fits = Vec::new();
    let mut reasons = Vec::new();
    let mut unchecked = Vec::new();
    'cases: for case in scenario.cases.iter().chain(&scenario.flights) {
        for s in subjects {
            match check_identity(scenario, case, s) {
                Ok(id) => {
                    for (what, why) in id.not_checked {
                        unchecked.push(format!("{what} of {}: {why}", s.name));
                    }
                }
                Err(CompareError::NotOfCase { what, reason, .. }) => {
                    reasons.push(format!("`{}`: {what}: {reason}", case.name));
                    continue 'cases;
                }
                Err(e) => return Err(e),
            }
        }
        fits.push(case);
    }
    match fits.as_slice() {
        [one] => Ok(one),
        [] => Err(CompareError::CaseUnknown {
            source_name: scenario.source.clone(),
            detail: format!("no case fits — {}", reasons.join("; ")),
        }),
        many => {
            unchecked.sort();
            unchecked.dedup();
            Err(CompareError::CaseUnknown {
                source_name: scenario.source.clone(),
                detail: format!(
                    "{} all fit{}",
                    many.iter()
                        .map(|c| format!("`{}`", c.name))
                        .collect::<Vec<_>>()
                        .join(", "),
                    if unchecked.is_empty() {
                        String::new()
                    } else {
                        format!(" (not checked: {})", unchecked.join("; "))
                    }
                ),
            })
        }
    }
}
