//! The entry points: the reference trajectory of a case (one run, or a Richardson pair) and
//! the free-flight baseline.

use spinsat_scenario::fmt::num;
use spinsat_scenario::{Case, ModelKind, Sample, Scenario, Trajectory};

use crate::model::{ExpandModel, UnfoldModel};
use crate::run::{Pulse, RunOutput, StepLoads, StopEvent};
use crate::schedule::{Clock, insert_times};
use crate::settings::Deadline;
use crate::{JointKind, ReferenceError, ReferenceSettings, expand, richardson, unfold};

/// A reference trajectory with what the run knows besides it.
#[derive(Clone, Debug)]
pub struct Reference {
    /// The trajectory on the case's output grid.
    pub trajectory: Trajectory,
    /// Model E: the stop events in time order — extrapolated when the trajectory is, else
    /// the ones the run located (the trajectory has a row at every tightening listed here).
    pub events: Vec<StopEvent>,
    /// Model E: every stop pulse (instants, impulse and peak extrapolated when the
    /// trajectory is).
    pub pulses: Vec<Pulse>,
    /// rapier steps taken (all runs), event location included.
    pub steps: u64,
    /// Whether the trajectory is a Richardson extrapolation (false for a single run, and for
    /// a model-E pair whose pulses did not match — then it is the fine run).
    pub extrapolated: bool,
    /// Model E, a single run (not extrapolated): the disturbance as rapier integrated it,
    /// from the satellite's momentum change over the step that contains each row or starts
    /// at it (every row but the last) — the independent check of the trajectory's F_d, M_d.
    /// Empty otherwise (model U's trajectory reports the momentum change itself).
    pub step_loads: Vec<StepLoads>,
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
    simulate_on(scenario, case, settings, None, progress)
}

/// [`simulate_detailed`] on the rows of another reference when given (its instants, sorted
/// from 0 to the end of the case, and its stop events: see `expand::GivenRows`), else on the
/// case's own rows.
pub(crate) fn simulate_on(
    scenario: &Scenario,
    case: &Case,
    settings: &ReferenceSettings,
    rows: Option<(&[f64], &[StopEvent])>,
    progress: &dyn Fn(f64),
) -> Result<Reference, ReferenceError> {
    settings.validate()?;
    check_case(scenario, case)?;
    let ratio = settings.richardson_ratio as f64;
    match case.model {
        ModelKind::Unfold => {
            let mut model = UnfoldModel::new(scenario, case);
            model.deadline = Deadline::start(&settings.budget);
            let outputs = rows.map_or_else(
                || output_times(case, &model.release_s, settings.dt_s),
                |(t, _)| t.to_vec(),
            );
            let kind = settings.joints;
            let sub = settings.substeps;
            if settings.richardson && model.latch {
                // Both runs latch at the same instants (docs/physics.md §10): those a
                // coarser pair locates, extrapolated.
                model.latch_at_s = latch_instants(&model, &outputs, settings, ratio)?;
            }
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
                Ok(reference(samples, &fine, coarse.steps + fine.steps, true))
            } else {
                let run = unfold::run(&model, kind, &outputs, settings.dt_s, sub, progress)?;
                Ok(reference(run.samples.clone(), &run, run.steps, false))
            }
        }
        ModelKind::Expand => simulate_expand(scenario, case, settings, rows, progress),
    }
}

fn simulate_expand(
    scenario: &Scenario,
    case: &Case,
    settings: &ReferenceSettings,
    rows: Option<(&[f64], &[StopEvent])>,
    progress: &dyn Fn(f64),
) -> Result<Reference, ReferenceError> {
    let ratio = settings.richardson_ratio as f64;
    let mut model = ExpandModel::new(scenario, case);
    model.deadline = Deadline::start(&settings.budget);
    let dt = settings.expand_dt_s;
    let refine = settings.expand_pulse_refinement;
    let coarse_dt = dt * ratio;
    if settings.expand_richardson {
        check_expand_step(&model, coarse_dt, "expand_dt_s (× richardson_ratio)")?;
    } else {
        check_expand_step(&model, dt, "expand_dt_s")?;
    }
    let end_s = end_of(case);
    let (run, coarse) = if settings.expand_richardson {
        // Work ∝ 1/dt: the fine run is r/(r+1) of the total.
        let w = ratio / (ratio + 1.0);
        let (fine, _) = expand::run(&model, dt, refine, end_s, &[], &|f| progress(w * f))?;
        let (coarse, _) = expand::run(&model, coarse_dt, refine, end_s, &[], &|f| {
            progress(w + (1.0 - w) * f)
        })?;
        (fine, Some(coarse))
    } else {
        (
            expand::run(&model, dt, refine, end_s, &[], progress)?.0,
            None,
        )
    };
    // A pair whose events do not match (a pulse in one run only, an event moved by a
    // sizable part of its pulse, events in another order) is not extrapolated: the fine
    // run is the reference.
    let d = expand::deliver(
        &model,
        case,
        &run,
        coarse.as_ref().map(|c| (c, ratio)),
        rows.map(|(times_s, events)| expand::GivenRows { times_s, events }),
    )?;
    Ok(Reference {
        trajectory: Trajectory { samples: d.samples },
        events: d.events,
        pulses: d.pulses,
        steps: run.steps + coarse.as_ref().map_or(0, |c| c.steps),
        extrapolated: d.extrapolated,
        step_loads: d.step_loads,
    })
}

