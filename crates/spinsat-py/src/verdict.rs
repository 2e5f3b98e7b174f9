//! `compare` and `audit`: the verdict of `spinsat compare` and the conservation audit, on
//! trajectories from files, DataFrames or dicts of arrays.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use spinsat::judge::{Input, Judged};
use spinsat_compare::Status;

use crate::errors::{CompareError, IntoPy};
use crate::scenario::Scenario;
use crate::trajectory::{Given, case_of, held_columns};

/// The reference goldens of the embedded fixture (fixtures/golden/reference), built into
/// the module so that the installed package judges against them wherever it runs.
const REFERENCE_GOLDENS: &[(&str, &[u8])] = &[
    (
        "unfold-te0.01",
        include_bytes!("../../../fixtures/golden/reference/unfold-te0.01.csv"),
    ),
    (
        "unfold-te0.4",
        include_bytes!("../../../fixtures/golden/reference/unfold-te0.4.csv"),
    ),
    (
        "unfold-stuck3",
        include_bytes!("../../../fixtures/golden/reference/unfold-stuck3.csv"),
    ),
    (
        "expand-te0.01",
        include_bytes!("../../../fixtures/golden/reference/expand-te0.01.csv"),
    ),
    (
        "expand-te0.08",
        include_bytes!("../../../fixtures/golden/reference/expand-te0.08.csv"),
    ),
    (
        "expand-late2",
        include_bytes!("../../../fixtures/golden/reference/expand-late2.csv"),
    ),
];

/// The reference golden of `case`, as a trajectory named by its path in the repository.
pub fn reference_golden(case: &str) -> PyResult<Input> {
    let (_, csv) = REFERENCE_GOLDENS
        .iter()
        .find(|(name, _)| *name == case)
        .ok_or_else(|| {
            CompareError::new_err(format!(
                "reference: no reference golden for case `{case}`; the goldens are of {}",
                REFERENCE_GOLDENS
                    .iter()
                    .map(|(n, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?;
    Input::from_csv(&format!("fixtures/golden/reference/{case}.csv"), csv).py()
}

/// The reference golden of `case` (built into the module) as columns.
#[pyfunction]
pub fn golden_columns<'py>(py: Python<'py>, case: &str) -> PyResult<Bound<'py, PyDict>> {
    held_columns(py, &reference_golden(case)?)
}

/// The names of the cases with a reference golden.
pub fn golden_cases() -> Vec<&'static str> {
    REFERENCE_GOLDENS.iter().map(|(n, _)| *n).collect()
}

/// One line of the verdict table: a measure, its value, its bar, pass or FAIL.
#[pyclass(module = "spinsat._spinsat", frozen, get_all)]
#[derive(Clone)]
pub struct Line {
    /// The measure's key, as `--bar KEY=VALUE` names it (`e-omega`, `fd`, `md`, `hinge-angle`, …).
    key: String,
    /// What it measures, in words.
    label: String,
    /// Its unit (`1` for a ratio).
    unit: String,
    /// The measured value (None: not computed).
    value: Option<f64>,
    /// The bar it is held to (None: shown, not judged).
    bar: Option<f64>,
    /// `pass`, `FAIL`, `shown` or `not computed`.
    verdict: String,
    /// Where and why.
    detail: String,
    /// Whether it is within its bar (True for lines that are not judged).
    passed: bool,
}

#[pymethods]
impl Line {
    fn __repr__(&self) -> String {
        format!(
            "Line({}: value={:?}, bar={:?}, {})",
            self.key, self.value, self.bar, self.verdict
        )
    }
}

/// What a verdict and an audit share: whether it passed, its table as markdown, and the
/// ways Python shows them (`bool(v)`, `str(v)`, a notebook's markdown).
#[pyclass(module = "spinsat._spinsat", frozen, subclass, get_all)]
pub struct Outcome {
    /// Whether every judged measure (every check) is within its bar.
    passed: bool,
    /// The table as markdown.
    markdown: String,
}

#[pymethods]
impl Outcome {
    fn __bool__(&self) -> bool {
        self.passed
    }

    fn __str__(&self) -> String {
        self.markdown.clone()
    }

    fn _repr_markdown_(&self) -> String {
        self.markdown.clone()
    }
}

impl Outcome {
    fn word(&self) -> &'static str {
        if self.passed { "pass" } else { "FAIL" }
    }
}

/// The verdict of a trajectory against a reference, exactly as `spinsat compare` computes
/// it: `passed`, one `Line` per measure, `to_dict()` (the JSON of `--format json`),
/// `markdown` (the verdict table) and `report` (everything `spinsat compare` prints).
#[pyclass(module = "spinsat._spinsat", frozen, extends = Outcome, get_all)]
pub struct Verdict {
    /// The case.
    case: String,
    /// `unfold` or `expand`.
    model: String,
    /// The trajectory under test.
    subject: String,
    /// The reference.
    reference: String,
    /// The rows compared on.
    grid: String,
    /// The lines of the table.
    lines: Vec<Line>,
    /// What was not checked, and why.
    not_checked: Vec<String>,
    /// The Table-2-style tables, the deviations and the verdict, as `spinsat compare` prints them.
    report: String,
    /// The verdict as JSON (`spinsat compare --format json`).
    json: String,
    /// The line `spinsat compare` prints on stderr when the verdict fails (`FAIL: fd =
    /// 1.234e-5 (bar 1e-6), …`); empty when it passes.
    failure: String,
}

#[pymethods]
impl Verdict {
    /// The verdict as a dict (the JSON of `spinsat compare --format json`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (&self.json,))
    }

    /// The lines over their bars.
    fn failures(&self) -> Vec<Line> {
        self.lines.iter().filter(|l| !l.passed).cloned().collect()
    }

    /// The line of measure `key`.
    fn line(&self, key: &str) -> PyResult<Line> {
        self.lines
            .iter()
            .find(|l| l.key == key)
            .cloned()
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "measure `{key}` is not in the verdict; its measures are {}",
                    self.lines
                        .iter()
                        .map(|l| l.key.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })
    }

    fn __repr__(slf: PyRef<'_, Self>) -> String {
        format!(
            "Verdict(case={:?}, {} vs {}: {})",
            slf.case,
            slf.subject,
            slf.reference,
            slf.as_super().word()
        )
    }
}

