//! # spinsat-rapier
//!
//! PLACEHOLDER_DOCS
#![warn(missing_docs)]

mod convergence;
mod convert;
mod expand;
mod model;
mod richardson;
mod run;
mod schedule;
mod unfold;

use spinsat_scenario::{Case, ModelKind, Sample, Scenario, Trajectory};

pub use convergence::{
    ConvergenceRow, ConvergenceTable, Errors, RichardsonRow, convergence_study,
    convergence_study_with,
};
pub use run::{Pulse, StopEvent};

use crate::model::{ExpandModel, UnfoldModel};
use crate::run::RunOutput;
use crate::schedule::{Clock, insert_times};

/// How model U's hinges are built in rapier.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Reduced coordinates (`MultibodyJointSet`): exact hinge kinematics, the reference.
    #[default]
    Multibody,
    /// Maximal coordinates (`ImpulseJointSet`): a cross-check, 10–100× less accurate.
    Impulse,
}

/// How the reference is computed.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceSettings {
    /// Model U: rapier step of the finest run, s.
    pub dt_s: f64,
    /// Model U: rapier substeps per step (`num_solver_iterations`); the error is first order
    /// in dt_s / substeps.
    pub substeps: usize,
    /// Model U: Richardson extrapolation from a run at `dt_s · richardson_ratio` and one at
    /// `dt_s`.
    pub richardson: bool,
    /// Ratio r of the two step sizes of a Richardson pair (x* = (r·x(h/r) − x(h))/(r − 1)).
    pub richardson_ratio: usize,
    /// Model U: joint formulation.
    pub joints: JointKind,
    /// Model E: step, s (forces applied by this crate, one rapier substep per step). Must be
    /// below the explicit stop's stability limit (≈ 1.17e-4 s for the paper fixture).
    pub expand_dt_s: f64,
    /// Model E: the step inside a stop pulse (from a tightening to its slackening, at most
    /// ten decay times of the tie's transient) is `expand_dt_s / expand_pulse_refinement`.
    pub expand_pulse_refinement: usize,
    /// Model E: Richardson extrapolation from runs at `expand_dt_s · richardson_ratio` and
    /// `expand_dt_s`.
    pub expand_richardson: bool,
}

impl Default for ReferenceSettings {
    /// The reference defaults (see the crate docs for the measurements behind them).
    fn default() -> Self {
        ReferenceSettings {
            dt_s: 1e-5,
            substeps: 1,
            richardson: true,
            richardson_ratio: 10,
            joints: JointKind::Multibody,
            expand_dt_s: 1e-6,
            expand_pulse_refinement: 10,
            expand_richardson: false,
        }
    }
}

impl ReferenceSettings {
    /// A single run (no extrapolation) at the given step for both models.
    pub fn single(dt_s: f64) -> Self {
        ReferenceSettings {
            dt_s,
            richardson: false,
            expand_dt_s: dt_s,
            expand_richardson: false,
            ..ReferenceSettings::default()
        }
    }

    fn validate(&self) -> Result<(), ReferenceError> {
        let positive = |field: &'static str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(ReferenceError::BadSettings {
                    field,
                    message: format!("must be a positive finite number of seconds, got {x}"),
                })
            }
        };
        positive("dt_s", self.dt_s)?;
        positive("expand_dt_s", self.expand_dt_s)?;
        if self.substeps == 0 || self.substeps > 1000 {
            return Err(ReferenceError::BadSettings {
                field: "substeps",
                message: format!("must be in 1..=1000, got {}", self.substeps),
            });
        }
        if self.expand_pulse_refinement == 0 || self.expand_pulse_refinement > 1000 {
            return Err(ReferenceError::BadSettings {
                field: "expand_pulse_refinement",
                message: format!("must be in 1..=1000, got {}", self.expand_pulse_refinement),
            });
        }
        if self.richardson_ratio < 2 || self.richardson_ratio > 1000 {
            return Err(ReferenceError::BadSettings {
                field: "richardson_ratio",
                message: format!("must be in 2..=1000, got {}", self.richardson_ratio),
            });
        }
        Ok(())
    }
}

/// Why a reference could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    /// A setting is out of range; `field` names it.
    #[error("bad reference setting `{field}`: {message}")]
    BadSettings {
        /// The offending field of [`ReferenceSettings`] (or argument).
        field: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// The scenario cannot be simulated as given.
    #[error("the scenario cannot be simulated: {message}")]
    BadScenario {
        /// What is wrong.
        message: String,
    },
    /// A state became non-finite or ran away.
    #[error("the rapier run diverged at t = {t_s} s: body `{body}`: {message}")]
    Diverged {
        /// Simulated time of the failure, s.
        t_s: f64,
        /// CSV name of the body (`sat`, `ips1`, …).
        body: String,
        /// What was seen.
        message: String,
    },
    /// rapier did not behave as this crate relies on.
    #[error("rapier: {message}")]
    Rapier {
        /// What went wrong.
        message: String,
    },
}

