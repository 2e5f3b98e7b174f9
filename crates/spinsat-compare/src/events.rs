//! Events recomputed from the body states: the stop ties of model E (stretch, tension,
//! tightening pulses), the hinge angles of model U, the deployment duration, and the
//! instants at which the loads jump.

use serde::Serialize;
use spinsat_scenario::{Case, ModelKind, Scenario, Trajectory};

use crate::error::CompareError;
use crate::kinematics::{hinge_angle_rad, relative, tie_stretch, unit};
use crate::resample::validate;
use crate::series::Series;

/// Two instants closer than this (s) are the same event: a detected event is snapped to a
/// row this close, and a break this close to a row marks that row. Event locators are far
/// more precise than this; the finest output step (1e-5 s) is far coarser.
pub const EVENT_SNAP_S: f64 = 1e-9;

/// A pulse of a tie that stays taut is measured over this many stop time constants
/// √(m_k/k_stop) after its onset (see [`Pulse::t_stop_s`]).
pub const PULSE_DECAY_TIMES: f64 = 10.0;

fn check_bodies(scenario: &Scenario, traj: &Trajectory, what: &str) -> Result<(), CompareError> {
    validate(traj, what)?;
    let found = traj.samples[0].bodies.len();
    let expected = scenario.ips.count + 1;
    if found != expected {
        return Err(CompareError::BodyCount {
            what: what.into(),
            expected,
            found,
            detail: format!(
                "the satellite and the scenario's {} IPS",
                scenario.ips.count
            ),
        });
    }
    Ok(())
}

fn need_model(case: &Case, model: ModelKind, what: &str) -> Result<(), CompareError> {
    if case.model != model {
        return Err(CompareError::WrongModel {
            what: what.into(),
            case: case.name.clone(),
            found: case.model.as_str(),
            expected: model.as_str(),
        });
    }
    Ok(())
}

/// One tightening of a stop tie (model E): from the instant the tie becomes taut to the
/// instant it slackens (or the end of the trajectory).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Pulse {
    /// IPS number, 1-based.
    pub ips: usize,
    /// Number of this tightening of this IPS, 1-based.
    pub index: usize,
    /// Onset: where δ crosses 0 upward (or the tension rises through 0 while δ > 0),
    /// interpolated linearly between rows and snapped to a row within [`EVENT_SNAP_S`], s.
    pub t_onset_s: f64,
    /// Slackening (the tension falls to 0, or δ returns to 0), interpolated the same way;
    /// `None` when the tie is still taut at the end of the trajectory.
    pub t_end_s: Option<f64>,
    /// End of the pulse as measured: the slackening, or for a tie that stays taut
    /// [`PULSE_DECAY_TIMES`] stop time constants √(m_k/k_stop) after the onset (the tension
    /// transient has then decayed to e⁻¹⁰·11 ≈ 5e-4 of its jump; the steady tension after
    /// it is not the pulse), or the end of the trajectory if that comes first, s.
    pub t_stop_s: f64,
    /// Whether the onset is a δ crossing, where the tension jumps to c_stop·δ̇.
    pub jump: bool,
    /// δ̇ at the onset, m/s.
    pub onset_rate_m_s: f64,
    /// Peak tension, N.
    pub peak_n: f64,
    /// Time of the peak, s.
    pub t_peak_s: f64,
    /// ∫T dt from the onset to `t_stop_s`, N·s.
    pub impulse_n_s: f64,
    /// Largest ‖F_d‖ the trajectory reports during the pulse (all connections together), N.
    pub reported_fd_peak_n: f64,
}

/// The stop tie of one IPS recomputed from the body states (model E).
#[derive(Clone, Debug, PartialEq)]
pub struct TieHistory {
    /// IPS number, 1-based.
    pub ips: usize,
    /// δ = |r_k − (r0 + R0 a_k)| − L_max at the rows, m.
    pub stretch_m: Series<f64>,
    /// δ̇ at the rows, m/s.
    pub stretch_rate_m_s: Series<f64>,
    /// Tension T = k_stop δ + c_stop δ̇ while taut, 0 otherwise, with the onsets and
    /// slackenings inserted as samples and each onset marked as a jump, N.
    pub tension_n: Series<f64>,
    /// The tightenings in time order.
    pub pulses: Vec<Pulse>,
    /// Whether the tie is taut at the last row.
    pub taut_at_end: bool,
}

struct Run {
    t_on: f64,
    jump: bool,
    rate: f64,
    t_off: Option<f64>,
}

fn lerp(a: f64, b: f64, s: f64) -> f64 {
    a + (b - a) * s
}

