//! The exceptions: one base, one subclass per kind of failure, each carrying the message
//! the CLI prints for the same error.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::{PyErr, PyResult};

create_exception!(
    spinsat,
    SpinsatError,
    PyException,
    "Base of every spinsat error; the message is the one `spinsat` prints."
);
create_exception!(
    spinsat,
    ScenarioError,
    SpinsatError,
    "A fixture, an override or a case that does not validate (the message names the file, the field path and the value)."
);
create_exception!(
    spinsat,
    TrajectoryError,
    SpinsatError,
    "A trajectory that cannot be read: a missing column, a cell that is not a number, time not increasing (the message names the source and the column)."
);
create_exception!(
    spinsat,
    SimulationError,
    SpinsatError,
    "A model run that did not finish: non-finite or diverging state, a spent budget (the message names the time and the body)."
);
create_exception!(
    spinsat,
    CompareError,
    SpinsatError,
    "A trajectory that is not one of the case, a bad bar, no reference (the message names the file or the measure)."
);
create_exception!(
    spinsat,
    StudyError,
    SpinsatError,
    "A sweep or Monte Carlo study that cannot start (the message names the parameter or the field)."
);

/// The exception of an error of the harness: the message is the CLI's (`error: {e:#}`,
/// the context and every cause), the class that of the first of its causes that is a
/// scenario, trajectory, comparison, simulation or study error.
pub fn py_err(e: &anyhow::Error) -> PyErr {
    classify(e).unwrap_or_else(|| SpinsatError::new_err(format!("{e:#}")))
}

/// The exception of the first typed cause of `e`, if any.
fn classify(e: &anyhow::Error) -> Option<PyErr> {
    let message = format!("{e:#}");
    for cause in e.chain() {
        if cause.is::<spinsat_scenario::ScenarioError>() {
            return Some(ScenarioError::new_err(message));
        }
        if cause.is::<spinsat_scenario::TrajectoryError>() {
            return Some(TrajectoryError::new_err(message));
        }
        if cause.is::<spinsat_compare::CompareError>() {
            return Some(CompareError::new_err(message));
        }
        if cause.is::<spinsat_newton_euler::SimError>()
            || cause.is::<spinsat_rapier::ReferenceError>()
        {
            return Some(SimulationError::new_err(message));
        }
        if cause.is::<spinsat_studies::montecarlo::StudyError>()
            || cause.is::<spinsat_studies::sweep::SweepError>()
            || cause.is::<spinsat_studies::AxisError>()
            || cause.is::<spinsat_studies::PathError>()
        {
            return Some(StudyError::new_err(message));
        }
    }
    None
}

/// `Result<T, anyhow::Error>` as a `PyResult`.
pub trait IntoPy<T> {
    /// The value, or the exception of the error.
    fn py(self) -> PyResult<T>;
}

impl<T, E: Into<anyhow::Error>> IntoPy<T> for Result<T, E> {
    fn py(self) -> PyResult<T> {
        self.map_err(|e| py_err(&e.into()))
    }
}

/// Reading a fixture: every error is a `ScenarioError` (a file that cannot be read too).
pub fn scenario_err(e: anyhow::Error) -> PyErr {
    classify(&e).unwrap_or_else(|| ScenarioError::new_err(format!("{e:#}")))
}
