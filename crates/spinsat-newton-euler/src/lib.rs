//! # spinsat-newton-euler
//!
//! The analytic Newton–Euler models of a spinning satellite deploying inflatable
//! protective structures (Shang et al., Aerospace 10 (2023) 971; the equations this crate
//! implements are written out in `docs/physics.md`):
//!
//! * **model U**, spring-hinge unfolding — each IPS a rigid pack on a one-DOF hinge with a
//!   torsional spring–damper (paper §3.1);
//! * **model E**, spring expansion — each IPS a free rigid body on a 6-DOF spring–damper
//!   with a tension-only stop (paper §3.2);
//!
//! each in two formulations: [`Model::Coupled`], the exact Newton–Euler equations
//! (momentum and angular momentum conserved to integrator accuracy), and
//! [`Model::Paper`], the equations as published (eqs. 9 and 12), kept so the harness can
//! show what their omissions cost; and [`Model::FreeFlight`], every IPS locked for the
//! whole run, the baseline of the deviations.
//!
//! Integration is fixed-step RK4 or adaptive Dormand–Prince 5(4) ([`ode`]), with releases
//! as hard stops and the stop's tightening/slackening located as events.
//!
//! # Example
//! ```
//! use spinsat_newton_euler::{simulate, Model, Settings};
//! let scenario = spinsat_scenario::Scenario::paper();
//! let mut case = scenario.case("unfold-te0.01").unwrap().clone();
//! case.end_s = 0.05;
//! let traj = simulate(&scenario, &case, Model::Coupled, &Settings::default()).unwrap();
//! assert_eq!(traj.samples.len(), 51);
//! ```
#![warn(missing_docs)]

mod corotating;
mod covers;
mod expand;
mod flight;
pub mod kin;
pub mod ode;
mod record;
pub mod stability;
mod unfold;

use spinsat_scenario::fmt::{num, secs};
use spinsat_scenario::{
    BodyState, Case, FlightTrajectory, ModelKind, Sample, Scenario, Trajectory,
};

use corotating::Corotating;
use covers::Covers;
pub use flight::Separation;
use flight::{Carrier, Flight};
pub use ode::{Method, Stats};

/// Which analytic model to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Model {
    /// The exact Newton–Euler model.
    Coupled,
    /// The equations as published (paper eq. 9 for U, eq. 12 for E).
    Paper,
    /// Every IPS locked for the whole run: one rigid composite.
    FreeFlight,
}

impl Model {
    /// Name used on the command line and in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Model::Coupled => "coupled",
            Model::Paper => "paper",
            Model::FreeFlight => "free-flight",
        }
    }
}

/// Integration settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// The integration method and its step or tolerances.
    pub method: Method,
    /// What one integration may spend before it is ended with an error.
    pub budget: Budget,
}

/// What one integration may spend. A valid but pathological fixture (a stop stiffness of
/// 1e300, a near-singular inertia) makes the step collapse or the work explode; the budget
/// ends such a run with an error naming the time, the body and the reason instead of a
/// hang.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Most accepted plus rejected steps.
    pub max_steps: u64,
    /// Smallest step the adaptive method may take, relative to max(|t|, 1 s): below it
    /// the tolerance cannot be met in f64.
    pub min_step_rel: f64,
    /// Wall-clock limit, if any.
    pub timeout: Option<std::time::Duration>,
}

impl Default for Budget {
    /// 1e8 steps (minutes of work; the paper's cases take 1e3–1e5), steps down to 1e-14 of
    /// the time, no wall-clock limit.
    fn default() -> Budget {
        Budget {
            max_steps: 100_000_000,
            min_step_rel: 1e-14,
            timeout: None,
        }
    }
}

impl Default for Settings {
    /// Adaptive Dormand–Prince 5(4) at rtol = 1e-12, atol = 1e-13 (max step 5 ms): the
    /// final state reaches ~1e-10 relative accuracy on the paper's cases.
    fn default() -> Settings {
        Settings {
            method: Method::Dopri5 {
                rtol: 1e-12,
                atol: 1e-13,
                max_step_s: 5e-3,
            },
            budget: Budget::default(),
        }
    }
}

impl Settings {
    /// Fixed-step RK4.
    pub fn rk4(step_s: f64) -> Settings {
        Settings {
            method: Method::Rk4 { step_s },
            budget: Budget::default(),
        }
    }

