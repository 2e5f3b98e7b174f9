//! A parameter sweep as markdown and figures: each metric against the swept field (1-D,
//! one figure of the loads and one of the motion, the paper's choices or the nominal
//! marked), or a heat map per metric (2-D); the minimum of each peak and how far below
//! each marked point it lies. The caller ran the sweep; this only renders it.

use std::fmt::Write;
use std::path::PathBuf;

use spinsat_compare::{fmt_sig, fmt_trim};

use crate::figures::{self, COUPLED, Curve, Figure, Panel, TimeAxis};
use crate::heatmap::{self, HeatMap};
use crate::{ReportError, ReportFile};

/// One metric of a study: its column key, label and unit.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyMetric {
    /// Column key (`peak_fd_n`).
    pub key: String,
    /// Label (`peak ‖F_d‖`).
    pub label: String,
    /// Unit (`N`; empty for a ratio).
    pub unit: String,
}

/// One axis of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepAxisView {
    /// The field path.
    pub path: String,
    /// Its values.
    pub values: Vec<f64>,
}

/// A point marked on a sweep (the nominal fixture, one of the paper's choices).
#[derive(Clone, Debug, PartialEq)]
pub struct SweepMark {
    /// What it is.
    pub label: String,
    /// The value of each axis.
    pub at: Vec<f64>,
    /// Its metrics (`None`: failed or not settled).
    pub values: Vec<Option<f64>>,
}

/// A sweep as the section renders it.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepView {
    /// File name prefix of its figures (`sweep-unfold-te0.01`).
    pub slug: String,
    /// Title (`unfold-te0.01, coupled`).
    pub title: String,
    /// The model and its settings, in words.
    pub settings: String,
    /// One or two axes.
    pub axes: Vec<SweepAxisView>,
    /// The metrics, in column order.
    pub metrics: Vec<StudyMetric>,
    /// Per grid point (first axis outermost), per metric; `None`: no value.
    pub values: Vec<Vec<Option<f64>>>,
    /// Failed points: their values and error.
    pub failed: Vec<(Vec<f64>, String)>,
    /// Marked points.
    pub marks: Vec<SweepMark>,
}

/// The metrics drawn in the 1-D load figure, the rest in the motion figure.
const LOAD_KEYS: [&str; 4] = [
    "peak_fd_n",
    "peak_md_n_m",
    "impulse_n_s",
    "angular_impulse_n_m_s",
];
/// The metrics whose minimum the text states (the peak disturbance).
const PEAK_KEYS: [&str; 2] = ["peak_fd_n", "peak_md_n_m"];

fn sig(x: f64) -> String {
    fmt_sig(x, 4)
}

fn val(x: f64) -> String {
    fmt_trim(x, 6)
}

fn short(path: &str) -> &str {
    path.rsplit('.').next().unwrap_or(path)
}

impl SweepView {
    fn column(&self, m: usize) -> Vec<Option<f64>> {
        self.values.iter().map(|row| row[m]).collect()
    }

    fn point(&self, i: usize) -> Vec<f64> {
        match self.axes.as_slice() {
            [a] => vec![a.values[i]],
            [a, b] => vec![a.values[i / b.values.len()], b.values[i % b.values.len()]],
            _ => Vec::new(),
        }
    }