/// The stop tie of every IPS, recomputed from the body states with the scenario's stop
/// law (see [`TieHistory`]). A tie is taut at a row when δ > 0 and k_stop δ + c_stop δ̇ > 0.
pub fn tie_histories(
    scenario: &Scenario,
    case: &Case,
    traj: &Trajectory,
) -> Result<Vec<TieHistory>, CompareError> {
    need_model(case, ModelKind::Expand, "the stop-tie analysis")?;
    check_bodies(scenario, traj, "trajectory")?;
    let (ks, cs) = (
        scenario.expand.stop_stiffness_n_per_m,
        scenario.expand.stop_damping_n_s_per_m,
    );
    let t = traj.times_s();
    let n = t.len();
    let mut out = Vec::with_capacity(scenario.ips.count);
    for k in 0..scenario.ips.count {
        let mut d = Vec::with_capacity(n);
        let mut r = Vec::with_capacity(n);
        for s in &traj.samples {
            let (delta, rate) = tie_stretch(scenario, k, &s.bodies[0], &s.bodies[k + 1])
                .ok_or_else(|| CompareError::DegenerateQuaternion {
                    what: "trajectory".into(),
                    body: "sat".into(),
                    t_s: s.t_s,
                })?;
            d.push(delta);
            r.push(rate);
        }
        let f: Vec<f64> = d.iter().zip(&r).map(|(x, v)| ks * x + cs * v).collect();
        let taut: Vec<bool> = d
            .iter()
            .zip(&f)
            .map(|(x, y)| *x > 0.0 && *y > 0.0)
            .collect();
        let mut tens: Vec<f64> = (0..n).map(|i| if taut[i] { f[i] } else { 0.0 }).collect();
        let mut jump = vec![false; n];
        let mut extra: Vec<(f64, f64, bool)> = Vec::new();
        let mut runs: Vec<Run> = Vec::new();
        let law = |i: usize| (ks * d[i].max(0.0) + cs * r[i]).max(0.0);
        let mut i = 0;
        while i < n {
            if !taut[i] {
                i += 1;
                continue;
            }
            let start = i;
            let mut end = i;
            while end + 1 < n && taut[end + 1] {
                end += 1;
            }
            let (t_on, on_jump, rate) = if start == 0 {
                (t[0], false, r[0])
            } else {
                let p = start - 1;
                let by_stretch = d[p] <= 0.0;
                let s = if by_stretch {
                    d[p] / (d[p] - d[start])
                } else {
                    f[p] / (f[p] - f[start])
                };
                let ts = lerp(t[p], t[start], s);
                let rate = lerp(r[p], r[start], s);
                if t[start] - ts <= EVENT_SNAP_S {
                    if by_stretch {
                        tens[start] = law(start);
                        jump[start] = true;
                    }
                    (t[start], by_stretch, r[start])
                } else if ts - t[p] <= EVENT_SNAP_S {
                    if by_stretch {
                        tens[p] = law(p);
                        jump[p] = true;
                    }
                    (t[p], by_stretch, r[p])
                } else {
                    let value = if by_stretch {
                        (cs * rate).max(0.0)
                    } else {
                        0.0
                    };
                    extra.push((ts, value, by_stretch));
                    (ts, by_stretch, rate)
                }
            };
            let t_off = if end == n - 1 {
                None
            } else {
                let q = end + 1;
                let s = if f[q] <= 0.0 {
                    f[end] / (f[end] - f[q])
                } else {
                    d[end] / (d[end] - d[q])
                };
                let ts = lerp(t[end], t[q], s);
                if ts - t[end] <= EVENT_SNAP_S {
                    Some(t[end])
                } else if t[q] - ts <= EVENT_SNAP_S {
                    Some(t[q])
                } else {
                    extra.push((ts, 0.0, false));
                    Some(ts)
                }
            };
            runs.push(Run {
                t_on,
                jump: on_jump,
                rate,
                t_off,
            });
            i = end + 1;
        }
        extra.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut tt = Vec::with_capacity(n + extra.len());
        let mut vv = Vec::with_capacity(n + extra.len());
        let mut jj = Vec::with_capacity(n + extra.len());
        let mut e = extra.into_iter().peekable();
        for row in 0..n {
            while let Some(&(te, v, j)) = e.peek() {
                if te >= t[row] {
                    break;
                }
                tt.push(te);
                vv.push(v);
                jj.push(j);
                e.next();
            }
            tt.push(t[row]);
            vv.push(tens[row]);
            jj.push(jump[row]);
        }
        let tension = Series::with_jumps(tt, vv, jj)?;
        let t_last = t[n - 1];
        let decay_s = PULSE_DECAY_TIMES * (scenario.for_case(case).ips.mass_of(k) / ks).sqrt();
        let mut pulses = Vec::with_capacity(runs.len());
        for (index, run) in runs.iter().enumerate() {
            let t_stop = run.t_off.unwrap_or((run.t_on + decay_s).min(t_last));
            let (peak, impulse) = if run.t_on < t_stop {
                let w = tension.window(run.t_on, t_stop)?;
                (w.peak_abs(), w.integral())
            } else {
                (
                    crate::series::Peak {
                        t_s: run.t_on,
                        value: tension.at(run.t_on)?,
                    },
                    0.0,
                )
            };
            let reported_fd_peak_n = traj
                .samples
                .iter()
                .filter(|s| s.t_s >= run.t_on && s.t_s <= t_stop)
                .map(|s| s.fd_n.norm())
                .fold(0.0, f64::max);
            pulses.push(Pulse {
                ips: k + 1,
                index: index + 1,
                t_onset_s: run.t_on,
                t_end_s: run.t_off,
                t_stop_s: t_stop,
                jump: run.jump,
                onset_rate_m_s: run.rate,
                peak_n: peak.value,
                t_peak_s: peak.t_s,
                impulse_n_s: impulse,
                reported_fd_peak_n,
            });
        }
        out.push(TieHistory {
            ips: k + 1,
            stretch_m: Series::new(t.clone(), d)?,
            stretch_rate_m_s: Series::new(t.clone(), r)?,
            tension_n: tension,
            pulses,
            taut_at_end: taut[n - 1],
        });
    }
    Ok(out)
}

