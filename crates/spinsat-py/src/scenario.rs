//! `spinsat.Scenario`: the embedded fixture or a TOML file, with `--set` overrides, its
//! cases and its derived mass properties.

use std::borrow::Cow;
use std::path::PathBuf;
use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use spinsat::setup::Source;
use spinsat_scenario::{Case, ModelKind, Pose, Scenario as Inner};

use crate::errors::{self, IntoPy};

/// A validated scenario: the satellite, the IPS, the parameters of models U and E, the
/// cases (working conditions) and flights, the Monte Carlo dispersions.
///
/// `Scenario()` is the embedded default fixture (fixtures/paper.toml); `Scenario(path)`
/// reads a TOML file; `set={"unfold.damping_per_s": 6.5}` changes fields by the paths the
/// validation messages use, exactly as `--set PATH=VALUE` on the command line. A bad field
/// raises `ScenarioError` naming the file, the field path and the value.
#[pyclass(module = "spinsat._spinsat", frozen)]
#[derive(Clone)]
pub struct Scenario {
    pub(crate) inner: Arc<Inner>,
    pub(crate) source: Source,
    pub(crate) set_text: Vec<String>,
    pub(crate) from_file: bool,
}

impl Scenario {
    /// The embedded fixture without overrides.
    pub fn embedded() -> PyResult<Scenario> {
        Scenario::build(None, Vec::new())
    }

    /// The fixture at `path` (default: the embedded one) with the overrides `set_text`,
    /// read and validated by the command line's own functions.
    fn build(path: Option<PathBuf>, set_text: Vec<String>) -> PyResult<Scenario> {
        let source = Source::read(path.as_deref(), &set_text).map_err(errors::scenario_err)?;
        let inner = source.scenario().map_err(errors::scenario_err)?;
        Ok(Scenario {
            inner: Arc::new(inner),
            source,
            set_text,
            from_file: path.is_some(),
        })
    }

    /// `scenario`, or the embedded fixture.
    pub fn or_default(scenario: Option<&Scenario>) -> PyResult<Cow<'_, Scenario>> {
        Ok(match scenario {
            Some(s) => Cow::Borrowed(s),
            None => Cow::Owned(Scenario::embedded()?),
        })
    }

    /// Whether this is the embedded fixture without overrides (the goldens are of it).
    pub fn is_embedded_default(&self) -> bool {
        !self.from_file && self.set_text.is_empty()
    }

    /// The case or flight named `name`.
    pub fn case_ref(&self, name: &str) -> PyResult<&Case> {
        self.inner.case(name).py()
    }
}

/// One `--set` value from a Python object, in TOML syntax: bool, int, float, str, or a
/// list of them.
fn toml_value(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(b) = v.extract::<bool>() {
        return Ok(b.to_string());
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(i.to_string());
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(if x.is_nan() {
            "nan".into()
        } else if x.is_infinite() {
            if x > 0.0 { "inf".into() } else { "-inf".into() }
        } else {
            format!("{x:?}")
        });
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(s);
    }
    if let Ok(items) = v.try_iter() {
        let parts = items
            .map(|item| toml_value(&item?))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(format!("[{}]", parts.join(", ")));
    }
    Err(PyTypeError::new_err(format!(
        "set: a value must be a number, a bool, a string or a list of them, got {}",
        v.repr()?
    )))
}

/// `set=` as `PATH=VALUE` texts: a dict {path: value}, or an iterable of "PATH=VALUE".
fn set_texts(set: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(set) = set else {
        return Ok(Vec::new());
    };
    if let Ok(d) = set.cast::<PyDict>() {
        return d
            .iter()
            .map(|(k, v)| Ok(format!("{}={}", k.extract::<String>()?, toml_value(&v)?)))
            .collect();
    }
    if set.extract::<String>().is_ok() {
        return Err(PyTypeError::new_err(
            "set: give a dict {path: value} or a list of \"PATH=VALUE\" strings, not one string",
        ));
    }
    set.try_iter()?
        .map(|item| item?.extract::<String>())
        .collect()
}

pub(crate) fn vec3<'py>(py: Python<'py>, v: &Vector3<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, vec![v.x, v.y, v.z])
}

pub(crate) fn mat3<'py>(py: Python<'py>, m: &Matrix3<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = (0..3)
        .map(|i| (0..3).map(|j| m[(i, j)]).collect())
        .collect();
    PyArray2::from_vec2(py, &rows).map_err(|e| PyTypeError::new_err(e.to_string()))
}