    fn at_text(&self, at: &[f64]) -> String {
        self.axes
            .iter()
            .zip(at)
            .map(|(a, v)| format!("`{}` = {}", short(&a.path), val(*v)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The grid point with the smallest value of metric `m`.
    pub fn minimum(&self, m: usize) -> Option<(usize, f64)> {
        self.column(m)
            .iter()
            .enumerate()
            .filter_map(|(i, v)| v.filter(|x| x.is_finite()).map(|x| (i, x)))
            .fold(None, |best, (i, x)| match best {
                Some((_, b)) if b <= x => best,
                _ => Some((i, x)),
            })
    }
}

fn figure_1d(v: &SweepView, keys: &[usize], title: &str) -> Figure {
    let axis = &v.axes[0];
    let mut order: Vec<usize> = (0..axis.values.len()).collect();
    order.sort_by(|a, b| axis.values[*a].total_cmp(&axis.values[*b]));
    let panels = keys
        .iter()
        .map(|&m| {
            let metric = &v.metrics[m];
            let pts: Vec<(f64, f64)> = order
                .iter()
                .filter_map(|&i| v.values[i][m].map(|y| (axis.values[i], y)))
                .collect();
            let mut p = Panel::new(
                metric.label.clone(),
                metric.label.clone(),
                metric.unit.clone(),
                vec![Curve {
                    label: v.title.clone(),
                    style: COUPLED,
                    points: pts,
                }],
            );
            p.axis = TimeAxis {
                label: axis.path.clone(),
                origin_s: 0.0,
                per_s: 1.0,
            };
            p.markers_s = v.marks.iter().map(|k| k.at[0]).collect();
            p
        })
        .collect();
    let note = (!v.marks.is_empty()).then(|| {
        format!(
            "grey lines: {}",
            v.marks
                .iter()
                .map(|k| format!("{} ({})", k.label, val(k.at[0])))
                .collect::<Vec<_>>()
                .join(", ")
        )
    });
    Figure {
        title: title.into(),
        note,
        panels,
    }
}

/// The figures of a sweep, paths under `figures/`.
pub fn sweep_figures(v: &SweepView) -> Result<Vec<ReportFile>, ReportError> {
    let mut files = Vec::new();
    match v.axes.len() {
        1 => {
            let (loads, motion): (Vec<usize>, Vec<usize>) =
                (0..v.metrics.len()).partition(|&m| LOAD_KEYS.contains(&v.metrics[m].key.as_str()));
            for (name, keys, what) in [
                ("loads", loads, "disturbance"),
                ("motion", motion, "deployment and motion"),
            ] {
                let f = figure_1d(
                    v,
                    &keys,
                    &format!("{}: {what} against {}", v.title, short(&v.axes[0].path)),
                );
                files.push(ReportFile {
                    path: PathBuf::from(format!("figures/{}-{name}.svg", v.slug)),
                    bytes: figures::svg(&f)?.into_bytes(),
                });
            }
        }
        2 => {
            for (m, metric) in v.metrics.iter().enumerate() {
                let h = HeatMap {
                    title: format!("{}: {}", v.title, metric.label),
                    x: (v.axes[0].path.clone(), v.axes[0].values.clone()),
                    y: (v.axes[1].path.clone(), v.axes[1].values.clone()),
                    quantity: (metric.label.clone(), metric.unit.clone()),
                    z: v.column(m),
                };
                files.push(ReportFile {
                    path: PathBuf::from(format!("figures/{}-{}.svg", v.slug, metric.key)),
                    bytes: heatmap::svg(&h)?.into_bytes(),
                });
            }
        }
        n => {
            return Err(ReportError::Input(format!(
                "a sweep has one or two axes, not {n}"
            )));
        }
    }
    Ok(files)
}

/// The sweep as markdown: what was swept, the figures (`files` from [`sweep_figures`]),
/// the minimum of each peak against the marked points, and (1-D) the table.
pub fn sweep_markdown(v: &SweepView, files: &[ReportFile]) -> String {
    let mut md = String::new();
    let axes: Vec<String> = v
        .axes
        .iter()
        .map(|a| {
            format!(
                "`{}` from {} to {} in {} points",
                a.path,
                val(a.values[0]),
                val(*a.values.last().unwrap_or(&f64::NAN)),
                a.values.len()
            )
        })
        .collect();
    let _ = writeln!(
        md,
        "**{}** — {}; {}. {} of {} points failed.\n",
        v.title,
        axes.join(" × "),
        v.settings,
        v.failed.len(),
        v.values.len()
    );
    for f in files {
        let p = f.path.display().to_string();
        let _ = writeln!(md, "![{p}]({p})\n");
    }
    for key in PEAK_KEYS {
        let Some(m) = v.metrics.iter().position(|x| x.key == key) else {
            continue;
        };
        let metric = &v.metrics[m];
        let Some((i, best)) = v.minimum(m) else {
            continue;
        };
        let _ = write!(
            md,
            "* smallest {}: **{} {}** at {}",
            metric.label,
            sig(best),
            metric.unit,
            v.at_text(&v.point(i))
        );
        let against: Vec<String> = v
            .marks
            .iter()
            .filter_map(|k| {
                k.values[m].map(|x| {
                    format!(
                        "{} ({}): {} {} — the minimum is {} % lower",
                        k.label,
                        v.at_text(&k.at),
                        sig(x),
                        metric.unit,
                        fmt_sig(100.0 * (x - best) / x, 3)
                    )
                })
            })
            .collect();
        if against.is_empty() {
            let _ = writeln!(md);
        } else {
            let _ = writeln!(md, "; against {}", against.join("; "));
        }
    }
    for (at, e) in v.failed.iter().take(5) {
        let _ = writeln!(md, "* failed at {}: {e}", v.at_text(at));
    }
    let _ = writeln!(md);
    if v.axes.len() == 1 {
        let _ = write!(md, "| `{}` |", short(&v.axes[0].path));
        for m in &v.metrics {
            let unit = if m.unit.is_empty() {
                String::new()
            } else {
                format!(" ({})", m.unit)
            };
            let _ = write!(md, " {}{unit} |", m.label);
        }
        let _ = writeln!(md);
        let _ = writeln!(md, "|---:|{}", "---:|".repeat(v.metrics.len()));
        for (i, row) in v.values.iter().enumerate() {
            let _ = write!(md, "| {} |", val(v.axes[0].values[i]));
            for x in row {
                let _ = write!(md, " {} |", x.map_or("—".into(), sig));
            }
            let _ = writeln!(md);
        }
        let _ = writeln!(md);
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view(marks: Vec<SweepMark>) -> SweepView {
        let metrics = ["peak_fd_n", "duration_s"]
            .iter()
            .map(|k| StudyMetric {
                key: k.to_string(),
                label: k.to_string(),
                unit: "N".into(),
            })
            .collect();
        SweepView {
            slug: "sweep-x".into(),
            title: "x, coupled".into(),
            settings: "s".into(),
            axes: vec![SweepAxisView {
                path: "case[x].interval_s".into(),
                values: vec![0.0, 0.1, 0.2, 0.3],
            }],
            metrics,
            values: vec![
                vec![Some(40.0), Some(1.0)],
                vec![Some(10.0), None],
                vec![Some(20.0), Some(2.0)],
                vec![None, Some(3.0)],
            ],
            failed: vec![(vec![0.3], "diverged".into())],
            marks,
        }
    }

    #[test]
    fn the_minimum_is_found_and_set_against_the_marks() {
        let v = view(vec![SweepMark {
            label: "paper te = 0.2 s".into(),
            at: vec![0.2],
            values: vec![Some(20.0), Some(2.0)],
        }]);
        assert_eq!(v.minimum(0), Some((1, 10.0)));
        let files = sweep_figures(&v).unwrap();
        assert_eq!(files.len(), 2);
        let md = sweep_markdown(&v, &files);
        assert!(
            md.contains("smallest peak_fd_n: **10.00 N** at `interval_s` = 0.1"),
            "{md}"
        );
        assert!(
            md.contains(
                "paper te = 0.2 s (`interval_s` = 0.2): 20.00 N — the minimum is 50.0 % lower"
            ),
            "{md}"
        );
        assert!(
            md.contains("failed at `interval_s` = 0.3: diverged"),
            "{md}"
        );
        assert!(md.contains("| 0.1 | 10.00 | — |"), "{md}");
    }

    #[test]
    fn a_two_axis_sweep_draws_a_heat_map_per_metric() {
        let mut v = view(Vec::new());
        v.axes = vec![
            SweepAxisView {
                path: "a".into(),
                values: vec![0.0, 1.0],
            },
            SweepAxisView {
                path: "b".into(),
                values: vec![5.0, 6.0],
            },
        ];
        let files = sweep_figures(&v).unwrap();
        assert_eq!(files.len(), 2);
        assert_eq!(v.point(3), vec![1.0, 6.0]);
        let md = sweep_markdown(&v, &files);
        assert!(
            md.contains("smallest peak_fd_n: **10.00 N** at `a` = 0, `b` = 6"),
            "{md}"
        );
    }
}
