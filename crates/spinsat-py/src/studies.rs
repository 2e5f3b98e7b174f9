//! Monte Carlo, sweeps and the per-run metrics, as columns the Python layer turns into
//! DataFrames. The runs go in parallel (rayon) without the GIL.

use anyhow::Context;
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use spinsat_studies::montecarlo::Study;
use spinsat_studies::{Axis, Engine, Fixture, METRICS, SweepSpec};

use crate::errors::{IntoPy, StudyError};
use crate::scenario::Scenario;
use crate::trajectory::{Given, case_of};

/// The engine of `model` (`coupled`, `paper`, `reference`), as the study commands make it.
fn engine(model: &str, rtol: Option<f64>, timeout_s: f64) -> PyResult<Engine> {
    let model = match model {
        "coupled" => Some(spinsat_newton_euler::Model::Coupled),
        "paper" => Some(spinsat_newton_euler::Model::Paper),
        "reference" => None,
        other => {
            return Err(PyValueError::new_err(format!(
                "model: `{other}` is not a study model; they are coupled, paper, reference"
            )));
        }
    };
    spinsat::setup::study_engine(model, rtol, timeout_s).py()
}

/// The study fixture of a scenario: its text with its overrides written in.
fn fixture(s: &Scenario) -> PyResult<Fixture> {
    s.source.study_fixture().py()
}