fn case_dict<'py>(py: Python<'py>, s: &Inner, c: &Case) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", &c.name)?;
    d.set_item("model", c.model.as_str())?;
    d.set_item("flight", c.is_flight())?;
    d.set_item("interval_s", c.interval_s)?;
    d.set_item("end_s", c.end_s)?;
    d.set_item("output_step_s", c.output_step_s)?;
    d.set_item("event_step_s", c.event_step_s)?;
    d.set_item("event_window_s", c.event_window_s)?;
    d.set_item("latch", c.latch)?;
    d.set_item("release_times_s", c.release_times_s(s.ips.count))?;
    let ips = PyList::empty(py);
    for (k, i) in c.ips.iter().enumerate() {
        let e = PyDict::new(py);
        e.set_item("ips", k + 1)?;
        e.set_item("stuck", i.stuck)?;
        e.set_item("release_delay_s", i.release_delay_s)?;
        e.set_item("stiffness_scale", i.stiffness_scale)?;
        e.set_item("damping_scale", i.damping_scale)?;
        e.set_item("mass_kg", i.mass_kg)?;
        ips.append(e)?;
    }
    d.set_item("ips", ips)?;
    // The rows every model writes: the base grid, and the instants after every release
    // (the release itself, then every event step over the event window).
    let mut times = c.base_output_times_s();
    for t in c.release_times_s(s.ips.count) {
        if t.is_finite() && t <= c.end_s {
            times.extend(c.event_output_times_s(t));
        }
    }
    times.sort_by(f64::total_cmp);
    times.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * c.output_step_s);
    d.set_item("output_times_s", PyArray1::from_vec(py, times))?;
    Ok(d)
}

/// A dict of named numbers.
fn numbers<'py>(py: Python<'py>, items: &[(&str, f64)]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in items {
        d.set_item(*k, *v)?;
    }
    Ok(d)
}

fn mass_dict<'py>(
    py: Python<'py>,
    mass_kg: f64,
    inertia: &Matrix3<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("mass_kg", mass_kg)?;
    d.set_item("inertia_kg_m2", mat3(py, inertia)?)?;
    Ok(d)
}

#[pymethods]
impl Scenario {
    #[new]
    #[pyo3(signature = (fixture=None, *, set=None))]
    fn new(fixture: Option<PathBuf>, set: Option<&Bound<'_, PyAny>>) -> PyResult<Scenario> {
        Scenario::build(fixture, set_texts(set)?)
    }

    /// The file the fixture was read from, or the embedded fixture's name.
    #[getter]
    fn source(&self) -> &str {
        &self.source.label
    }

    /// The fixture's TOML text (before the overrides).
    #[getter]
    fn toml(&self) -> &str {
        &self.source.text
    }

