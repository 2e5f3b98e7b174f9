//! # spinsat-py
//!
//! The extension module `spinsat._spinsat` of the Python package `spinsat` (PyO3, built by
//! maturin): the scenario, the models, the verdict of `spinsat compare`, the conservation
//! audit and the studies, on top of the crates' public APIs — glue only, like the CLI.
//! The pure-Python part (`python/spinsat`) wraps the columns this module returns into
//! NumPy, pandas and pyarrow and adds `spinsat.testing`.
//!
//! Every error is a Python exception whose message is the one the CLI prints (the crate's
//! error with its chain of causes): field paths, files, measures. Long work runs with the
//! GIL released.
#![warn(missing_docs)]

use pyo3::prelude::*;

mod errors;
mod scenario;
mod studies;
mod trajectory;
mod verdict;

pub use errors::{
    CompareError, ScenarioError, SimulationError, SpinsatError, StudyError, TrajectoryError,
};

/// The extension module.
#[pymodule]
fn _spinsat(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SpinsatError", py.get_type::<SpinsatError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("TrajectoryError", py.get_type::<TrajectoryError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("CompareError", py.get_type::<CompareError>())?;
    m.add("StudyError", py.get_type::<StudyError>())?;
    m.add("PAPER_FIXTURE_NAME", spinsat_scenario::PAPER_FIXTURE_NAME)?;
    m.add("PAPER_FIXTURE_TOML", spinsat_scenario::PAPER_FIXTURE_TOML)?;
    m.add("GOLDEN_CASES", verdict::golden_cases())?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<verdict::Outcome>()?;
    m.add_class::<verdict::Verdict>()?;
    m.add_class::<verdict::Line>()?;
    m.add_class::<verdict::Audit>()?;
    m.add_function(wrap_pyfunction!(trajectory::run_columns, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory::read_csv_columns, m)?)?;
    m.add_function(wrap_pyfunction!(verdict::compare, m)?)?;
    m.add_function(wrap_pyfunction!(verdict::golden_columns, m)?)?;
    m.add_function(wrap_pyfunction!(verdict::audit, m)?)?;
    m.add_function(wrap_pyfunction!(studies::montecarlo_columns, m)?)?;
    m.add_function(wrap_pyfunction!(studies::sweep_columns, m)?)?;
    m.add_function(wrap_pyfunction!(studies::metrics_columns, m)?)?;
    Ok(())
}