    /// Adaptive Dormand–Prince 5(4) with the given tolerances.
    pub fn adaptive(rtol: f64, atol: f64) -> Settings {
        Settings {
            method: Method::Dopri5 {
                rtol,
                atol,
                max_step_s: 5e-3,
            },
            budget: Budget::default(),
        }
    }

    /// The default settings of a case (docs/performance.md, "Model E's integrator"): a
    /// model-E flight with Radau IIA 5 at rtol 1e-12, atol 1e-13, steps up to 5 ms (its
    /// ties stay taut for most of a minute: 25× less work than Dormand–Prince at the same
    /// rtol); every other case with Dormand–Prince 5(4) at rtol 1e-12 ([`Settings::default`]),
    /// where a deployment's stop pulses, which the implicit method leaves to Dormand–Prince
    /// anyway, are most of the work, and which keeps the audit's P and H to round-off.
    pub fn default_for(case: &Case) -> Settings {
        if case.is_flight() {
            Settings::default_for_flight(case.model)
        } else {
            Settings::default()
        }
    }

    /// The default settings of a flight of `kind` (see [`Settings::default_for`]): model U
    /// with Dormand–Prince 5(4) at rtol 1e-12, model E with Radau IIA 5 at rtol 1e-12, atol
    /// 1e-13 and steps up to 5 ms.
    pub fn default_for_flight(kind: ModelKind) -> Settings {
        match kind {
            ModelKind::Unfold => Settings::default(),
            ModelKind::Expand => Settings::implicit(1e-12, 1e-13),
        }
    }

    /// Adaptive Radau IIA of order 5 (implicit) with the given tolerances.
    pub fn implicit(rtol: f64, atol: f64) -> Settings {
        Settings {
            method: Method::Radau5 {
                rtol,
                atol,
                max_step_s: 5e-3,
            },
            budget: Budget::default(),
        }
    }
}

/// A simulation that could not run or did not finish.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A state component became NaN or infinite.
    #[error("t = {} s: the state of {body} is not finite ({what})", secs(*t_s))]
    NonFinite {
        /// Time of the accepted step, s.
        t_s: f64,
        /// `sat` or `ips<k>`.
        body: String,
        /// Which quantity.
        what: String,
    },
    /// A state grew beyond any physical value.
    #[error("t = {} s: {body} diverged: {what}", secs(*t_s))]
    Diverged {
        /// Time of the accepted step, s.
        t_s: f64,
        /// `sat` or `ips<k>`.
        body: String,
        /// Which quantity and its value.
        what: String,
    },
    /// The adaptive step fell below round-off.
    #[error(
        "t = {} s: the step size fell to {} s, below the least step {} s, where {body} is fastest (the tolerance cannot be met: a stiffness or a rate beyond what the model can integrate)",
        secs(*t_s), num(*h_s), num(*min_s)
    )]
    StepTooSmall {
        /// Time, s.
        t_s: f64,
        /// Step, s.
        h_s: f64,
        /// The least step allowed at `t_s` ([`Budget::min_step_rel`] × max(1 s, t)), s.
        min_s: f64,
        /// The body whose state the error estimate is largest in.
        body: String,
    },
    /// The implicit method could not solve its stage equations on the step that ends on a
    /// located event (its Newton iterations diverged from every start).
    #[error(
        "t = {} s: the implicit method's iterations do not converge on the {} s step to the event at {} s (in {body}); run with --method dopri5",
        secs(*t_s), num(*h_s), secs(*t_s + *h_s)
    )]
    EventStep {
        /// Start of the step, s.
        t_s: f64,
        /// Its length, s.
        h_s: f64,
        /// The body whose state the error estimate is largest in.
        body: String,
    },
    /// The integration spent its budget ([`Budget`]).
    #[error("t = {} s of {} s: {what}; the fastest motion is in {body}", secs(*t_s), secs(*end_s))]
    Budget {
        /// Time reached, s.
        t_s: f64,
        /// End of the horizon, s.
        end_s: f64,
        /// Which limit, and the work done.
        what: String,
        /// The body whose state the error estimate was largest in at the last step.
        body: String,
    },
    /// A switching function flips back and forth with (almost) no time between the
    /// flips, or more than [`ode::MAX_EVENTS`] events occur: the mode is inconsistent
    /// on both sides (e.g. a stop with negative damping).
    #[error("t = {} s: the stop of ips{} chatters (events a nanosecond apart, or more than {} events)", secs(*t_s), switch + 1, ode::MAX_EVENTS)]
    Chattering {
        /// Time, s.
        t_s: f64,
        /// 0-based index of the switching function (the IPS).
        switch: usize,
    },
    /// The mass matrix lost positive definiteness.
    #[error("t = {} s: the mass matrix is not positive definite", secs(*t_s))]
    Singular {
        /// Time, s.
        t_s: f64,
    },
    /// A setting is out of range.
    #[error("settings: {field} = {value} is invalid: {why}")]
    BadSettings {
        /// Field name.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What is required.
        why: &'static str,
    },
    /// The trajectory could not be assembled.
    #[error(transparent)]
    Trajectory(#[from] spinsat_scenario::TrajectoryError),
    /// The model does not run this kind of case.
    #[error("case `{case}`: {why}")]
    Unsupported {
        /// The case.
        case: String,
        /// Why, and what does run it.
        why: String,
    },
}