    /// The overrides, as `PATH=VALUE` texts.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.set_text.clone()
    }

    /// Validation warnings (legal but unusual values).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.clone()
    }

    /// The names of the deployment cases (`[[case]]`), in fixture order.
    #[getter]
    fn cases(&self) -> Vec<String> {
        self.inner.cases.iter().map(|c| c.name.clone()).collect()
    }

    /// The names of the whole flights (`[[flight]]`).
    #[getter]
    fn flights(&self) -> Vec<String> {
        self.inner.flights.iter().map(|c| c.name.clone()).collect()
    }

    /// Case or flight `name` as a dict: model, interval, horizon, output step, release
    /// times, the per-IPS entries and `output_times_s` (the rows every model writes).
    fn case<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
        let c = self.case_ref(name)?;
        case_dict(py, &self.inner, c)
    }

    /// The validated parameters: satellite, ips, unfold, expand (SI units, radians).
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner;
        let d = PyDict::new(py);
        let sat = PyDict::new(py);
        sat.set_item("mass_kg", s.satellite.mass_kg)?;
        sat.set_item("radius_m", s.satellite.radius_m)?;
        sat.set_item("height_m", s.satellite.height_m)?;
        sat.set_item("inertia_kg_m2", mat3(py, &s.satellite.inertia_kg_m2)?)?;
        sat.set_item("position_m", vec3(py, &s.satellite.position_m))?;
        sat.set_item("velocity_m_s", vec3(py, &s.satellite.velocity_m_s))?;
        sat.set_item("euler_rad", s.satellite.euler_rad.to_vec())?;
        sat.set_item("omega0_rad_s", vec3(py, &s.satellite.omega0_rad_s))?;
        let q = s.satellite.attitude();
        sat.set_item("q0", vec![q.w, q.i, q.j, q.k])?;
        d.set_item("satellite", sat)?;
        let ips = PyDict::new(py);
        ips.set_item("count", s.ips.count)?;
        ips.set_item("mass_kg", s.ips.mass_kg)?;
        d.set_item("ips", ips)?;
        let u = &s.unfold;
        let un = numbers(
            py,
            &[
                ("hinge_radius_m", u.hinge_radius_m),
                ("pack_length_m", u.pack_length_m),
                ("pack_width_m", u.pack_width_m),
                ("pack_thickness_m", u.pack_thickness_m),
                ("com_lever_m", u.com_lever_m),
                ("stowed_angle_rad", u.stowed_angle_rad),
                ("stiffness_per_s2", u.stiffness_per_s2),
                ("damping_per_s", u.damping_per_s),
            ],
        )?;
        d.set_item("unfold", un)?;
        let e = &s.expand;
        let ex = numbers(
            py,
            &[
                ("sphere_radius_m", e.sphere_radius_m),
                ("stowed_radius_m", e.stowed_radius_m),
                ("anchor_radius_m", e.anchor_radius_m),
                ("tie_radius_m", e.tie_radius_m),
                ("tie_length_m", e.tie_length_m),
                ("stop_stiffness_n_per_m", e.stop_stiffness_n_per_m),
                ("stop_damping_n_s_per_m", e.stop_damping_n_s_per_m),
            ],
        )?;
        let rows = |m: &nalgebra::Matrix6<f64>| -> Vec<Vec<f64>> {
            (0..6)
                .map(|i| (0..6).map(|j| m[(i, j)]).collect())
                .collect()
        };
        ex.set_item(
            "stiffness",
            PyArray2::from_vec2(py, &rows(&e.stiffness))
                .map_err(|e| PyTypeError::new_err(e.to_string()))?,
        )?;
        ex.set_item(
            "damping",
            PyArray2::from_vec2(py, &rows(&e.damping))
                .map_err(|e| PyTypeError::new_err(e.to_string()))?,
        )?;
        d.set_item("expand", ex)?;
        Ok(d)
    }

    /// The derived mass properties (closed form, as `spinsat scenario show`): the
    /// satellite J0, the U pack (central, in B0 axes at α = 0, per IPS) and its hinge
    /// inertia I_h, the E IPS, and the composites stowed and deployed for U and E (mass,
    /// CoM in B0, inertia about the CoM in B0, spin-axis ratio J_x/J_t).
    fn mass_properties<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner;
        let d = PyDict::new(py);
        d.set_item(
            "satellite",
            mass_dict(py, s.satellite.mass_kg, &s.satellite.inertia_kg_m2)?,
        )?;
        let packs = PyList::empty(py);
        for k in 0..s.ips.count {
            let mp = s.unfold_pack_mass_properties(k);
            packs.append(mass_dict(py, mp.mass_kg, &mp.inertia_kg_m2)?)?;
        }
        d.set_item("unfold_packs", packs)?;
        d.set_item("unfold_hinge_inertia_kg_m2", s.unfold_hinge_inertia_kg_m2())?;
        let e = s.expand_ips_mass_properties();
        d.set_item("expand_ips", mass_dict(py, e.mass_kg, &e.inertia_kg_m2)?)?;
        let composites = PyDict::new(py);
        for (model, pose, key) in [
            (ModelKind::Unfold, Pose::Stowed, "unfold-stowed"),
            (ModelKind::Unfold, Pose::Deployed, "unfold-deployed"),
            (ModelKind::Expand, Pose::Stowed, "expand-stowed"),
            (ModelKind::Expand, Pose::Deployed, "expand-deployed"),
        ] {
            let (m, com, j) = s.composite(model, pose);
            let c = mass_dict(py, m, &j)?;
            c.set_item("com_m", vec3(py, &com))?;
            c.set_item("spin_axis_ratio", j[(0, 0)] / j[(1, 1)].max(j[(2, 2)]))?;
            composites.set_item(key, c)?;
        }
        d.set_item("composites", composites)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let set = if self.set_text.is_empty() {
            String::new()
        } else {
            format!(", set={:?}", self.set_text)
        };
        format!(
            "Scenario({:?}{set}: {} cases, {} flights)",
            self.source.label,
            self.inner.cases.len(),
            self.inner.flights.len()
        )
    }
}
