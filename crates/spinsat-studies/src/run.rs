//! One run of a study: a scenario and case through a model, to its metrics, without
//! keeping the trajectory.

use spinsat_newton_euler::{Budget, Model, Settings};
use spinsat_rapier::ReferenceSettings;
use spinsat_scenario::{Case, ModelKind, Scenario};

use crate::metrics::{Accumulator, MetricsError, RunMetrics};

/// Which model a study runs, with its settings.
#[derive(Clone, Debug, PartialEq)]
pub enum Engine {
    /// An analytic model (coupled or paper) at the given integration settings.
    Analytic {
        /// The formulation.
        model: Model,
        /// Integration settings; `None`: [`target_settings`] of the case's model.
        settings: Option<Settings>,
        /// What one run may spend (replaces the settings' budget), if given.
        budget: Option<Budget>,
    },
    /// The rapier reference at the given settings (seconds per run).
    Reference(ReferenceSettings),
}

impl Engine {
    /// An analytic model at the target tolerances ([`target_settings`]).
    pub fn analytic(model: Model) -> Engine {
        Engine::Analytic {
            model,
            settings: None,
            budget: None,
        }
    }

    /// The name used on the command line and in tables.
    pub fn name(&self) -> &'static str {
        match self {
            Engine::Analytic { model, .. } => model.as_str(),
            Engine::Reference(_) => "reference",
        }
    }

    /// The integration settings text for a table's description.
    pub fn settings_text(&self, kind: ModelKind) -> String {
        match self {
            Engine::Analytic { settings, .. } => {
                match settings.unwrap_or_else(|| target_settings(kind)).method {
                    spinsat_newton_euler::Method::Dopri5 { rtol, atol, .. } => {
                        format!("Dormand–Prince 5(4), rtol {rtol:e}, atol {atol:e}")
                    }
                    spinsat_newton_euler::Method::Rk4 { step_s } => {
                        format!("RK4, step {step_s:e} s")
                    }
                    m @ spinsat_newton_euler::Method::Radau5 { .. } => m.describe(),
                }
            }
            Engine::Reference(r) => format!(
                "rapier reference, steps {:e} s (U) / {:e} s (E), Richardson ratio {}",
                r.dt_s, r.expand_dt_s, r.richardson_ratio
            ),
        }
    }
}

/// The loosest tolerances that keep the accuracy targets (docs/performance.md): model U
/// rtol 1e-10, model E rtol 1e-7, atol a tenth of rtol. A run costs about 4 ms (U, 2 s)
/// and 30 ms (E, 0.5 s) at them.
pub fn target_settings(kind: ModelKind) -> Settings {
    match kind {
        ModelKind::Unfold => Settings::adaptive(1e-10, 1e-11),
        ModelKind::Expand => Settings::adaptive(1e-7, 1e-8),
    }
}

/// Why a run has no metrics.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The analytic model failed (diverged, spent its budget, …).
    #[error("{model} model: {source}")]
    Analytic {
        /// `coupled` or `paper`.
        model: &'static str,
        /// The model's error.
        source: spinsat_newton_euler::SimError,
    },
    /// The reference failed.
    #[error("reference: {0}")]
    Reference(String),
    /// The rows could not be summarised.
    #[error(transparent)]
    Metrics(#[from] MetricsError),
}

/// Run `case` of `scenario` with `engine` and return its metrics. The analytic models
/// stream their rows into the accumulator (memory stays bounded whatever the horizon);
/// the reference returns its trajectory, which is summarised and dropped.
pub fn run_metrics(
    scenario: &Scenario,
    case: &Case,
    engine: &Engine,
) -> Result<RunMetrics, RunError> {
    match engine {
        Engine::Analytic {
            model,
            settings,
            budget,
        } => {
            let mut settings = settings.unwrap_or_else(|| target_settings(case.model));
            if let Some(b) = budget {
                settings.budget = *b;
            }
            let mut acc = Accumulator::new(scenario, case);
            spinsat_newton_euler::simulate_to_sink(
                scenario,
                case,
                *model,
                &settings,
                &mut |rows| acc.push(rows),
            )
            .map_err(|source| RunError::Analytic {
                model: model.as_str(),
                source,
            })?;
            Ok(acc.finish()?)
        }
        Engine::Reference(settings) => {
            let traj = spinsat_rapier::simulate(scenario, case, settings)
                .map_err(|e| RunError::Reference(e.to_string()))?;
            Ok(crate::metrics::of_samples(scenario, case, &traj.samples)?)
        }
    }
}