impl Verdict {
    fn of(j: Judged) -> PyClassInitializer<Verdict> {
        let v = j.verdict;
        let lines = v
            .lines
            .iter()
            .map(|l| Line {
                key: l.measure.key().into(),
                label: l.measure.label().into(),
                unit: l.measure.unit().into(),
                value: l.value,
                bar: l.bar,
                verdict: match l.status {
                    Status::Pass => "pass",
                    Status::Fail => "FAIL",
                    Status::Shown => "shown",
                    Status::NotComputed => "not computed",
                }
                .into(),
                detail: l.detail.clone(),
                passed: l.status != Status::Fail,
            })
            .collect();
        PyClassInitializer::from(Outcome {
            passed: v.passed(),
            markdown: v.render_markdown(),
        })
        .add_subclass(Verdict {
            case: j.case,
            model: v.model.as_str().into(),
            subject: v.subject.clone(),
            reference: v.reference.clone(),
            grid: v.grid.clone(),
            lines,
            not_checked: v.not_checked.clone(),
            report: j.report,
            json: v.to_json(),
            failure: if v.passed() {
                String::new()
            } else {
                spinsat::judge::failure_line(&v)
            },
        })
    }
}

/// `bars=` as `KEY=VALUE` texts: a dict {key: value} or an iterable of "KEY=VALUE".
fn bar_texts(bars: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(b) = bars else {
        return Ok(Vec::new());
    };
    if let Ok(d) = b.cast::<PyDict>() {
        return d
            .iter()
            .map(|(k, v)| Ok(format!("{}={}", k.extract::<String>()?, v.str()?)))
            .collect();
    }
    b.try_iter()?.map(|i| i?.extract::<String>()).collect()
}

/// Judge `trajectory` against `reference` (default: the reference golden of the case),
/// as `spinsat compare A B [--case] [--tolerance] [--bar]…`: the command line's own
/// function ([`spinsat::judge::judge`]), without the GIL.
#[pyfunction]
#[pyo3(signature = (trajectory, reference=None, case=None, bars=None, tolerance=None, scenario=None))]
pub fn compare(
    py: Python<'_>,
    trajectory: &Bound<'_, PyAny>,
    reference: Option<&Bound<'_, PyAny>>,
    case: Option<&str>,
    bars: Option<&Bound<'_, PyAny>>,
    tolerance: Option<f64>,
    scenario: Option<&Scenario>,
) -> PyResult<Py<Verdict>> {
    let scenario = Scenario::or_default(scenario)?;
    let s = &*scenario.inner;
    let a_in = Given::extract(trajectory)?;
    let a_view = a_in.view()?;
    let assignments = bar_texts(bars)?;
    let b_in = reference.map(Given::extract).transpose()?;
    let b_view = b_in.as_ref().map(Given::view).transpose()?;
    let embedded = scenario.is_embedded_default();
    let judged = py.detach(move || -> PyResult<Judged> {
        let a = a_view.read()?;
        let (b, case) = match &b_view {
            Some(v) => (v.read()?, case),
            None => {
                if !embedded {
                    return Err(CompareError::new_err(
                        "reference: the goldens are of the embedded fixture without overrides; for this scenario give reference= (a CSV path, a DataFrame, or spinsat.run(case, model=\"reference\", scenario=...))",
                    ));
                }
                let c = match case {
                    Some(n) => s.case(n).py()?,
                    None => spinsat_compare::infer_case(s, &[a.subject()]).py()?,
                };
                (reference_golden(&c.name)?, Some(c.name.as_str()))
            }
        };
        spinsat::judge::judge(s, &a, &b, case, tolerance, &assignments).py()
    })?;
    Py::new(py, Verdict::of(judged))
}