/// A reference trajectory with what the run knows besides it.
#[derive(Clone, Debug)]
pub struct Reference {
    /// The trajectory on the case's output grid.
    pub trajectory: Trajectory,
    /// Model E: located stop events of the finest run, in time order.
    pub events: Vec<StopEvent>,
    /// Model E: every stop pulse of the finest run (impulse and peak extrapolated when
    /// Richardson is on and both runs have the same pulses).
    pub pulses: Vec<Pulse>,
    /// rapier steps taken (all runs), event location included.
    pub steps: u64,
}

/// The reference trajectory of `case` (see [`simulate_with_progress`]).
///
/// # Example
/// ```no_run
/// use spinsat_scenario::Scenario;
/// let scenario = Scenario::paper();
/// let case = scenario.case("unfold-te0.01")?;
/// let traj = spinsat_rapier::simulate(&scenario, case, &Default::default())?;
/// assert!(traj.has_hinges());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn simulate(
    scenario: &Scenario,
    case: &Case,
    settings: &ReferenceSettings,
) -> Result<Trajectory, ReferenceError> {
    simulate_with_progress(scenario, case, settings, &|_| {})
}

/// The reference trajectory of `case`; `progress` is called with the fraction done (0..=1,
/// over all runs of a Richardson pair).
pub fn simulate_with_progress(
    scenario: &Scenario,
    case: &Case,
    settings: &ReferenceSettings,
    progress: &dyn Fn(f64),
) -> Result<Trajectory, ReferenceError> {
    Ok(simulate_detailed(scenario, case, settings, progress)?.trajectory)
}

/// Like [`simulate_with_progress`], with the stop events and pulse impulses of model E.
pub fn simulate_detailed(
    scenario: &Scenario,
    case: &Case,
    settings: &ReferenceSettings,
    progress: &dyn Fn(f64),
) -> Result<Reference, ReferenceError> {
    settings.validate()?;
    check_case(scenario, case)?;
    let ratio = settings.richardson_ratio as f64;
    match case.model {
        ModelKind::Unfold => {
            let model = UnfoldModel::new(scenario, case);
            let outputs = output_times(case, &model.release_s, settings.dt_s);
            let kind = settings.joints;
            let sub = settings.substeps;
            if settings.richardson {
                let coarse_dt = settings.dt_s * ratio;
                // Work ∝ 1/dt: the coarse run is 1/(r+1) of the total.
                let w = 1.0 / (ratio + 1.0);
                let coarse =
                    unfold::run(&model, kind, &outputs, coarse_dt, sub, &|f| progress(w * f))?;
                let fine = unfold::run(&model, kind, &outputs, settings.dt_s, sub, &|f| {
                    progress(w + (1.0 - w) * f)
                })?;
                let mut samples = richardson::extrapolate(&fine.samples, &coarse.samples, ratio)?;
                for s in &mut samples {
                    let alphas: Vec<f64> = s.hinges.iter().map(|h| h.alpha_rad).collect();
                    s.e_spring_j = model.spring_energy_j(&alphas);
                }
                Ok(reference(samples, &fine, coarse.steps + fine.steps))
            } else {
                let run = unfold::run(&model, kind, &outputs, settings.dt_s, sub, progress)?;
                let steps = run.steps;
                Ok(reference(run.samples.clone(), &run, steps))
            }
        }
        ModelKind::Expand => {
            let model = ExpandModel::new(scenario, case);
            let dt = settings.expand_dt_s;
            let coarse_dt = dt * ratio;
            let largest = if settings.expand_richardson {
                coarse_dt
            } else {
                dt
            };
            check_expand_step(
                &model,
                largest,
                if settings.expand_richardson {
                    "expand_dt_s (× richardson_ratio)"
                } else {
                    "expand_dt_s"
                },
            )?;
            let outputs = output_times(case, &model.release_s, dt);
            if settings.expand_richardson {
                let w = ratio / (ratio + 1.0);
                let fine = expand::run(
                    &model,
                    case,
                    &outputs,
                    true,
                    dt,
                    settings.expand_pulse_refinement,
                    &|f| progress(w * f),
                )?;
                let grid: Vec<f64> = fine.samples.iter().map(|s| s.t_s).collect();
                let coarse = expand::run(
                    &model,
                    case,
                    &grid,
                    false,
                    coarse_dt,
                    settings.expand_pulse_refinement,
                    &|f| progress(w + (1.0 - w) * f),
                )?;
                let mut samples = richardson::extrapolate(&fine.samples, &coarse.samples, ratio)?;
                for (s, flags) in samples.iter_mut().zip(&fine.flags) {
                    let (fd, md, e) = expand::loads(&model, &s.bodies, flags);
                    s.fd_n = fd;
                    s.md_n_m = md;
                    s.e_spring_j = e;
                }
                let mut r = reference(samples, &fine, fine.steps + coarse.steps);
                let same = fine.pulses.len() == coarse.pulses.len()
                    && fine
                        .pulses
                        .iter()
                        .zip(&coarse.pulses)
                        .all(|(f, c)| f.ips == c.ips);
                if same {
                    let ex = |f: f64, c: f64| (ratio * f - c) / (ratio - 1.0);
                    for (p, c) in r.pulses.iter_mut().zip(&coarse.pulses) {
                        p.impulse_n_s = ex(p.impulse_n_s, c.impulse_n_s);
                        p.peak_n = ex(p.peak_n, c.peak_n);
                    }
                }
                Ok(r)
            } else {
                let run = expand::run(
                    &model,
                    case,
                    &outputs,
                    true,
                    dt,
                    settings.expand_pulse_refinement,
                    progress,
                )?;
                let steps = run.steps;
                Ok(reference(run.samples.clone(), &run, steps))
            }
        }
    }
}

