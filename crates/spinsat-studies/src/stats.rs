//! Statistics of a run table, per metric: N, P50, P95, P99, P99.73 and the maximum, with
//! the order-statistics confidence that the sample maximum bounds each quantile, a
//! histogram and the empirical CDF. Computed from the table file one column at a time, so
//! memory holds one value per run of one metric.
//!
//! * Quantile P_p: the nearest-rank order statistic x₍⌈pN⌉₎ of the N recorded values
//!   (a run without the metric — failed, or a duration that never settles — is not
//!   among the N; it is counted as missing).
//! * Confidence that the sample maximum is at least the true quantile q_p: for N
//!   independent draws of a continuous quantity, P(max < q_p) = p^N, so the confidence is
//!   1 − p^N (1109 runs bound P99.73 at 95 %).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::metrics::METRICS;
use crate::montecarlo::{STUDY_KEY, StudyInfo};
use crate::table::{Status, TableError, TableReader, read_column};

/// The quantiles reported, as fractions.
pub const QUANTILES: [f64; 4] = [0.5, 0.95, 0.99, 0.9973];
/// Bins of each histogram.
pub const BINS: usize = 40;
/// Most points of each empirical CDF (evenly spaced in probability).
pub const ECDF_POINTS: usize = 201;

/// One quantile with the confidence that the sample maximum bounds it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quantile {
    /// p.
    pub p: f64,
    /// x₍⌈pN⌉₎.
    pub value: f64,
    /// 1 − p^N.
    pub max_bound_confidence: f64,
}

/// The statistics of one metric.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetricStats {
    /// Column key.
    pub key: String,
    /// Label.
    pub label: String,
    /// Unit.
    pub unit: String,
    /// Runs with a value.
    pub n: u64,
    /// Runs without one.
    pub missing: u64,
    /// Smallest value.
    pub min: Option<f64>,
    /// Mean.
    pub mean: Option<f64>,
    /// The quantiles of [`QUANTILES`] (empty when n = 0).
    pub quantiles: Vec<Quantile>,
    /// Largest value.
    pub max: Option<f64>,
    /// Histogram bin edges (BINS + 1, from min to max).
    pub histogram_edges: Vec<f64>,
    /// Runs per bin (the last bin includes max).
    pub histogram_counts: Vec<u64>,
    /// Empirical CDF: values …
    pub ecdf_x: Vec<f64>,
    /// … and the fraction of runs at or below each.
    pub ecdf_p: Vec<f64>,
}

/// The statistics of a study's table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// The study.
    pub study: StudyInfo,
    /// Rows in the table.
    pub runs: u64,
    /// Runs per status: ok, invalid, failed.
    pub ok: u64,
    /// Draws that made an invalid fixture.
    pub invalid: u64,
    /// Runs the model did not finish.
    pub failed: u64,
    /// Per metric, in table order.
    pub metrics: Vec<MetricStats>,
}

/// The nearest-rank quantile of sorted values.
pub fn quantile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let n = sorted.len() as f64;
    let rank = (p * n).ceil().max(1.0) as usize;
    Some(sorted[rank.min(sorted.len()) - 1])
}

/// 1 − p^n: the confidence that the largest of n draws is at least the p-quantile.
pub fn max_bound_confidence(p: f64, n: u64) -> f64 {
    // −expm1(n ln p) keeps the digits of a confidence near 1.
    -((n as f64) * p.ln()).exp_m1()
}

