//! `compare` and `audit`: the verdict of `spinsat compare` and the conservation audit, on
//! trajectories from files, DataFrames or dicts of arrays.

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use spinsat_compare::{self as compare, Bars, Comparison, Status, Subject};

use crate::errors::{self, CompareError, SimulationError};
use crate::scenario::Scenario;
use crate::trajectory::{Input, View};

/// The goldens of the repository this package was built from (as `spinsat check`).
pub fn golden_dir() -> PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/golden")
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

/// The verdict of a trajectory against a reference, exactly as `spinsat compare` computes
/// it: `passed`, one `Line` per measure, `to_dict()` (the JSON of `--format json`),
/// `markdown` (the verdict table) and `report` (everything `spinsat compare` prints).
#[pyclass(module = "spinsat._spinsat", frozen, get_all)]
pub struct Verdict {
    /// Whether every judged measure is within its bar.
    passed: bool,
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
    /// The verdict table as markdown.
    markdown: String,
    /// The Table-2-style tables, the deviations and the verdict, as `spinsat compare` prints them.
    report: String,
    /// The verdict as JSON (`spinsat compare --format json`).
    json: String,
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

    fn __bool__(&self) -> bool {
        self.passed
    }

    fn __str__(&self) -> String {
        self.markdown.clone()
    }

    fn _repr_markdown_(&self) -> String {
        self.markdown.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "Verdict(case={:?}, {} vs {}: {})",
            self.case,
            self.subject,
            self.reference,
            if self.passed { "pass" } else { "FAIL" }
        )
    }
}

fn scenario_or_default(scenario: Option<&Scenario>) -> PyResult<std::borrow::Cow<'_, Scenario>> {
    Ok(match scenario {
        Some(s) => std::borrow::Cow::Borrowed(s),
        None => std::borrow::Cow::Owned(Scenario::embedded()?),
    })
}

impl Clone for Scenario {
    fn clone(&self) -> Scenario {
        Scenario {
            inner: self.inner.clone(),
            text: self.text.clone(),
            label: self.label.clone(),
            overrides: self.overrides.clone(),
            set_text: self.set_text.clone(),
            path: self.path.clone(),
        }
    }
}

/// The bars of `case`: its model's defaults, `tolerance` on every NRMSE, then each
/// `KEY=VALUE` (as `--tolerance` and `--bar`).
fn bars_of(
    model: spinsat_scenario::ModelKind,
    tolerance: Option<f64>,
    assignments: &[String],
) -> PyResult<Bars> {
    let mut bars = Bars::default_for(model);
    if let Some(x) = tolerance {
        bars.set_nrmse(x)
            .map_err(|e| errors::with_context::<CompareError>("tolerance", &e))?;
    }
    for a in assignments {
        bars.set_assignment(a).map_err(|e| errors::compare(&e))?;
    }
    Ok(bars)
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
/// as `spinsat compare A B [--case] [--tolerance] [--bar]…`.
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
) -> PyResult<Verdict> {
    let scenario = scenario_or_default(scenario)?;
    let s = &*scenario.inner;
    let a_in = Input::extract(trajectory)?;
    let a_view = a_in.view()?;
    let assignments = bar_texts(bars)?;
    let b_in = reference.map(Input::extract).transpose()?;
    let b_view = b_in.as_ref().map(Input::view).transpose()?;
    let a_label = a_in.label();
    let embedded = scenario.is_embedded_default();
    let case_arg = case.map(str::to_string);
    let work = move || -> PyResult<Verdict> {
        let (ta, ca) = a_view.read().map_err(|e| e.into_py())?;
        let a = Subject::with_columns(&a_label, &ta, ca);
        let mut golden_case = None;
        let (b_label, (tb, cb)) = match &b_view {
            Some(v) => (label_of(v), v.read().map_err(|e| e.into_py())?),
            None => {
                if !embedded {
                    return Err(PyErr::new::<CompareError, _>(
                        "reference: the goldens are of the embedded fixture without overrides; for this scenario give reference= (a CSV path, a DataFrame, or spinsat.run(case, model=\"reference\", scenario=...))",
                    ));
                }
                let c = match &case_arg {
                    Some(n) => s.case(n).map_err(|e| errors::scenario(&e))?,
                    None => compare::infer_case(s, &[a]).map_err(|e| errors::compare(&e))?,
                };
                golden_case = Some(c);
                let p = golden_dir().join("reference").join(format!("{}.csv", c.name));
                let v = View::Path(p.clone());
                let read = v.read().map_err(|e| e.into_py())?;
                (format!("fixtures/golden/reference/{}.csv", c.name), read)
            }
        };
        let b = Subject::with_columns(&b_label, &tb, cb);
        let c = match (&case_arg, golden_case) {
            (_, Some(c)) => c,
            (Some(n), None) => s.case(n).map_err(|e| errors::scenario(&e))?,
            (None, None) => compare::infer_case(s, &[a, b]).map_err(|e| errors::compare(&e))?,
        };
        let bars = bars_of(c.model, tolerance, &assignments)?;
        let ff = spinsat_newton_euler::simulate(
            s,
            c,
            spinsat_newton_euler::Model::FreeFlight,
            &spinsat_newton_euler::Settings::default(),
        )
        .map_err(|e| {
            errors::with_context::<SimulationError>(
                &format!("free flight of case `{}`", c.name),
                &e,
            )
        })?;
        let cmp = Comparison::new(s, c, &a, &b, &ff).map_err(|e| errors::compare(&e))?;
        let v = cmp.verdict(&bars).map_err(|e| errors::compare(&e))?;
        let mut report = format!("# {a_label} vs {b_label} (case `{}`)\n\n", c.name);
        report += &format!("## Disturbance (Table-2 style; reference = {b_label})\n\n");
        report += &compare::render_table(
            &cmp.disturbance_table().map_err(|e| errors::compare(&e))?,
            &a_label,
            &b_label,
        );
        report += "\n## Deviations from free flight\n\n";
        report += &compare::render_table(
            &cmp.deviation_table().map_err(|e| errors::compare(&e))?,
            &a_label,
            &b_label,
        );
        report += "\n## Verdict\n\n";
        let markdown = v.render_markdown();
        report += &markdown;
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
        Ok(Verdict {
            passed: v.passed(),
            case: v.case.clone(),
            model: v.model.as_str().into(),
            subject: v.subject.clone(),
            reference: v.reference.clone(),
            grid: v.grid.clone(),
            lines,
            not_checked: v.not_checked.clone(),
            markdown,
            report,
            json: v.to_json(),
        })
    };
    py.detach(work)
}