fn opt_array(py: Python<'_>, v: Vec<Option<f64>>) -> Bound<'_, PyArray1<f64>> {
    PyArray1::from_vec(py, v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// A Monte Carlo study of `case`: `runs` runs drawing the fixture's `[[dispersion]]`
/// set, run i's draws depending only on (seed, i). The columns of `runs.parquet`.
#[pyfunction]
#[pyo3(signature = (case, runs, seed=1, model="coupled", scenario=None, rtol=None, timeout_s=600.0, max_hours=spinsat_studies::size::DEFAULT_MAX_HOURS))]
#[allow(clippy::too_many_arguments)]
pub fn montecarlo_columns<'py>(
    py: Python<'py>,
    case: &str,
    runs: u64,
    seed: u64,
    model: &str,
    scenario: Option<&Scenario>,
    rtol: Option<f64>,
    timeout_s: f64,
    max_hours: f64,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    let scenario = Scenario::or_default(scenario)?;
    let f = fixture(&scenario)?;
    let study = Study::new(&f, case, engine(model, rtol, timeout_s)?, seed, runs).py()?;
    py.detach(|| {
        spinsat::setup::check_wall(
            &f,
            case,
            &study.engine,
            runs,
            max_hours,
            &format!("runs={runs}"),
        )
    })
    .py()?;
    let rows = py.detach(|| {
        let mut rows = Vec::with_capacity(runs.min(1 << 20) as usize);
        study
            .run_range(
                0,
                runs,
                &mut |r| {
                    rows.push(r);
                    Ok(())
                },
                &|_| {},
            )
            .map(|()| rows)
    });
    let rows = rows.py()?;
    let d = PyDict::new(py);
    d.set_item(
        "run",
        PyArray1::from_vec(py, rows.iter().map(|r| r.run).collect()),
    )?;
    d.set_item(
        "seed",
        PyArray1::from_vec(py, rows.iter().map(|r| r.seed).collect()),
    )?;
    for (j, name) in study.info.columns.iter().enumerate() {
        d.set_item(
            name,
            opt_array(py, rows.iter().map(|r| r.applied[j]).collect()),
        )?;
    }
    for (j, m) in METRICS.iter().enumerate() {
        d.set_item(
            m.key,
            opt_array(py, rows.iter().map(|r| r.metrics[j]).collect()),
        )?;
    }
    d.set_item(
        "status",
        rows.iter().map(|r| r.status.as_str()).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "error",
        rows.iter().map(|r| r.error.clone()).collect::<Vec<_>>(),
    )?;
    let info = serde_json_text(&study);
    Ok((d, info))
}

/// The study's description (as written into the table's metadata).
fn serde_json_text(study: &Study) -> String {
    study
        .metadata(None)
        .into_iter()
        .next()
        .map(|(_, v)| v)
        .unwrap_or_default()
}

/// A sweep of `case` over one or two axes `PATH=FROM:TO:N`, the nominal fixture last: the
/// columns of `sweep.csv`.
#[pyfunction]
#[pyo3(signature = (case, params, model="coupled", scenario=None, rtol=None, timeout_s=600.0, max_hours=spinsat_studies::size::DEFAULT_MAX_HOURS))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_columns<'py>(
    py: Python<'py>,
    case: &str,
    params: Vec<String>,
    model: &str,
    scenario: Option<&Scenario>,
    rtol: Option<f64>,
    timeout_s: f64,
    max_hours: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario = Scenario::or_default(scenario)?;
    let f = fixture(&scenario)?;
    let axes = params
        .iter()
        .map(|p| Axis::parse(p))
        .collect::<Result<Vec<_>, _>>()
        .py()?;
    let nominal = axes
        .iter()
        .map(|a| f.number(&a.path))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| StudyError::new_err(format!("--param {e}")))?;
    let spec = SweepSpec {
        fixture: f,
        case: case.into(),
        axes,
        engine: engine(model, rtol, timeout_s)?,
        extra: vec![("nominal".into(), nominal)],
    };
    let points = spec.axes.iter().map(|a| a.n).product::<usize>() + spec.extra.len();
    let what = params
        .iter()
        .map(|p| format!("--param {p}"))
        .collect::<Vec<_>>()
        .join(" ");
    let result = py
        .detach(|| {
            spinsat::setup::check_wall(
                &spec.fixture,
                &spec.case,
                &spec.engine,
                points as u64,
                max_hours,
                &format!("{what} ({points} points)"),
            )?;
            Ok::<_, anyhow::Error>(spinsat_studies::sweep::run(&spec, &|_, _| {})?)
        })
        .py()?;
    let points: Vec<(String, &spinsat_studies::Point)> = result
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| (i.to_string(), p))
        .chain(result.extra.iter().map(|(l, p)| (l.clone(), p)))
        .collect();
    let d = PyDict::new(py);
    d.set_item(
        "point",
        points.iter().map(|(l, _)| l.clone()).collect::<Vec<_>>(),
    )?;
    for (j, a) in result.axes.iter().enumerate() {
        d.set_item(
            &a.path,
            PyArray1::from_vec(py, points.iter().map(|(_, p)| p.values[j]).collect()),
        )?;
    }
    for (j, m) in METRICS.iter().enumerate() {
        d.set_item(
            m.key,
            opt_array(
                py,
                points
                    .iter()
                    .map(|(_, p)| p.outcome.as_ref().ok().and_then(|m| m.values()[j]))
                    .collect(),
            ),
        )?;
    }
    d.set_item(
        "status",
        points
            .iter()
            .map(|(_, p)| if p.outcome.is_ok() { "ok" } else { "failed" })
            .collect::<Vec<_>>(),
    )?;
    d.set_item(
        "error",
        points
            .iter()
            .map(|(_, p)| p.outcome.as_ref().err().cloned())
            .collect::<Vec<_>>(),
    )?;
    Ok(d)
}

/// The per-run metrics of a trajectory (`spinsat summary`): {key: value}.
#[pyfunction]
#[pyo3(signature = (trajectory, case=None, scenario=None))]
pub fn metrics_columns<'py>(
    py: Python<'py>,
    trajectory: &Bound<'py, PyAny>,
    case: Option<&str>,
    scenario: Option<&Scenario>,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario = Scenario::or_default(scenario)?;
    let s = &*scenario.inner;
    let given = Given::extract(trajectory)?;
    let view = given.view()?;
    let m = py.detach(|| -> PyResult<_> {
        let input = view.read()?;
        let c = case_of(s, case, &input)?;
        spinsat_studies::metrics::of_samples(s, c, &input.trajectory.samples)
            .with_context(|| format!("{}, case `{}`", input.name, c.name))
            .py()
    })?;
    let d = PyDict::new(py);
    for (def, v) in METRICS.iter().zip(m.values()) {
        d.set_item(def.key, v)?;
    }
    Ok(d)
}
