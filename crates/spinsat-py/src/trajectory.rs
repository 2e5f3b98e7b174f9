//! Trajectories between Rust and Python: a run's rows as one NumPy array per CSV column
//! (docs/format.md), and columns from Python (a DataFrame, a dict of arrays) read back
//! through the CSV reader itself, so a column that is missing, a value that is not finite
//! or a time that does not increase is refused with the message `spinsat compare` gives.

use std::path::PathBuf;

use anyhow::Context;

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use spinsat::judge::Input;
use spinsat_scenario::{Sample, Trajectory, csv_header};

use crate::errors::{IntoPy, TrajectoryError};
use crate::scenario::Scenario;

/// One vector per CSV column, filled row by row (the one copy of the rows).
pub(crate) struct ColumnBuffer {
    pub names: Vec<String>,
    pub data: Vec<Vec<f64>>,
}

impl ColumnBuffer {
    pub fn new(n_ips: usize, hinges: bool, rows: usize) -> ColumnBuffer {
        let names = csv_header(n_ips, hinges);
        let data = names.iter().map(|_| Vec::with_capacity(rows)).collect();
        ColumnBuffer { names, data }
    }

    pub fn push(&mut self, rows: &[Sample]) {
        for s in rows {
            let mut c = self.data.iter_mut();
            let mut put = |x: f64| {
                if let Some(col) = c.next() {
                    col.push(x);
                }
            };
            put(s.t_s);
            for b in &s.bodies {
                for x in [b.r_m.x, b.r_m.y, b.r_m.z, b.v_m_s.x, b.v_m_s.y, b.v_m_s.z] {
                    put(x);
                }
                for x in [b.q.w, b.q.i, b.q.j, b.q.k, b.w_rad_s.x, b.w_rad_s.y] {
                    put(x);
                }
                put(b.w_rad_s.z);
            }
            for h in &s.hinges {
                put(h.alpha_rad);
                put(h.alpha_dot_rad_s);
            }
            for x in [s.fd_n.x, s.fd_n.y, s.fd_n.z, s.md_n_m.x, s.md_n_m.y] {
                put(x);
            }
            put(s.md_n_m.z);
            put(s.e_spring_j);
        }
    }

    pub fn of(traj: &Trajectory) -> ColumnBuffer {
        let first = traj.samples.first();
        let mut b = ColumnBuffer::new(
            first.map_or(0, |s| s.bodies.len().saturating_sub(1)),
            first.is_some_and(|s| !s.hinges.is_empty()),
            traj.samples.len(),
        );
        b.push(&traj.samples);
        b
    }

    /// The columns as a dict of NumPy arrays, in CSV order; each vector becomes its
    /// array's buffer (no copy).
    pub fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        for (name, col) in self.names.into_iter().zip(self.data) {
            d.set_item(name, PyArray1::from_vec(py, col))?;
        }
        Ok(d)
    }
}

/// A trajectory handed over from Python: a CSV file, or named columns.
pub(crate) enum Given<'py> {
    /// A CSV file in the trajectory format.
    Path(PathBuf),
    /// Columns by name, with a label for messages (`DataFrame`, `dict`, `Trajectory`…).
    Columns {
        label: String,
        names: Vec<String>,
        arrays: Vec<PyReadonlyArray1<'py, f64>>,
    },
}