fn label_of(v: &View<'_>) -> String {
    match v {
        View::Path(p) => p.display().to_string(),
        View::Columns { label, .. } => label.clone(),
    }
}

/// The conservation audit of a trajectory: P, H, E and |q| recomputed from its body states
/// and the scenario's mass properties.
#[pyclass(module = "spinsat._spinsat", frozen, get_all)]
pub struct Audit {
    /// The case.
    case: String,
    /// Whether every check is within its tolerance.
    passed: bool,
    /// The measured quantities (SI units).
    values: std::collections::BTreeMap<String, f64>,
    /// Each check: (quantity, measured, limit, passed).
    checks: Vec<(String, f64, f64, bool)>,
    /// The audit as markdown (as the report gives it).
    markdown: String,
}

#[pymethods]
impl Audit {
    /// The audit as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("case", &self.case)?;
        d.set_item("passed", self.passed)?;
        d.set_item("values", self.values.clone())?;
        let checks: Vec<Bound<'py, PyDict>> = self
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

    fn __bool__(&self) -> bool {
        self.passed
    }

    fn __str__(&self) -> String {
        self.markdown.clone()
    }

    fn _repr_markdown_(&self) -> String {
        self.markdown.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "Audit(case={:?}: {})",
            self.case,
            if self.passed { "pass" } else { "FAIL" }
        )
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
) -> PyResult<Audit> {
    let scenario = scenario_or_default(scenario)?;
    let s = &*scenario.inner;
    let tol = match tolerances {
        "analytic" => compare::analytic_tolerances(),
        "reference" => compare::reference_tolerances(),
        other => {
            return Err(PyValueError::new_err(format!(
                "tolerances: `{other}` is not a set of tolerances; the sets are analytic, reference"
            )));
        }
    };
    let input = Input::extract(trajectory)?;
    let view = input.view()?;
    let label = input.label();
    let case_arg = case.map(str::to_string);
    py.detach(move || {
        let (t, cols) = view.read().map_err(|e| e.into_py())?;
        let c = match &case_arg {
            Some(n) => s.case(n).map_err(|e| errors::scenario(&e))?,
            None => compare::infer_case(s, &[Subject::with_columns(&label, &t, cols)])
                .map_err(|e| errors::compare(&e))?,
        };
        let a = compare::audit(s, c, &t).map_err(|e| errors::compare(&e))?;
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
        Ok(Audit {
            case: c.name.clone(),
            passed: checks.iter().all(|c| c.3),
            values,
            checks,
            markdown: compare::render_audit(&a, &tol),
        })
    })
}
