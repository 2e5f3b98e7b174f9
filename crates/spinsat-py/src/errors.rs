//! The exceptions: one base, one subclass per kind of failure, each carrying the message
//! the CLI prints for the same error.

use pyo3::PyErr;
use pyo3::create_exception;
use pyo3::exceptions::PyException;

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

/// The error and its causes, as the CLI prints them (`{:#}`): each cause not already
/// spelled out by the message before it, after a colon.
pub fn chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut s = e.to_string();
    let mut cur = e.source();
    while let Some(c) = cur {
        let t = c.to_string();
        if !s.contains(&t) {
            s.push_str(": ");
            s.push_str(&t);
        }
        cur = c.source();
    }
    s
}

/// `context: error` as the given exception.
pub fn with_context<E: pyo3::PyTypeInfo>(
    context: &str,
    e: &(dyn std::error::Error + 'static),
) -> PyErr {
    if context.is_empty() {
        PyErr::new::<E, _>(chain(e))
    } else {
        PyErr::new::<E, _>(format!("{context}: {}", chain(e)))
    }
}

/// The exception of an error of the scenario crate.
pub fn scenario(e: &spinsat_scenario::ScenarioError) -> PyErr {
    with_context::<ScenarioError>("", e)
}

/// The exception of an error reading a trajectory.
pub fn trajectory(e: &spinsat_scenario::TrajectoryError) -> PyErr {
    with_context::<TrajectoryError>("", e)
}

/// The exception of an error of the comparison crate.
pub fn compare(e: &spinsat_compare::CompareError) -> PyErr {
    with_context::<CompareError>("", e)
}