/// The latch instant of every hinge from the pair itself (steps rh and h), each run latching
/// on its own step where α changes sign, the instants extrapolated; +∞ for a hinge that does
/// not latch in both. (A coarser pair is cheaper but, at rh = 1 ms, not yet first order for
/// a hinge that crosses after another's latch.)
fn latch_instants(
    model: &UnfoldModel,
    outputs: &[f64],
    settings: &ReferenceSettings,
    ratio: f64,
) -> Result<Vec<f64>, ReferenceError> {
    let (sub, kind) = (settings.substeps, settings.joints);
    let at = |dt: f64| -> Result<Vec<Option<f64>>, ReferenceError> {
        let run = unfold::run(model, kind, outputs, dt, sub, &|_| {})?;
        Ok((0..model.n)
            .map(|k| run.latches.iter().find(|l| l.0 == k).map(|l| l.1))
            .collect())
    };
    let fine = at(settings.dt_s)?;
    let coarse = at(settings.dt_s * ratio)?;
    Ok(fine
        .iter()
        .zip(&coarse)
        .map(|(f, c)| match (f, c) {
            (Some(f), Some(c)) => richardson::combine(*f, *c, ratio),
            _ => f64::INFINITY,
        })
        .collect())
}

/// The last instant of the case's base grid, s.
pub(crate) fn end_of(case: &Case) -> f64 {
    case.base_output_times_s().last().copied().unwrap_or(0.0)
}

/// The free-flight baseline of `case` (docs/physics.md §5): every IPS locked for the whole
/// run, i.e. one rigid composite body in rapier (satellite + stowed IPS of the case's model,
/// parry mass properties). Uses `dt_s`, `substeps` and `richardson` of the settings for both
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
    let run = |dt: f64| free_flight_run(scenario, case, &outputs, dt, settings.substeps);
    let samples = if settings.richardson {
        let coarse = run(settings.dt_s * ratio)?;
        let fine = run(settings.dt_s)?;
        let mut samples = richardson::extrapolate(&fine.samples, &coarse.samples, ratio)?;
        // e_spring is constant (every spring preloaded and locked).
        for (s, f) in samples.iter_mut().zip(&fine.samples) {
            s.e_spring_j = f.e_spring_j;
        }
        samples
    } else {
        run(settings.dt_s)?.samples
    };
    Ok(Trajectory { samples })
}

/// One free-flight run of `case` at step `dt_s` with rows at `outputs`: the case's model
/// with every release moved to infinity (model U with maximal coordinates: the composite is
/// one rigid body, no joint is ever made).
pub(crate) fn free_flight_run(
    scenario: &Scenario,
    case: &Case,
    outputs: &[f64],
    dt_s: f64,
    substeps: usize,
) -> Result<RunOutput, ReferenceError> {
    match case.model {
        ModelKind::Unfold => {
            let mut model = UnfoldModel::new(scenario, case);
            model.release_s = vec![f64::INFINITY; model.n];
            unfold::run(&model, JointKind::Impulse, outputs, dt_s, substeps, &|_| {})
        }
        ModelKind::Expand => {
            let mut model = ExpandModel::new(scenario, case);
            model.release_s = vec![f64::INFINITY; model.n];
            let (run, points) = expand::run(&model, dt_s, 1, end_of(case), outputs, &|_| {})?;
            Ok(RunOutput {
                samples: expand::points_to_samples(&model, outputs, points),
                steps: run.steps,
                ..Default::default()
            })
        }
    }
}

fn reference(samples: Vec<Sample>, run: &RunOutput, steps: u64, extrapolated: bool) -> Reference {
    Reference {
        extrapolated,
        trajectory: Trajectory { samples },
        events: run.events.clone(),
        pulses: run.pulses.clone(),
        steps,
        step_loads: Vec::new(),
    }
}

/// Base grid plus the rows after every release, merged (base instants win over near-equal
/// event instants).
pub(crate) fn output_times(case: &Case, release_s: &[f64], dt_s: f64) -> Vec<f64> {
    let tol = Clock::new(dt_s).tol_s.min(1e-12);
    let mut times = case.base_output_times_s();
    let end_s = times.last().copied().unwrap_or(0.0);
    for &t in release_s {
        let rows: Vec<f64> = case
            .event_output_times_s(t)
            .into_iter()
            .filter(|&x| x < end_s)
            .collect();
        insert_times(&mut times, &rows, tol);
    }
    times
}

pub(crate) fn check_case(scenario: &Scenario, case: &Case) -> Result<(), ReferenceError> {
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

pub(crate) fn check_expand_step(
    model: &ExpandModel,
    dt_s: f64,
    field: &'static str,
) -> Result<(), ReferenceError> {
    let limit = model.stop_stable_step_s();
    if dt_s >= 0.95 * limit {
        return Err(ReferenceError::BadSettings {
            field,
            message: if limit < 1e-12 {
                format!(
                    "the explicit stop's stability limit is {} s: no step resolves this stop \
                     (an IPS mass or a stop stiffness beyond what the reference can integrate)",
                    num(limit)
                )
            } else {
                format!(
                    "step {} s is at or beyond the explicit stop's stability limit {limit:.3e} s \
                     (keep it below {:.3e} s)",
                    num(dt_s),
                    0.95 * limit
                )
            },
        });
    }
    Ok(())
}