/// The statistics of one metric's values.
pub fn metric_stats(key: &str, label: &str, unit: &str, values: &[Option<f64>]) -> MetricStats {
    let mut x: Vec<f64> = values
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    x.sort_by(f64::total_cmp);
    let n = x.len();
    let (min, max) = (x.first().copied(), x.last().copied());
    let quantiles = if n == 0 {
        Vec::new()
    } else {
        QUANTILES
            .iter()
            .map(|&p| Quantile {
                p,
                value: quantile(&x, p).unwrap_or(f64::NAN),
                max_bound_confidence: max_bound_confidence(p, n as u64),
            })
            .collect()
    };
    let (mut edges, mut counts) = (Vec::new(), Vec::new());
    if let (Some(lo), Some(hi)) = (min, max) {
        let w = (hi - lo) / BINS as f64;
        edges = (0..=BINS)
            .map(|i| if i == BINS { hi } else { lo + w * i as f64 })
            .collect();
        counts = vec![0u64; BINS];
        for v in &x {
            let b = if w > 0.0 {
                ((v - lo) / w).floor() as usize
            } else {
                0
            };
            counts[b.min(BINS - 1)] += 1;
        }
    }
    let (mut ecdf_x, mut ecdf_p) = (Vec::new(), Vec::new());
    if n > 0 && n <= ECDF_POINTS {
        for (i, v) in x.iter().enumerate() {
            ecdf_x.push(*v);
            ecdf_p.push((i + 1) as f64 / n as f64);
        }
    } else if n > 0 {
        for j in 0..ECDF_POINTS {
            let p = j as f64 / (ECDF_POINTS - 1) as f64;
            let rank = ((p * n as f64).ceil() as usize).clamp(1, n);
            ecdf_x.push(x[rank - 1]);
            ecdf_p.push(rank as f64 / n as f64);
        }
    }
    MetricStats {
        key: key.into(),
        label: label.into(),
        unit: unit.into(),
        n: n as u64,
        missing: (values.len() - n) as u64,
        min,
        mean: (n > 0).then(|| x.iter().sum::<f64>() / n as f64),
        quantiles,
        max,
        histogram_edges: edges,
        histogram_counts: counts,
        ecdf_x,
        ecdf_p,
    }
}

/// The statistics of the table at `path`.
pub fn of_table(path: &Path) -> Result<Stats, TableError> {
    let name = path.display().to_string();
    let reader = TableReader::open(path)?;
    let study: StudyInfo = reader
        .meta(STUDY_KEY)
        .and_then(|s| serde_json::from_str(s).ok())
        .ok_or_else(|| TableError {
            path: name.clone(),
            message: "no study description: not a table spinsat wrote".into(),
        })?;
    let mut counts = [0u64; 3];
    for row in reader {
        counts[row?.status as usize] += 1;
    }
    let metrics = METRICS
        .iter()
        .map(|m| {
            Ok(metric_stats(
                m.key,
                m.label,
                m.unit,
                &read_column(path, m.key)?,
            ))
        })
        .collect::<Result<Vec<_>, TableError>>()?;
    Ok(Stats {
        study,
        runs: counts.iter().sum(),
        ok: counts[Status::Ok as usize],
        invalid: counts[Status::Invalid as usize],
        failed: counts[Status::Failed as usize],
        metrics,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_nearest_rank_order_statistics() {
        let x: Vec<f64> = (1..=1000).map(f64::from).collect();
        assert_eq!(quantile(&x, 0.5), Some(500.0));
        assert_eq!(quantile(&x, 0.95), Some(950.0));
        assert_eq!(quantile(&x, 0.9973), Some(998.0));
        assert_eq!(quantile(&x[..1], 0.99), Some(1.0));
        assert_eq!(quantile(&[], 0.5), None);
    }

    #[test]
    fn the_max_bounds_p9973_at_95_percent_from_1109_runs() {
        // The textbook figures: ln 0.05 / ln 0.9973 = 1108.05.
        assert!(max_bound_confidence(0.9973, 1109) >= 0.95);
        assert!(max_bound_confidence(0.9973, 1108) < 0.95);
        assert!((max_bound_confidence(0.5, 1) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn missing_values_are_counted_and_the_histogram_holds_every_value() {
        let v: Vec<Option<f64>> = (0..500)
            .map(|i| (i % 10 != 0).then(|| (i as f64).sqrt()))
            .collect();
        let s = metric_stats("k", "l", "u", &v);
        assert_eq!((s.n, s.missing), (450, 50));
        assert_eq!(s.histogram_counts.iter().sum::<u64>(), 450);
        assert_eq!(s.histogram_edges.len(), BINS + 1);
        assert_eq!(s.ecdf_x.len(), ECDF_POINTS);
        assert_eq!(*s.ecdf_p.last().unwrap(), 1.0);
        assert_eq!(s.max, Some((499f64).sqrt()));
        assert!(s.ecdf_x.windows(2).all(|w| w[0] <= w[1]));
    }
}