/// Simulate `case` of `scenario` with `model`; the trajectory holds the case's output grid
/// (plus the extra rows after events).
pub fn simulate(
    scenario: &Scenario,
    case: &Case,
    model: Model,
    settings: &Settings,
) -> Result<Trajectory, SimError> {
    simulate_with_stats(scenario, case, model, settings).map(|(t, _)| t)
}

/// As [`simulate`], also returning the integrator's work counters.
pub fn simulate_with_stats(
    scenario: &Scenario,
    case: &Case,
    model: Model,
    settings: &Settings,
) -> Result<(Trajectory, Stats), SimError> {
    simulate_streaming(scenario, case, model, settings, &mut |_| {})
}

/// As [`simulate_with_stats`], handing the samples to `sink` in order, in blocks, while
/// the integration runs (so a caller can write them out meanwhile). Every sample reaches
/// the sink before the function returns Ok; on an error some may have.
pub fn simulate_streaming(
    scenario: &Scenario,
    case: &Case,
    model: Model,
    settings: &Settings,
    sink: &mut dyn FnMut(&[Sample]),
) -> Result<(Trajectory, Stats), SimError> {
    run(scenario, case, model, settings, true, sink).map(|(t, _, s)| (t, s))
}

/// As [`simulate_streaming`], without keeping the samples: memory stays bounded whatever
/// the horizon. Returns the number of rows handed to `sink` and the work.
pub fn simulate_to_sink(
    scenario: &Scenario,
    case: &Case,
    model: Model,
    settings: &Settings,
    sink: &mut dyn FnMut(&[Sample]),
) -> Result<(usize, Stats), SimError> {
    run(scenario, case, model, settings, false, sink).map(|(_, n, s)| (n, s))
}

fn run(
    scenario: &Scenario,
    case: &Case,
    model: Model,
    settings: &Settings,
    keep: bool,
    sink: &mut dyn FnMut(&[Sample]),
) -> Result<(Trajectory, usize, Stats), SimError> {
    run_any(scenario, case, model, settings, keep, sink).map(|(t, n, s, _)| (t, n, s))
}

/// A whole flight's run (docs/physics.md §11).
#[derive(Clone, Debug)]
pub struct FlightRun {
    /// The trajectory and the covers' states beside each row.
    pub flight: FlightTrajectory,
    /// The cover separations, in time order, as the model applied them.
    pub separations: Vec<Separation>,
    /// The integrator's work.
    pub stats: Stats,
}

/// Simulate the flight `case` (a `[[flight]]`) with the coupled model or free flight (every
/// IPS stowed; the covers still separate). The paper form is refused (docs/physics.md §11).
/// A deployment case runs as well, with no covers.
pub fn simulate_flight(
    scenario: &Scenario,
    case: &Case,
    model: Model,
    settings: &Settings,
) -> Result<FlightRun, SimError> {
    let (trajectory, _, stats, covers) =
        run_any(scenario, case, model, settings, true, &mut |_| {})?;
    let (rows, separations) =
        covers.unwrap_or_else(|| (vec![Vec::new(); trajectory.samples.len()], Vec::new()));
    Ok(FlightRun {
        flight: FlightTrajectory {
            trajectory,
            covers: rows,
        },
        separations,
        stats,
    })
}

type CoverRows = (Vec<Vec<BodyState>>, Vec<Separation>);