/// The free-flight baseline of `case` (SPEC §6): every IPS locked for the whole run, i.e.
/// one rigid composite body in rapier (satellite + stowed IPS of the case's model, parry
/// mass properties). Uses `dt_s`, `substeps` and `richardson` of the settings for both
/// models (there is no stiff connection to resolve). Rows on the base grid; F_d, M_d are the
/// lock loads.
pub fn free_flight(
    scenario: &Scenario,
    case: &Case,
    settings: &ReferenceSettings,
) -> Result<Trajectory, ReferenceError> {
    settings.validate()?;
    check_case(scenario, case)?;
    let outputs = case.base_output_times_s();
    let ratio = settings.richardson_ratio as f64;
    let dts: Vec<f64> = if settings.richardson {
        vec![settings.dt_s * ratio, settings.dt_s]
    } else {
        vec![settings.dt_s]
    };
    let mut runs = Vec::new();
    for &dt in &dts {
        let run = match case.model {
            ModelKind::Unfold => {
                let mut model = UnfoldModel::new(scenario, case);
                model.release_s = vec![f64::INFINITY; model.n];
                unfold::run(&model, JointKind::Impulse, &outputs, dt, settings.substeps, &|_| {})?
            }
            ModelKind::Expand => {
                let mut model = ExpandModel::new(scenario, case);
                model.release_s = vec![f64::INFINITY; model.n];
                expand::run(&model, case, &outputs, false, dt, 1, &|_| {})?
            }
        };
        runs.push(run);
    }
    let samples = match runs.as_slice() {
        [coarse, fine] => {
            let mut samples = richardson::extrapolate(&fine.samples, &coarse.samples, ratio)?;
            // e_spring is constant (every spring preloaded and locked).
            for (s, f) in samples.iter_mut().zip(&fine.samples) {
                s.e_spring_j = f.e_spring_j;
            }
            samples
        }
        [only] => only.samples.clone(),
        _ => Vec::new(),
    };
    Ok(Trajectory { samples })
}

fn reference(samples: Vec<Sample>, run: &RunOutput, steps: u64) -> Reference {
    Reference {
        trajectory: Trajectory { samples },
        events: run.events.clone(),
        pulses: run.pulses.clone(),
        steps,
    }
}

/// Base grid plus the rows after every release, merged (base instants win over near-equal
/// event instants).
pub(crate) fn output_times(case: &Case, release_s: &[f64], dt_s: f64) -> Vec<f64> {
    let tol = Clock::new(dt_s).tol_s.min(1e-12);
    let mut times = case.base_output_times_s();
    for &t in release_s {
        insert_times(&mut times, &case.event_output_times_s(t), tol);
    }
    times
}

fn check_case(scenario: &Scenario, case: &Case) -> Result<(), ReferenceError> {
    let n = scenario.ips.count;
    if n == 0 {
        return Err(ReferenceError::BadScenario {
            message: "no IPS".into(),
        });
    }
    if !(case.end_s.is_finite() && case.end_s > 0.0) {
        return Err(ReferenceError::BadScenario {
            message: format!("case `{}`: end_s = {}", case.name, case.end_s),
        });
    }
    if !(case.output_step_s.is_finite() && case.output_step_s > 0.0) {
        return Err(ReferenceError::BadScenario {
            message: format!(
                "case `{}`: output_step_s = {}",
                case.name, case.output_step_s
            ),
        });
    }
    if case.end_s / case.output_step_s > 1e8 {
        return Err(ReferenceError::BadScenario {
            message: format!("case `{}`: more than 1e8 output rows", case.name),
        });
    }
    Ok(())
}

fn check_expand_step(
    model: &ExpandModel,
    dt_s: f64,
    field: &'static str,
) -> Result<(), ReferenceError> {
    let limit = model.stop_stable_step_s();
    if dt_s >= 0.95 * limit {
        return Err(ReferenceError::BadSettings {
            field,
            message: format!(
                "step {dt_s:e} s is at or beyond the explicit stop's stability limit {limit:.3e} s \
                 (keep it below {:.3e} s)",
                0.95 * limit
            ),
        });
    }
    Ok(())
}
