//! What a command is given, made into what the crates take: the fixture with its `--set`
//! overrides, the models' settings, the studies' engine and their size check. Shared by
//! the command line and the Python package (crates/spinsat-py), so both accept and
//! refuse the same input with the same messages.

use std::path::Path;
use std::time::Duration;

use anyhow::{Context, Result};
use spinsat_scenario::{Case, ModelKind, Override, PAPER_FIXTURE_NAME, PAPER_FIXTURE_TOML};
use spinsat_studies::{Engine, Fixture};

/// A fixture as given: its TOML text (a file's, or the embedded fixtures/paper.toml), its
/// label in messages, and the `--set PATH=VALUE` overrides, parsed.
#[derive(Clone, Debug)]
pub struct Source {
    /// The TOML text, before the overrides.
    pub text: String,
    /// The file's path, or the embedded fixture's name.
    pub label: String,
    /// The overrides, in the order given.
    pub overrides: Vec<Override>,
}

impl Source {
    /// The fixture at `path` (default: the embedded one) with the overrides `set`.
    pub fn read(path: Option<&Path>, set: &[String]) -> Result<Source> {
        let overrides = set
            .iter()
            .map(|t| Override::parse(t))
            .collect::<Result<Vec<_>, _>>()?;
        let (text, label) = match path {
            Some(p) => (
                std::fs::read_to_string(p)
                    .with_context(|| format!("{}: cannot read the fixture", p.display()))?,
                p.display().to_string(),
            ),
            None => (
                PAPER_FIXTURE_TOML.to_string(),
                PAPER_FIXTURE_NAME.to_string(),
            ),
        };
        Ok(Source {
            text,
            label,
            overrides,
        })
    }

    /// The validated scenario.
    pub fn scenario(&self) -> Result<spinsat_scenario::Scenario> {
        Ok(spinsat_scenario::Scenario::from_toml_str_with(
            &self.text,
            &self.label,
            &self.overrides,
        )?)
    }

    /// The fixture as the studies take it (the overrides written into its text).
    pub fn study_fixture(&self) -> Result<Fixture> {
        Ok(Fixture::new(&self.text, &self.label, &self.overrides)?)
    }
}

/// `--timeout S` as a duration (positive, finite).
pub fn timeout(s: f64) -> Result<Duration> {
    if !(s > 0.0 && s.is_finite()) {
        anyhow::bail!("--timeout must be a positive number of seconds, got {s}");
    }
    Ok(Duration::from_secs_f64(s))
}

/// The adaptive integrator of the analytic models, as `spinsat run --method` names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// Dormand–Prince 5(4), explicit, in inertial coordinates.
    Dopri5,
    /// Radau IIA of order 5, implicit, model E in the satellite's frame.
    Radau5,
}

impl std::str::FromStr for Integrator {
    type Err = anyhow::Error;
    fn from_str(s: &str) -> Result<Integrator> {
        match s {
            "dopri5" => Ok(Integrator::Dopri5),
            "radau5" => Ok(Integrator::Radau5),
            _ => anyhow::bail!("method `{s}`: expected dopri5 or radau5"),
        }
    }
}

/// The analytic models' settings of `spinsat run` for `case`: the case's default method
/// (`Settings::default_for`: Radau IIA for a model-E flight, Dormand–Prince otherwise)
/// or `method`, at `rtol` (default 1e-12; atol = rtol/10), or fixed-step RK4 at
/// `rk4_step_s`; at most `max_steps` steps and `timeout_s` seconds.
pub fn analytic_settings(
    case: &Case,
    method: Option<Integrator>,
    rtol: Option<f64>,
    rk4_step_s: Option<f64>,
    max_steps: u64,
    timeout_s: f64,
) -> Result<spinsat_newton_euler::Settings> {
    use spinsat_newton_euler::{Method, Settings};
    let default = Settings::default_for(case);
    let rtol = rtol.unwrap_or(default.method.rtol().unwrap_or(1e-12));
    let method = method.unwrap_or(match default.method {
        Method::Radau5 { .. } => Integrator::Radau5,
        _ => Integrator::Dopri5,
    });
    let mut settings = match (rk4_step_s, method) {
        (Some(h), _) => Settings::rk4(h),
        (None, Integrator::Dopri5) => Settings::adaptive(rtol, rtol * 0.1),
        (None, Integrator::Radau5) => Settings::implicit(rtol, rtol * 0.1),
    };
    settings.budget.max_steps = max_steps;
    settings.budget.timeout = Some(timeout(timeout_s)?);
    Ok(settings)
}

/// The reference's settings of `spinsat run` for `case`: its defaults, the budget, and
/// `ref_dt_s` as the finer step of the case's model.
pub fn reference_settings(
    case: &Case,
    max_steps: u64,
    timeout_s: f64,
    ref_dt_s: Option<f64>,
) -> Result<spinsat_rapier::ReferenceSettings> {
    let mut settings = spinsat_rapier::ReferenceSettings {
        budget: spinsat_rapier::RunBudget {
            max_steps,
            timeout: Some(timeout(timeout_s)?),
        },
        ..Default::default()
    };
    if let Some(dt) = ref_dt_s {
        match case.model {
            ModelKind::Unfold => settings.dt_s = dt,
            ModelKind::Expand => settings.expand_dt_s = dt,
        }
    }
    Ok(settings)
}

/// The engine of a study: the analytic `model` (`None`: the rapier reference) at `rtol`
/// (default: the accuracy targets), each run within `timeout_s` seconds.
pub fn study_engine(
    model: Option<spinsat_newton_euler::Model>,
    rtol: Option<f64>,
    timeout_s: f64,
) -> Result<Engine> {
    let t = Some(timeout(timeout_s)?);
    Ok(match model {
        Some(m) => Engine::Analytic {
            model: m,
            settings: rtol.map(|r| spinsat_newton_euler::Settings::adaptive(r, 0.1 * r)),
            budget: Some(spinsat_newton_euler::Budget {
                timeout: t,
                ..Default::default()
            }),
        },
        None => Engine::Reference(spinsat_rapier::ReferenceSettings {
            budget: spinsat_rapier::RunBudget {
                timeout: t,
                ..Default::default()
            },
            ..Default::default()
        }),
    })
}

/// Refuse `runs` runs of `case` whose estimated wall time exceeds `max_hours` (the nominal
/// run timed when there are more runs than threads; fewer take about one run, which
/// `--timeout` bounds). `what` names the study in the message (`--runs 1000`).
pub fn check_wall(
    f: &Fixture,
    case: &str,
    engine: &Engine,
    runs: u64,
    max_hours: f64,
    what: &str,
) -> Result<()> {
    spinsat_studies::size::check_max_hours(max_hours)?;
    let threads = rayon::current_num_threads();
    if runs as usize <= threads {
        return Ok(());
    }
    let scenario = f.scenario(&[])?;
    let c = scenario.case(case)?;
    let pilot = spinsat_studies::size::pilot_s(&scenario, c, engine);
    spinsat_studies::size::WallEstimate::new(runs, threads, pilot).check(max_hours, what)?;
    Ok(())
}
