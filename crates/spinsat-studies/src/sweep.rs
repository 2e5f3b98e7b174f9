//! Parameter sweeps: one case run at every point of a 1-D or 2-D grid of fixture fields,
//! each point validated like a fixture, the points in parallel (rayon).

use rayon::prelude::*;
use spinsat_scenario::{Override, Scenario};

use crate::fixture::Fixture;
use crate::grid::{Axis, points};
use crate::metrics::{METRICS, RunMetrics};
use crate::run::{Engine, run_metrics};

/// What to sweep.
#[derive(Clone, Debug)]
pub struct SweepSpec {
    /// The fixture every point starts from.
    pub fixture: Fixture,
    /// The case run at every point.
    pub case: String,
    /// One or two axes.
    pub axes: Vec<Axis>,
    /// The model.
    pub engine: Engine,
    /// Points run besides the grid, each with a label (the nominal fixture, the paper's
    /// choices), one value per axis.
    pub extra: Vec<(String, Vec<f64>)>,
}

/// Why a sweep cannot start.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A bad axis, or a point whose fixture does not validate.
    #[error("{0}")]
    Invalid(String),
}

/// One point's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// The value of each axis.
    pub values: Vec<f64>,
    /// Its metrics, or the error that ended the run.
    pub outcome: Result<RunMetrics, String>,
}

/// The result of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// The case.
    pub case: String,
    /// The axes.
    pub axes: Vec<Axis>,
    /// `coupled`, `paper` or `reference`.
    pub model: String,
    /// The integration settings, in words.
    pub settings: String,
    /// The grid points, first axis outermost.
    pub points: Vec<Point>,
    /// The extra points with their labels.
    pub extra: Vec<(String, Point)>,
    /// Validation warnings of the points' fixtures, each once.
    pub warnings: Vec<String>,
}

fn overrides(axes: &[Axis], values: &[f64]) -> Vec<Override> {
    axes.iter()
        .zip(values)
        .map(|(a, v)| Override::number(a.path.clone(), *v))
        .collect()
}