/// The conservation audit of a trajectory: P, H, E and |q| recomputed from its body states
/// and the scenario's mass properties.
#[pyclass(module = "spinsat._spinsat", frozen, extends = Outcome, get_all)]
pub struct Audit {
    /// The case.
    case: String,
    /// The measured quantities (SI units).
    values: std::collections::BTreeMap<String, f64>,
    /// Each check: (quantity, measured, limit, passed).
    checks: Vec<(String, f64, f64, bool)>,
}

#[pymethods]
impl Audit {
    /// The audit as a dict.
    fn to_dict<'py>(slf: PyRef<'py, Self>, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("case", &slf.case)?;
        d.set_item("passed", slf.as_super().passed)?;
        d.set_item("values", slf.values.clone())?;
        let checks: Vec<Bound<'py, PyDict>> = slf
            .checks
            .iter()
            .map(|(q, m, l, p)| {
                let c = PyDict::new(py);
                c.set_item("quantity", q)?;
                c.set_item("measured", m)?;
                c.set_item("limit", l)?;
                c.set_item("passed", p)?;
                Ok(c)
            })
            .collect::<PyResult<_>>()?;
        d.set_item("checks", checks)?;
        Ok(d)
    }

    fn __repr__(slf: PyRef<'_, Self>) -> String {
        format!("Audit(case={:?}: {})", slf.case, slf.as_super().word())
    }
}

/// Audit `trajectory` (every column of the format needed) of `case` (default: the one it
/// fits), held to the analytic models' tolerances or the reference's.
#[pyfunction]
#[pyo3(signature = (trajectory, case=None, tolerances="analytic", scenario=None))]
pub fn audit(
    py: Python<'_>,
    trajectory: &Bound<'_, PyAny>,
    case: Option<&str>,
    tolerances: &str,
    scenario: Option<&Scenario>,
) -> PyResult<Py<Audit>> {
    let scenario = Scenario::or_default(scenario)?;
    let s = &*scenario.inner;
    let tol = match tolerances {
        "analytic" => spinsat_compare::analytic_tolerances(),
        "reference" => spinsat_compare::reference_tolerances(),
        other => {
            return Err(PyValueError::new_err(format!(
                "tolerances: `{other}` is not a set of tolerances; the sets are analytic, reference"
            )));
        }
    };
    let given = Given::extract(trajectory)?;
    let view = given.view()?;
    py.detach(move || {
        let input = view.read()?;
        let c = case_of(s, case, &input)?;
        let a = spinsat_compare::audit(s, c, &input.trajectory).py()?;
        let checks: Vec<(String, f64, f64, bool)> = tol
            .iter()
            .map(|x| {
                let v = x.check(&a);
                (v.quantity(), v.measured, v.limit, v.pass)
            })
            .collect();
        let values = [
            ("momentum_drift_rel", a.momentum_drift_rel()),
            ("angular_momentum_drift_rel", a.angular_momentum_drift_rel()),
            ("energy_rise_rel", a.energy_rise_rel()),
            ("max_dp_n_s", a.max_dp_n_s),
            ("max_dh_n_m_s", a.max_dh_n_m_s),
            ("max_rise_j", a.max_rise_j),
            ("max_de_j", a.max_de_j),
            ("e0_j", a.e0_j),
            ("h0_norm_n_m_s", a.h0_n_m_s.norm()),
            ("max_q_norm_error", a.max_q_norm_error),
            ("max_spring_mismatch_j", a.max_spring_mismatch_j),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        Ok((
            Outcome {
                passed: checks.iter().all(|c| c.3),
                markdown: spinsat_compare::render_audit(&a, &tol),
            },
            Audit {
                case: c.name.clone(),
                values,
                checks,
            },
        ))
    })
    .and_then(|(outcome, audit)| Py::new(py, PyClassInitializer::from(outcome).add_subclass(audit)))
}
