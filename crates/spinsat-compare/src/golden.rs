//! Golden trajectories: decimated copies of trusted runs, and the check of a new run
//! against them.
//!
//! A golden keeps the rows of the base output grid at a coarser step and every
//! `event_stride`-th row of each burst of extra rows after an event (the event instant
//! itself always), so a few hundred rows per run hold the whole history, stop pulses
//! included. A candidate is checked at the golden's instants only: every golden row must
//! have a candidate row at the same time (within [`TIME_MATCH_S`]), and the difference is
//! measured per column *group* (positions, velocities, attitudes, rates, hinge angles and
//! rates, F_d, M_d, e_spring), relative to the group's largest magnitude in the golden,
//! so a column that is nearly zero is judged on the scale of its kind. The scales have a
//! floor of one SI unit (1 m, 1 m/s, 1 rad/s, 1 N, 1 N·m, 1 J), so loads that are zero
//! up to round-off (the rigid composite's lock loads) are not judged relative to noise.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use spinsat_scenario::{Case, ModelKind, Sample, Scenario, Trajectory};

use crate::error::CompareError;

/// Two rows are the same instant when their times differ by at most this, s.
pub const TIME_MATCH_S: f64 = 1e-9;

/// How a trajectory is thinned into a golden.
#[derive(Clone, Debug, PartialEq)]
pub struct Decimation {
    /// The run's base output step, s.
    pub output_step_s: f64,
    /// Keep every this-many base rows.
    pub base_stride: usize,
    /// Step of the extra rows after events, s (None: the run has none).
    pub event_step_s: Option<f64>,
    /// Length of the burst of extra rows after an event, s.
    pub event_window_s: f64,
    /// Time windows in which every row is kept, and the first row after each, s: a stop
    /// pulse keeps every row the run wrote for it, so that its onset, impulse and peak are
    /// those of the full run.
    pub dense_s: Vec<(f64, f64)>,
    /// Keep every this-many extra rows of a burst (the event instant is always kept).
    pub event_stride: usize,
    /// Instants whose rows are always kept (the releases), s.
    pub keep_s: Vec<f64>,
}

/// How `traj`, a run of `case`, is thinned for a golden: model U every 20 ms; model E
/// every 10 ms plus every 25th extra row (0.25 ms) of each burst after an event; the rows
/// at every release; and, with `dense_pulses` (the reference goldens, against which
/// pulses are judged), every row of every stop pulse of model E, from its onset to its
/// end ([`crate::events::Pulse::t_stop_s`]) and the first row after it: at the default
/// fixture's 10 µs event step, ≥ 30 rows per pulse.
pub fn decimation(
    scenario: &Scenario,
    case: &Case,
    traj: &Trajectory,
    dense_pulses: bool,
) -> Result<Decimation, CompareError> {
    let dense_s = match case.model {
        ModelKind::Expand if dense_pulses => crate::events::stop_pulses(scenario, case, traj)?
            .iter()
            .map(|p| (p.t_onset_s, p.t_stop_s))
            .collect(),
        _ => Vec::new(),
    };
    Ok(Decimation {
        output_step_s: case.output_step_s,
        base_stride: match case.model {
            ModelKind::Unfold => 20,
            ModelKind::Expand => 10,
        },
        event_step_s: case.event_step_s,
        event_window_s: case.event_window_s,
        dense_s,
        event_stride: 25,
        keep_s: case.release_times_s(scenario.ips.count),
    })
}

/// Golden of an analytic `model` (its command-line name) for `case`, under `dir`.
pub fn analytic_path(dir: &Path, case: &Case, model: &str) -> PathBuf {
    dir.join("analytic")
        .join(format!("{}.{model}.csv", case.name))
}

/// Golden of the rapier reference for `case`, under `dir`.
pub fn reference_path(dir: &Path, case: &Case) -> PathBuf {
    dir.join("reference").join(format!("{}.csv", case.name))
}

fn on_grid(t: f64, step: f64) -> Option<usize> {
    let i = (t / step).round();
    ((t - i * step).abs() <= TIME_MATCH_S).then_some(i as usize)
}