fn describe(axes: &[Axis], values: &[f64]) -> String {
    axes.iter()
        .zip(values)
        .map(|(a, v)| format!("{} = {v}", a.path))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The scenario of one point, validated (the error names the axes, the point and the
/// field at fault).
fn scenario_at(spec: &SweepSpec, values: &[f64]) -> Result<Scenario, SweepError> {
    let s = spec
        .fixture
        .scenario(&overrides(&spec.axes, values))
        .map_err(|e| {
            SweepError::Invalid(format!(
                "--param {}: at {}: {e}",
                spec.axes
                    .iter()
                    .map(Axis::text)
                    .collect::<Vec<_>>()
                    .join(" --param "),
                describe(&spec.axes, values)
            ))
        })?;
    s.case(&spec.case)
        .map_err(|e| SweepError::Invalid(e.to_string()))?;
    Ok(s)
}

/// Check the axes name numeric fields, and that every point's fixture validates; return
/// the grid and the validation warnings (each once).
pub fn validate(spec: &SweepSpec) -> Result<(Vec<Vec<f64>>, Vec<String>), SweepError> {
    if spec.axes.is_empty() || spec.axes.len() > 2 {
        return Err(SweepError::Invalid(format!(
            "a sweep has one or two --param axes, got {}",
            spec.axes.len()
        )));
    }
    if spec.axes.len() == 2 && spec.axes[0].path == spec.axes[1].path {
        return Err(SweepError::Invalid(format!(
            "--param {} is given twice",
            spec.axes[0].path
        )));
    }
    for a in &spec.axes {
        spec.fixture
            .number(&a.path)
            .map_err(|e| SweepError::Invalid(format!("--param {}: {e}", a.text())))?;
    }
    spec.fixture
        .scenario(&[])
        .map_err(|e| SweepError::Invalid(e.to_string()))?
        .case(&spec.case)
        .map_err(|e| SweepError::Invalid(e.to_string()))?;
    let grid = points(&spec.axes);
    let checked: Vec<Result<Vec<String>, SweepError>> = grid
        .par_iter()
        .chain(spec.extra.par_iter().map(|(_, v)| v))
        .map(|p| scenario_at(spec, p).map(|s| s.warnings))
        .collect();
    let mut warnings: Vec<String> = Vec::new();
    for c in checked {
        for w in c? {
            if !warnings.contains(&w) {
                warnings.push(w);
            }
        }
    }
    Ok((grid, warnings))
}

fn run_point(spec: &SweepSpec, values: &[f64]) -> Point {
    let outcome = scenario_at(spec, values)
        .map_err(|e| e.to_string())
        .and_then(|s| {
            let case = s.case(&spec.case).map_err(|e| e.to_string())?;
            run_metrics(&s, case, &spec.engine).map_err(|e| e.to_string())
        });
    Point {
        values: values.to_vec(),
        outcome,
    }
}

/// Run the sweep: validate every point first (nothing runs if one is bad), then the
/// points in parallel; `progress(done, total)` after each. A point whose run fails is
/// recorded with its error.
pub fn run(
    spec: &SweepSpec,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Sweep, SweepError> {
    let (grid, warnings) = validate(spec)?;
    let total = grid.len() + spec.extra.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let tick = || {
        let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        progress(d, total);
    };
    let (points, extra) = rayon::join(
        || {
            grid.par_iter()
                .map(|p| {
                    let r = run_point(spec, p);
                    tick();
                    r
                })
                .collect::<Vec<_>>()
        },
        || {
            spec.extra
                .par_iter()
                .map(|(label, p)| {
                    let r = (label.clone(), run_point(spec, p));
                    tick();
                    r
                })
                .collect::<Vec<_>>()
        },
    );
    let kind = spec
        .fixture
        .scenario(&[])
        .map_err(|e| SweepError::Invalid(e.to_string()))?
        .case(&spec.case)
        .map_err(|e| SweepError::Invalid(e.to_string()))?
        .model;
    Ok(Sweep {
        case: spec.case.clone(),
        axes: spec.axes.clone(),
        model: spec.engine.name().into(),
        settings: spec.engine.settings_text(kind),
        points,
        extra,
        warnings,
    })
}

impl Sweep {
    /// The table as CSV: one column per axis (its path), one per metric, `status` (`ok`
    /// or `failed`), `error`; the extra points after the grid, their label in `point`.
    pub fn to_csv(&self) -> Vec<u8> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let mut header: Vec<String> = vec!["point".into()];
        header.extend(self.axes.iter().map(|a| a.path.clone()));
        header.extend(METRICS.iter().map(|m| m.key.to_string()));
        header.extend(["status".into(), "error".into()]);
        let _ = w.write_record(&header);
        let rows = self
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| (i.to_string(), p))
            .chain(self.extra.iter().map(|(l, p)| (l.clone(), p)));
        for (label, p) in rows {
            let mut rec: Vec<String> = vec![label];
            rec.extend(p.values.iter().map(|v| v.to_string()));
            match &p.outcome {
                Ok(m) => {
                    rec.extend(
                        m.values()
                            .iter()
                            .map(|v| v.map_or(String::new(), |x| x.to_string())),
                    );
                    rec.extend(["ok".into(), String::new()]);
                }
                Err(e) => {
                    rec.extend(METRICS.iter().map(|_| String::new()));
                    rec.extend(["failed".into(), e.clone()]);
                }
            }
            let _ = w.write_record(&rec);
        }
        w.into_inner().unwrap_or_default()
    }
}

impl Sweep {
    /// The sweep as the report's sweep section renders it, titled `title`, its figures
    /// named after `slug`.
    pub fn view(&self, title: &str, slug: &str) -> spinsat_report::sweep_section::SweepView {
        use spinsat_report::sweep_section::{StudyMetric, SweepAxisView, SweepMark, SweepView};
        let metrics = METRICS
            .iter()
            .map(|m| StudyMetric {
                key: m.key.into(),
                label: m.label.into(),
                unit: m.unit.into(),
            })
            .collect();
        let values = |p: &Point| match &p.outcome {
            Ok(m) => m.values().to_vec(),
            Err(_) => vec![None; METRICS.len()],
        };
        SweepView {
            slug: slug.into(),
            title: title.into(),
            settings: format!("{} model, {}", self.model, self.settings),
            axes: self
                .axes
                .iter()
                .map(|a| SweepAxisView {
                    path: a.path.clone(),
                    values: a.values(),
                })
                .collect(),
            metrics,
            values: self.points.iter().map(values).collect(),
            failed: self
                .points
                .iter()
                .filter_map(|p| {
                    p.outcome
                        .as_ref()
                        .err()
                        .map(|e| (p.values.clone(), e.clone()))
                })
                .collect(),
            marks: self
                .extra
                .iter()
                .map(|(label, p)| SweepMark {
                    label: label.clone(),
                    at: p.values.clone(),
                    values: values(p),
                })
                .collect(),
        }
    }
}