fn run_any(
    scenario: &Scenario,
    case: &Case,
    model: Model,
    settings: &Settings,
    keep: bool,
    sink: &mut dyn FnMut(&[Sample]),
) -> Result<(Trajectory, usize, Stats, Option<CoverRows>), SimError> {
    check_settings(settings)?;
    if case.is_flight() && model == Model::Paper {
        return Err(SimError::Unsupported {
            case: case.name.clone(),
            why: "the paper form does not run a flight: its equations have no parallel-axis terms to carry a cover (docs/physics.md §11); run the coupled model, free flight or the reference".into(),
        });
    }
    // The case's IPS: its `[[case.ips]]` entries (masses, spring and damper factors).
    let scenario = &scenario.for_case(case);
    let releases: Vec<f64> = match model {
        Model::FreeFlight => Vec::new(),
        _ => case.release_times_s(scenario.ips.count),
    };
    let paper = model == Model::Paper;
    let run = Drive {
        scenario,
        case,
        releases: &releases,
        settings,
        keep,
        corotating: case.model == ModelKind::Expand
            && matches!(settings.method, Method::Radau5 { .. }),
    };
    match case.model {
        ModelKind::Unfold => {
            let mut sys = unfold::Unfold::new(scenario, paper);
            sys.latch = case.latch;
            run.go(sys, sink)
        }
        ModelKind::Expand => run.go(expand::Expand::new(scenario, paper), sink),
    }
}

struct Drive<'a> {
    scenario: &'a Scenario,
    case: &'a Case,
    releases: &'a [f64],
    settings: &'a Settings,
    keep: bool,
    /// Integrate in the satellite's frame (model E with the implicit method).
    corotating: bool,
}

impl Drive<'_> {
    fn run<S: record::Deploy>(
        &self,
        sys: &mut S,
        separations: &[f64],
        sink: &mut dyn FnMut(&[Sample]),
    ) -> Result<(Trajectory, usize, Stats), SimError> {
        record::run_case(
            sys,
            self.scenario,
            self.case,
            self.releases,
            separations,
            self.settings,
            self.keep,
            sink,
        )
    }

    fn go<S: Carrier>(
        &self,
        mut sys: S,
        sink: &mut dyn FnMut(&[Sample]),
    ) -> Result<(Trajectory, usize, Stats, Option<CoverRows>), SimError> {
        let (s, c) = (self.scenario, self.case);
        match &c.flight {
            Some(plan) => {
                let f = Flight::new(sys, Covers::of(s, c));
                let stops = &plan.separation_s;
                let (t, n, stats, f) = if self.corotating {
                    let mut w = Corotating::new(f, s.ips.count);
                    let (t, n, stats) = self.run(&mut w, stops, sink)?;
                    (t, n, stats, w.inner)
                } else {
                    let mut f = f;
                    let (t, n, stats) = self.run(&mut f, stops, sink)?;
                    (t, n, stats, f)
                };
                Ok((t, n, stats, Some((f.rows, f.separations))))
            }
            None if self.corotating => {
                let mut w = Corotating::new(sys, s.ips.count);
                let (t, n, stats) = self.run(&mut w, &[], sink)?;
                Ok((t, n, stats, None))
            }
            None => {
                let (t, n, stats) = self.run(&mut sys, &[], sink)?;
                Ok((t, n, stats, None))
            }
        }
    }
}

fn check_settings(settings: &Settings) -> Result<(), SimError> {
    let bad = |field, value: f64, why| SimError::BadSettings { field, value, why };
    match settings.method {
        Method::Rk4 { step_s } => {
            if !(step_s > 0.0 && step_s.is_finite()) {
                return Err(bad("step_s", step_s, "must be a positive finite step"));
            }
        }
        Method::Dopri5 {
            rtol,
            atol,
            max_step_s,
        }
        | Method::Radau5 {
            rtol,
            atol,
            max_step_s,
        } => {
            if !(rtol > 0.0 && rtol < 1.0) {
                return Err(bad("rtol", rtol, "must lie in (0, 1)"));
            }
            if !(atol > 0.0 && atol.is_finite()) {
                return Err(bad("atol", atol, "must be positive"));
            }
            if !(max_step_s > 0.0 && max_step_s.is_finite()) {
                return Err(bad("max_step_s", max_step_s, "must be positive"));
            }
        }
    }
    let b = &settings.budget;
    if b.max_steps == 0 {
        return Err(bad("max_steps", 0.0, "must be at least 1"));
    }
    if !(b.min_step_rel > 0.0 && b.min_step_rel < 1.0) {
        return Err(bad("min_step_rel", b.min_step_rel, "must lie in (0, 1)"));
    }
    Ok(())
}
