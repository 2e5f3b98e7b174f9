//! How the reference is computed ([`ReferenceSettings`], [`JointKind`]) and why it could
//! not be ([`ReferenceError`]).

/// How model U's hinges are built in rapier.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Reduced coordinates (`MultibodyJointSet`): exact hinge kinematics, the reference.
    #[default]
    Multibody,
    /// Maximal coordinates (`ImpulseJointSet`): a cross-check, less accurate (a spinning
    /// constrained assembly loses energy to the velocity projection).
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
    /// What the computation may spend before it is ended with an error.
    pub budget: RunBudget,
}

/// What one reference computation may spend: rapier steps per run, and wall-clock time
/// for all its runs. A valid but pathological fixture (event location that never ends,
/// a chattering stop) is ended with an error naming the time reached, never a hang.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunBudget {
    /// Most rapier steps of one run (event location included). The default cases take
    /// 2e5–8e5.
    pub max_steps: u64,
    /// Wall-clock limit of the whole computation, if any.
    pub timeout: Option<std::time::Duration>,
}

impl Default for RunBudget {
    /// 1e9 steps (hours of work), no wall-clock limit.
    fn default() -> RunBudget {
        RunBudget {
            max_steps: 1_000_000_000,
            timeout: None,
        }
    }
}

/// A [`RunBudget`] being spent: checked at every rapier step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Deadline {
    max_steps: u64,
    until: Option<std::time::Instant>,
}

impl Default for Deadline {
    fn default() -> Deadline {
        Deadline::start(&RunBudget::default())
    }
}

impl Deadline {
    /// Start spending `budget` now.
    pub fn start(budget: &RunBudget) -> Deadline {
        Deadline {
            max_steps: budget.max_steps,
            until: budget.timeout.map(|d| std::time::Instant::now() + d),
        }
    }

    /// A run has taken `steps` steps and reached `t_s`: an error once the budget is spent
    /// (the clock is read every 4096 steps).
    pub fn check(&self, steps: u64, t_s: f64) -> Result<(), ReferenceError> {
        if steps > self.max_steps {
            return Err(ReferenceError::Budget {
                t_s,
                what: format!(
                    "{steps} rapier steps, more than max_steps = {}",
                    self.max_steps
                ),
            });
        }
        if steps.is_multiple_of(4096)
            && let Some(until) = self.until
            && std::time::Instant::now() > until
        {
            return Err(ReferenceError::Budget {
                t_s,
                what: format!("the wall-clock limit after {steps} rapier steps of this run"),
            });
        }
        Ok(())
    }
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
            expand_dt_s: 1e-5,
            expand_pulse_refinement: 1000,
            expand_richardson: true,
            budget: RunBudget::default(),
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

    /// The same settings with both steps (`dt_s`, `expand_dt_s`) `factor` times smaller;
    /// the Richardson ratio, the pulse refinement, the substeps and the joints unchanged.
    pub fn refined(&self, factor: f64) -> Self {
        ReferenceSettings {
            dt_s: self.dt_s / factor,
            expand_dt_s: self.expand_dt_s / factor,
            ..self.clone()
        }
    }

    pub(crate) fn validate(&self) -> Result<(), ReferenceError> {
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
        if self.budget.max_steps == 0 {
            return Err(ReferenceError::BadSettings {
                field: "budget.max_steps",
                message: "must be at least 1".into(),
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
    /// The computation spent its budget ([`RunBudget`]).
    #[error("the reference spent its budget at t = {} s: {what}", spinsat_scenario::fmt::secs(*t_s))]
    Budget {
        /// Simulated time reached, s.
        t_s: f64,
        /// Which limit, and the work done.
        what: String,
    },
    /// A state became non-finite or ran away.
    #[error("the rapier run diverged at t = {} s: body `{body}`: {message}", spinsat_scenario::fmt::secs(*t_s))]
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