/// Every stop tightening of every IPS (model E), sorted by onset. Pulses are detected from
/// the tie stretch δ recomputed from the body states, not from |F_d| spikes, so each is
/// attributed to its IPS and measured with the fixture's stop law.
pub fn stop_pulses(
    scenario: &Scenario,
    case: &Case,
    traj: &Trajectory,
) -> Result<Vec<Pulse>, CompareError> {
    let mut all: Vec<Pulse> = tie_histories(scenario, case, traj)?
        .into_iter()
        .flat_map(|h| h.pulses)
        .collect();
    all.sort_by(|a, b| a.t_onset_s.total_cmp(&b.t_onset_s).then(a.ips.cmp(&b.ips)));
    Ok(all)
}

/// Where the hinge angles α_k come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum AngleSource {
    /// Recomputed from the body states: α_k = 2·atan2(δq_x, δq_w) of δq_k = q0* ⊗ qk (the
    /// hinge-line rotation about x), wrapped to (−π, π]. Works for any trajectory.
    BodyStates,
    /// The `alpha<k>` columns the model wrote.
    HingeColumns,
}

/// The hinge angle of every IPS at the rows (model U geometry), rad.
pub fn hinge_angles(
    traj: &Trajectory,
    source: AngleSource,
) -> Result<Vec<Series<f64>>, CompareError> {
    validate(traj, "trajectory")?;
    let t = traj.times_s();
    let n_ips = traj.samples[0].bodies.len() - 1;
    match source {
        AngleSource::HingeColumns => {
            if !traj.has_hinges() {
                return Err(CompareError::MissingHinges {
                    what: "trajectory".into(),
                });
            }
            (0..traj.samples[0].hinges.len())
                .map(|k| {
                    Series::new(
                        t.clone(),
                        traj.samples.iter().map(|s| s.hinges[k].alpha_rad).collect(),
                    )
                })
                .collect()
        }
        AngleSource::BodyStates => {
            let mut cols = vec![Vec::with_capacity(t.len()); n_ips];
            for s in &traj.samples {
                let degenerate = |b: usize| CompareError::DegenerateQuaternion {
                    what: "trajectory".into(),
                    body: spinsat_scenario::body_name(b),
                    t_s: s.t_s,
                };
                let q0 = unit(&s.bodies[0].q).ok_or_else(|| degenerate(0))?;
                for (k, col) in cols.iter_mut().enumerate() {
                    let qk = unit(&s.bodies[k + 1].q).ok_or_else(|| degenerate(k + 1))?;
                    col.push(hinge_angle_rad(&relative(&q0, &qk)));
                }
            }
            cols.into_iter()
                .map(|c| Series::new(t.clone(), c))
                .collect()
        }
    }
}

/// Deployment duration by the definition of docs/physics.md §6.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DeploymentDuration {
    /// `unfold` or `expand`.
    pub model: &'static str,
    /// The definition applied, in words (for the report).
    pub rule: String,
    /// First release t_1 = 0·te, s.
    pub t_first_release_s: f64,
    /// The instant from which the deployed condition holds to the end of the trajectory;
    /// `None` when it never settles within the trajectory.
    pub t_settled_s: Option<f64>,
    /// t_settled − t_first_release, s.
    pub duration_s: Option<f64>,
    /// Model E: the last slackening of any tie (end of the last bounce), s.
    pub t_last_slackening_s: Option<f64>,
}