impl<'py> Given<'py> {
    /// From what the Python layer passes: a path (str or os.PathLike), or a tuple
    /// (label, {name: 1-D float64 array}).
    pub fn extract(obj: &Bound<'py, PyAny>) -> PyResult<Given<'py>> {
        if let Ok((label, d)) = obj.extract::<(String, Bound<'py, PyDict>)>() {
            let mut names = Vec::with_capacity(d.len());
            let mut arrays = Vec::with_capacity(d.len());
            for (k, v) in d.iter() {
                names.push(k.extract::<String>()?);
                arrays.push(v.extract::<PyReadonlyArray1<'py, f64>>().map_err(|_| {
                    PyValueError::new_err(format!(
                        "{label}: column `{}` is not a 1-D float64 array",
                        names.last().map_or("", String::as_str)
                    ))
                })?);
            }
            return Ok(Given::Columns {
                label,
                names,
                arrays,
            });
        }
        Ok(Given::Path(obj.extract::<PathBuf>()?))
    }

    /// Borrowed slices of the columns (for work without the GIL).
    pub fn view(&self) -> PyResult<View<'_>> {
        Ok(match self {
            Given::Path(p) => View::Path(p.clone()),
            Given::Columns {
                label,
                names,
                arrays,
            } => View::Columns {
                label: label.clone(),
                names: names.clone(),
                slices: arrays
                    .iter()
                    .zip(names)
                    .map(|(a, n)| {
                        a.as_slice().map_err(|_| {
                            PyValueError::new_err(format!(
                                "{label}: column `{n}` is not contiguous"
                            ))
                        })
                    })
                    .collect::<PyResult<Vec<_>>>()?,
            },
        })
    }
}

/// [`Given`] as plain data that can cross into a thread without the GIL.
pub(crate) enum View<'a> {
    Path(PathBuf),
    Columns {
        label: String,
        names: Vec<String>,
        slices: Vec<&'a [f64]>,
    },
}

impl View<'_> {
    /// The trajectory, read as `spinsat compare` reads a file: a path by the command
    /// line's reader, columns as the CSV text they make (each value the shortest decimal
    /// that reads back to the same f64: exact) by the same reader, so a missing column, a
    /// value that is not finite or a time that does not increase is refused with the
    /// command line's message.
    pub fn read(&self) -> PyResult<Input> {
        match self {
            View::Path(p) => Input::read(p).py(),
            View::Columns {
                label,
                names,
                slices,
            } => {
                let rows = slices.first().map_or(0, |s| s.len());
                for (n, s) in names.iter().zip(slices) {
                    if s.len() != rows {
                        return Err(TrajectoryError::new_err(format!(
                            "{label}: column `{n}` has {} rows, column `{}` has {rows}",
                            s.len(),
                            names[0]
                        )));
                    }
                }
                let mut csv = Vec::with_capacity(rows * names.len() * 20 + 1024);
                csv.extend_from_slice(names.join(",").as_bytes());
                csv.push(b'\n');
                let mut buf = ryu::Buffer::new();
                for i in 0..rows {
                    for (j, s) in slices.iter().enumerate() {
                        if j > 0 {
                            csv.push(b',');
                        }
                        let x = s[i];
                        if x.is_finite() {
                            csv.extend_from_slice(buf.format_finite(x).as_bytes());
                        } else {
                            csv.extend_from_slice(x.to_string().as_bytes());
                        }
                    }
                    csv.push(b'\n');
                }
                Input::from_csv(label, &csv).py()
            }
        }
    }
}

/// Case `case` of `s`, or (`None`) the one case `input` fits, as `spinsat summary` and
/// `spinsat compare` find it.
pub(crate) fn case_of<'s>(
    s: &'s spinsat_scenario::Scenario,
    case: Option<&str>,
    input: &Input,
) -> PyResult<&'s spinsat_scenario::Case> {
    match case {
        Some(n) => s.case(n).py(),
        None => spinsat_compare::infer_case(s, &[input.subject()]).py(),
    }
}

/// The model named `model`: `coupled`, `paper`, `free-flight` or `reference` (`None`).
pub(crate) fn model_of(model: &str) -> PyResult<Option<spinsat_newton_euler::Model>> {
    Ok(Some(match model {
        "coupled" => spinsat_newton_euler::Model::Coupled,
        "paper" => spinsat_newton_euler::Model::Paper,
        "free-flight" | "free_flight" => spinsat_newton_euler::Model::FreeFlight,
        "reference" => return Ok(None),
        other => {
            return Err(PyValueError::new_err(format!(
                "model: `{other}` is not a model; the models are coupled, paper, free-flight, reference"
            )));
        }
    }))
}