/// Thin `traj` by `d`. The first and last rows are always kept.
pub fn decimate(traj: &Trajectory, d: &Decimation) -> Trajectory {
    let n = traj.samples.len();
    let mut keep = Vec::new();
    // Bursts may overlap (a slackening shortly after a tightening): track every burst
    // still open and attribute a row to the one whose step grid it sits on.
    let mut bursts: Vec<f64> = Vec::new();
    for (i, s) in traj.samples.iter().enumerate() {
        let t = s.t_s;
        let kept_instant = d.keep_s.iter().any(|&k| (t - k).abs() <= TIME_MATCH_S)
            || d.dense_s
                .iter()
                .any(|&(a, b)| t >= a - TIME_MATCH_S && t <= b + TIME_MATCH_S);
        let k = match on_grid(t, d.output_step_s) {
            Some(j) => j % d.base_stride.max(1) == 0,
            None => {
                let step = d.event_step_s.unwrap_or(d.output_step_s);
                bursts.retain(|&t0| t - t0 <= d.event_window_s + TIME_MATCH_S);
                let in_burst = bursts
                    .iter()
                    .filter_map(|&t0| on_grid(t - t0, step).map(|j| (t0, j)))
                    .find(|&(_, j)| j > 0);
                match in_burst {
                    Some((_, j)) => j % d.event_stride.max(1) == 0,
                    None => {
                        bursts.push(t);
                        true
                    }
                }
            }
        };
        let first_after_dense = i > 0 && {
            let prev = traj.samples[i - 1].t_s;
            d.dense_s
                .iter()
                .any(|&(_, b)| prev <= b + TIME_MATCH_S && t > b + TIME_MATCH_S)
        };
        if k || kept_instant || first_after_dense || i == 0 || i + 1 == n {
            keep.push(s.clone());
        }
    }
    Trajectory { samples: keep }
}

/// Result of checking a candidate against a golden.
#[derive(Clone, Debug, PartialEq)]
pub struct GoldenDiff {
    /// Golden rows compared.
    pub rows: usize,
    /// Largest relative difference over every group.
    pub max_rel: f64,
    /// The group where it occurs.
    pub group: &'static str,
    /// The instant where it occurs, s.
    pub t_s: f64,
}

impl std::fmt::Display for GoldenDiff {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} rows, largest relative difference {:.2e} in {} at t = {} s",
            self.rows, self.max_rel, self.group, self.t_s
        )
    }
}

const GROUPS: [&str; 9] = [
    "positions",
    "velocities",
    "attitudes",
    "angular rates",
    "hinge angles",
    "hinge rates",
    "F_d",
    "M_d",
    "e_spring",
];

fn groups(s: &Sample) -> [Vec<f64>; 9] {
    let flat = |v: &mut Vec<f64>, x: &Vector3<f64>| v.extend(x.iter());
    let mut g: [Vec<f64>; 9] = Default::default();
    for b in &s.bodies {
        flat(&mut g[0], &b.r_m);
        flat(&mut g[1], &b.v_m_s);
        g[2].extend([b.q.w, b.q.i, b.q.j, b.q.k]);
        flat(&mut g[3], &b.w_rad_s);
    }
    for h in &s.hinges {
        g[4].push(h.alpha_rad);
        g[5].push(h.alpha_dot_rad_s);
    }
    flat(&mut g[6], &s.fd_n);
    flat(&mut g[7], &s.md_n_m);
    g[8].push(s.e_spring_j);
    g
}

/// Compare `candidate` with `golden` at the golden's instants.
pub fn check(golden: &Trajectory, candidate: &Trajectory) -> Result<GoldenDiff, CompareError> {
    crate::resample::validate(golden, "golden")?;
    crate::resample::validate(candidate, "candidate")?;
    if golden.n_ips() != candidate.n_ips() || golden.has_hinges() != candidate.has_hinges() {
        return Err(CompareError::InvalidInput {
            what: "golden check".into(),
            message: format!(
                "golden has {} IPS{}, candidate {} IPS{}",
                golden.n_ips(),
                if golden.has_hinges() {
                    " with hinges"
                } else {
                    ""
                },
                candidate.n_ips(),
                if candidate.has_hinges() {
                    " with hinges"
                } else {
                    ""
                }
            ),
        });
    }
    // Scale of each group: its largest magnitude over the golden.
    let mut scale = [1.0f64; 9];
    for s in &golden.samples {
        for (sc, g) in scale.iter_mut().zip(groups(s)) {
            *sc = g.iter().fold(*sc, |a, x| a.max(x.abs()));
        }
    }
    let mut diff = GoldenDiff {
        rows: 0,
        max_rel: 0.0,
        group: GROUPS[0],
        t_s: golden.samples[0].t_s,
    };
    let cand = &candidate.samples;
    let mut j = 0;
    for g in &golden.samples {
        while j < cand.len() && cand[j].t_s < g.t_s - TIME_MATCH_S {
            j += 1;
        }
        if j >= cand.len() || (cand[j].t_s - g.t_s).abs() > TIME_MATCH_S {
            return Err(CompareError::InvalidInput {
                what: "golden check".into(),
                message: format!("the candidate has no row at the golden's t = {} s", g.t_s),
            });
        }
        let (ga, ca) = (groups(g), groups(&cand[j]));
        for (k, (gv, cv)) in ga.iter().zip(&ca).enumerate() {
            if scale[k] == 0.0 {
                continue;
            }
            let d = gv
                .iter()
                .zip(cv)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                / scale[k];
            if d > diff.max_rel {
                diff.max_rel = d;
                diff.group = GROUPS[k];
                diff.t_s = g.t_s;
            }
        }
        diff.rows += 1;
    }
    Ok(diff)
}