/// Deployment duration of model U: from the first release until every hinge angle stays
/// within 2 % of α0 of its rest, |α_k| ≤ 0.02·|α0| at every later row. The exit from the
/// band after the last violating row is interpolated linearly.
pub fn unfold_duration(
    scenario: &Scenario,
    case: &Case,
    traj: &Trajectory,
    source: AngleSource,
) -> Result<DeploymentDuration, CompareError> {
    need_model(case, ModelKind::Unfold, "the unfold deployment duration")?;
    check_bodies(scenario, traj, "trajectory")?;
    let alphas = hinge_angles(traj, source)?;
    let tol = 0.02 * scenario.unfold.stowed_angle_rad.abs();
    let t = traj.times_s();
    let n = t.len();
    let t_first = case.release_time_s(0);
    let bad = |i: usize| alphas.iter().any(|a| a.values()[i].abs() > tol);
    let last_bad = (0..n).rev().find(|&i| bad(i));
    let t_settled = match last_bad {
        None => Some(t_first),
        Some(i) if i + 1 == n => None,
        Some(i) => Some(
            alphas
                .iter()
                .filter(|a| a.values()[i].abs() > tol)
                .map(|a| {
                    let (x, y) = (a.values()[i], a.values()[i + 1]);
                    let bound = if x > tol { tol } else { -tol };
                    lerp(t[i], t[i + 1], (x - bound) / (x - y))
                })
                .fold(f64::NEG_INFINITY, f64::max),
        ),
    };
    let src = match source {
        AngleSource::BodyStates => "α from q0*⊗qk",
        AngleSource::HingeColumns => "α from the hinge columns",
    };
    Ok(DeploymentDuration {
        model: "unfold",
        rule: format!(
            "first release until every hinge angle stays within 2 % of α0 of its rest (|α| ≤ {tol:.4} rad at every later row; {src}; exit interpolated linearly)"
        ),
        t_first_release_s: t_first,
        t_settled_s: t_settled,
        duration_s: t_settled.map(|x| x - t_first),
        t_last_slackening_s: None,
    })
}

/// Deployment duration of model E: from the first release until every stop tie stays
/// taut to the end of the trajectory, i.e. the onset of the final tightening (the last
/// one over all ties, after which no tie slackens). The last slackening — the end of the
/// last bounce — is reported beside it.
pub fn expand_duration(
    scenario: &Scenario,
    case: &Case,
    traj: &Trajectory,
) -> Result<DeploymentDuration, CompareError> {
    let ties = tie_histories(scenario, case, traj)?;
    let t_first = case.release_time_s(0);
    let t_settled = if ties.iter().all(|h| h.taut_at_end) {
        ties.iter()
            .filter_map(|h| h.pulses.last().map(|p| p.t_onset_s))
            .reduce(f64::max)
    } else {
        None
    };
    let t_last_slackening_s = ties
        .iter()
        .flat_map(|h| h.pulses.iter().filter_map(|p| p.t_end_s))
        .reduce(f64::max);
    Ok(DeploymentDuration {
        model: "expand",
        rule: "first release until every stop tie stays taut (δ > 0 and k_stop·δ + c_stop·δ̇ > 0, recomputed from the body states) to the end of the trajectory: the onset of the final tightening; the last slackening is given beside it".into(),
        t_first_release_s: t_first,
        t_settled_s: t_settled,
        duration_s: t_settled.map(|x| x - t_first),
        t_last_slackening_s,
    })
}

/// Deployment duration of the case's model ([`unfold_duration`] with α from the body
/// states, or [`expand_duration`]).
pub fn deployment_duration(
    scenario: &Scenario,
    case: &Case,
    traj: &Trajectory,
) -> Result<DeploymentDuration, CompareError> {
    match case.model {
        ModelKind::Unfold => unfold_duration(scenario, case, traj, AngleSource::BodyStates),
        ModelKind::Expand => expand_duration(scenario, case, traj),
    }
}

/// The instants at which the loads F_d, M_d jump in `case`: every release t_k = k·te
/// (the lock load is replaced by the connection's load) and, for model E, every
/// tightening onset at which δ crosses 0 upward (the tension jumps to c_stop·δ̇),
/// detected from the body states. Sorted.
pub fn load_breaks_s(
    scenario: &Scenario,
    case: &Case,
    traj: &Trajectory,
) -> Result<Vec<f64>, CompareError> {
    check_bodies(scenario, traj, "trajectory")?;
    // A stuck IPS (never released) has no break.
    let mut breaks: Vec<f64> = case
        .release_times_s(scenario.ips.count)
        .into_iter()
        .filter(|t| t.is_finite())
        .collect();
    if case.model == ModelKind::Expand {
        breaks.extend(
            stop_pulses(scenario, case, traj)?
                .iter()
                .filter(|p| p.jump)
                .map(|p| p.t_onset_s),
        );
    }
    breaks.sort_by(f64::total_cmp);
    breaks.dedup();
    Ok(breaks)
}
