//! A Monte Carlo study as markdown and figures: the percentile table (P50, P95, P99,
//! P99.73, max per metric, with N and the confidence that the sample maximum bounds each
//! quantile), the dispersions drawn, and per metric a figure of its histogram and its
//! empirical CDF. The caller ran the study and computed the statistics; this renders them.

use std::fmt::Write;
use std::path::PathBuf;

use spinsat_compare::fmt_sig;

use crate::figures::{self, COUPLED, Curve, Figure, Panel, TimeAxis};
use crate::{ReportError, ReportFile};

/// One metric's statistics.
#[derive(Clone, Debug, PartialEq)]
pub struct McMetricView {
    /// Column key.
    pub key: String,
    /// Label.
    pub label: String,
    /// Unit.
    pub unit: String,
    /// Runs with a value, and without.
    pub n: u64,
    /// Runs without a value.
    pub missing: u64,
    /// (p, quantile, confidence that the sample max bounds it).
    pub quantiles: Vec<(f64, f64, f64)>,
    /// Smallest and largest value.
    pub min: Option<f64>,
    /// Largest value.
    pub max: Option<f64>,
    /// Histogram edges and counts.
    pub histogram: (Vec<f64>, Vec<u64>),
    /// Empirical CDF: values and fractions.
    pub ecdf: (Vec<f64>, Vec<f64>),
}

/// A study as the section renders it.
#[derive(Clone, Debug, PartialEq)]
pub struct McView {
    /// File name prefix of its figures.
    pub slug: String,
    /// Title (`unfold-te0.01, coupled`).
    pub title: String,
    /// Model settings in words.
    pub settings: String,
    /// Seed.
    pub seed: u64,
    /// Runs: all, ok, invalid, failed.
    pub runs: [u64; 4],
    /// The dispersions, `path: law`.
    pub dispersions: Vec<String>,
    /// Per metric.
    pub metrics: Vec<McMetricView>,
    /// Wall time of the runs, s, when the caller timed them (not in the deterministic
    /// report).
    pub wall_s: Option<f64>,
}

fn sig(x: f64) -> String {
    fmt_sig(x, 4)
}

fn panel(
    title: &str,
    quantity: &str,
    unit: &str,
    label: &str,
    pts: Vec<(f64, f64)>,
    x: &str,
) -> Panel {
    let mut p = Panel::new(
        title,
        quantity,
        unit,
        vec![Curve {
            label: label.into(),
            style: COUPLED,
            points: pts,
        }],
    );
    p.axis = TimeAxis {
        label: x.into(),
        origin_s: 0.0,
        per_s: 1.0,
    };
    p
}

/// Per metric with values, a figure of its histogram (as a step curve) and empirical
/// CDF, under `figures/`.
pub fn mc_figures(v: &McView) -> Result<Vec<ReportFile>, ReportError> {
    let mut files = Vec::new();
    for m in v.metrics.iter().filter(|m| m.n > 0) {
        let x_label = if m.unit.is_empty() {
            m.label.clone()
        } else {
            format!("{} ({})", m.label, m.unit)
        };
        let (edges, counts) = &m.histogram;
        let mut hist = Vec::with_capacity(2 * counts.len());
        for (i, c) in counts.iter().enumerate() {
            hist.push((edges[i], *c as f64));
            hist.push((edges[i + 1], *c as f64));
        }
        let cdf: Vec<(f64, f64)> = m
            .ecdf
            .0
            .iter()
            .copied()
            .zip(m.ecdf.1.iter().copied())
            .collect();
        let f = Figure {
            title: format!("{}: {} over {} runs", v.title, m.label, m.n),
            note: Some(format!(
                "P50 {}, P99 {}, max {} {}",
                m.quantiles.first().map_or("—".into(), |q| sig(q.1)),
                m.quantiles.get(2).map_or("—".into(), |q| sig(q.1)),
                m.max.map_or("—".into(), sig),
                m.unit
            )),
            panels: vec![
                panel("histogram", "runs", "", &v.title, hist, &x_label),
                panel("empirical CDF", "fraction ≤ x", "", &v.title, cdf, &x_label),
            ],
        };
        files.push(ReportFile {
            path: PathBuf::from(format!("figures/{}-{}.svg", v.slug, m.key)),
            bytes: figures::svg(&f)?.into_bytes(),
        });
    }
    Ok(files)
}