/// Run `case` with `model` and return its columns and the run's statistics. The work runs
/// without the GIL.
#[pyfunction]
#[pyo3(signature = (case, model, scenario=None, rtol=1e-12, rk4_step_s=None, max_steps=100_000_000, timeout_s=600.0, ref_dt_s=None, method=None))]
#[allow(clippy::too_many_arguments)]
pub fn run_columns<'py>(
    py: Python<'py>,
    case: &str,
    model: &str,
    scenario: Option<&Scenario>,
    rtol: f64,
    rk4_step_s: Option<f64>,
    max_steps: u64,
    timeout_s: f64,
    ref_dt_s: Option<f64>,
    method: Option<&str>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let scenario = Scenario::or_default(scenario)?;
    let c = scenario.case_ref(case)?;
    if c.is_flight() {
        return Err(PyValueError::new_err(format!(
            "case `{}` is a whole flight: run it with `spinsat run` (the Python package runs deployment cases)",
            c.name
        )));
    }
    let s = &*scenario.inner;
    let info = PyDict::new(py);
    info.set_item("case", &c.name)?;
    info.set_item("model", model)?;
    let start = std::time::Instant::now();
    let buffer = match model_of(model)? {
        None => {
            let settings =
                spinsat::setup::reference_settings(c, max_steps, timeout_s, ref_dt_s).py()?;
            let traj = py
                .detach(|| spinsat_rapier::simulate(s, c, &settings))
                .with_context(|| format!("reference model, case `{}`", c.name))
                .py()?;
            ColumnBuffer::of(&traj)
        }
        Some(m) => {
            let method = method
                .map(str::parse::<spinsat::setup::Integrator>)
                .transpose()
                .py()?;
            let settings = spinsat::setup::analytic_settings(
                c,
                method,
                Some(rtol),
                rk4_step_s,
                max_steps,
                timeout_s,
            )
            .py()?;
            let n_ips = s.ips.count;
            let hinges = c.model == spinsat_scenario::ModelKind::Unfold;
            let rows = (c.end_s / c.output_step_s) as usize + 2;
            let (buffer, result) = py.detach(|| {
                let mut b = ColumnBuffer::new(n_ips, hinges, rows.min(1 << 24));
                let r = spinsat_newton_euler::simulate_to_sink(s, c, m, &settings, &mut |rows| {
                    b.push(rows)
                });
                (b, r)
            });
            let (_, stats) = result
                .with_context(|| format!("{} model, case `{}`", m.as_str(), c.name))
                .py()?;
            info.set_item("steps", stats.steps)?;
            info.set_item("rejected", stats.rejected)?;
            info.set_item("evals", stats.evals)?;
            info.set_item("events", stats.events)?;
            info.set_item("max_quaternion_drift", stats.max_quaternion_drift)?;
            buffer
        }
    };
    info.set_item("wall_s", start.elapsed().as_secs_f64())?;
    Ok((buffer.into_dict(py)?, info))
}

/// The columns a trajectory read from a file holds (a minimal file has no IPS or hinge
/// columns).
pub(crate) fn held_columns<'py>(py: Python<'py>, input: &Input) -> PyResult<Bound<'py, PyDict>> {
    let names = input.columns.names();
    let b = ColumnBuffer::of(&input.trajectory);
    let d = PyDict::new(py);
    for (n, col) in b.names.into_iter().zip(b.data) {
        if names.contains(&n) {
            d.set_item(n, PyArray1::from_vec(py, col))?;
        }
    }
    Ok(d)
}

/// Read a trajectory CSV (docs/format.md; the optional column groups may be absent) into
/// columns.
#[pyfunction]
pub fn read_csv_columns(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let input = py.detach(|| Input::read(&path)).py()?;
    held_columns(py, &input)
}