/// The study as markdown: runs, dispersions, the percentile table, the figures.
pub fn mc_markdown(v: &McView, files: &[ReportFile]) -> String {
    let mut md = String::new();
    let [all, ok, invalid, failed] = v.runs;
    let _ = writeln!(
        md,
        "**{}** — {all} runs (seed {}; {ok} ok, {invalid} invalid draws, {failed} failed); {}{}.\n",
        v.title,
        v.seed,
        v.settings,
        v.wall_s
            .map_or(String::new(), |w| format!("; {} s wall", fmt_sig(w, 3)))
    );
    if !v.dispersions.is_empty() {
        let _ = writeln!(
            md,
            "Drawn: {}.\n",
            v.dispersions
                .iter()
                .map(|d| format!("`{d}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let _ = writeln!(
        md,
        "| metric | unit | N | P50 | P95 | P99 | P99.73 | max | P(max ≥ P99) | P(max ≥ P99.73) |"
    );
    let _ = writeln!(md, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for m in &v.metrics {
        let q = |i: usize| m.quantiles.get(i).map_or("—".into(), |q| sig(q.1));
        let c = |i: usize| {
            m.quantiles
                .get(i)
                .map_or("—".into(), |q| format!("{} %", fmt_sig(100.0 * q.2, 3)))
        };
        let n = if m.missing > 0 {
            format!("{} ({} without)", m.n, m.missing)
        } else {
            m.n.to_string()
        };
        let _ = writeln!(
            md,
            "| {} | {} | {n} | {} | {} | {} | {} | {} | {} | {} |",
            m.label,
            m.unit,
            q(0),
            q(1),
            q(2),
            q(3),
            m.max.map_or("—".into(), sig),
            c(2),
            c(3)
        );
    }
    let _ = writeln!(
        md,
        "\nQuantiles are the nearest-rank order statistics x₍⌈pN⌉₎; P(max ≥ P_p) = 1 − p^N is the confidence that the largest of the N runs is at least the true quantile.\n"
    );
    for f in files {
        let p = f.path.display().to_string();
        let _ = writeln!(md, "![{p}]({p})\n");
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_states_the_confidence_and_the_figures_are_drawn() {
        let m = McMetricView {
            key: "peak_fd_n".into(),
            label: "peak ‖F_d‖".into(),
            unit: "N".into(),
            n: 1109,
            missing: 2,
            quantiles: vec![
                (0.5, 10.0, 1.0),
                (0.95, 11.0, 1.0),
                (0.99, 12.0, 0.99998),
                (0.9973, 13.0, 0.9501),
            ],
            min: Some(9.0),
            max: Some(14.0),
            histogram: (vec![9.0, 11.5, 14.0], vec![600, 509]),
            ecdf: (vec![9.0, 12.0, 14.0], vec![0.001, 0.5, 1.0]),
        };
        let v = McView {
            slug: "mc-x".into(),
            title: "x, coupled".into(),
            settings: "s".into(),
            seed: 1,
            runs: [1111, 1109, 0, 2],
            dispersions: vec!["satellite.mass_kg: normal".into()],
            metrics: vec![m],
            wall_s: None,
        };
        let files = mc_figures(&v).unwrap();
        assert_eq!(files.len(), 1);
        let md = mc_markdown(&v, &files);
        assert!(md.contains("| peak ‖F_d‖ | N | 1109 (2 without) | 10.00 | 11.00 | 12.00 | 13.00 | 14.00 | 100 % | 95.0 % |"), "{md}");
        assert!(
            md.contains("1111 runs (seed 1; 1109 ok, 0 invalid draws, 2 failed)"),
            "{md}"
        );
    }
}
