//! [`Series`]: a sampled signal on a non-uniform time grid, piecewise linear between
//! samples except across marked *jumps*, and the time integrals every metric is built on.
//!
//! # Interpolation and jumps
//! Between two samples a series is linear, unless the later sample is marked
//! `jump_before`: the signal then holds the earlier value up to (not including) the later
//! sample's time and jumps there. This is the trajectory convention of docs/format.md — "at an
//! event instant the row holds the value just after the event" — applied to signals that
//! really are discontinuous there (the loads F_d, M_d at a release or a stop tightening).
//! Without it a jump of 1.4e5 N at a tightening would be smeared by linear interpolation
//! over the whole base step before the event row (up to 1 ms), which adds up to ½·h·ΔF
//! ≈ 70 N·s of spurious impulse and dominates ∫F² dt.
//!
//! # Integrals (trapezoid on the actual grid)
//! * ∫x dt = Σ_j ½(x_{j−1} + x_j)(t_j − t_{j−1}), or x_{j−1}(t_j − t_{j−1}) on an interval
//!   that ends in a jump (the held value);
//! * ∫|x|² dt the same rule applied to |x|² at the samples;
//! * RMS = sqrt(∫|x|² dt / T), T = t_last − t_first.

use std::ops::{Add, Mul, Sub};

use nalgebra::Vector3;
use serde::Serialize;

use crate::error::CompareError;

/// What a [`Series`] can hold: a scalar or a 3-vector.
pub trait Value:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<f64, Output = Self> + std::fmt::Debug
{
    /// The zero value.
    fn zero() -> Self;
    /// Squared Euclidean norm (x² for a scalar).
    fn norm_sq(&self) -> f64;
    /// Whether every component is finite.
    fn all_finite(&self) -> bool;
}

impl Value for f64 {
    fn zero() -> f64 {
        0.0
    }
    fn norm_sq(&self) -> f64 {
        self * self
    }
    fn all_finite(&self) -> bool {
        self.is_finite()
    }
}

impl Value for Vector3<f64> {
    fn zero() -> Self {
        Vector3::zeros()
    }
    fn norm_sq(&self) -> f64 {
        self.norm_squared()
    }
    fn all_finite(&self) -> bool {
        self.iter().all(|x| x.is_finite())
    }
}

/// A peak of a signal: where it happens and how large it is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Peak {
    /// Time of the peak, s.
    pub t_s: f64,
    /// The peak value: the signed value of the sample with the largest |x| for a scalar
    /// component, the norm for a vector.
    pub value: f64,
}

/// Checks that `t` is non-empty, finite and strictly increasing.
pub(crate) fn check_times(t: &[f64], what: &str) -> Result<(), CompareError> {
    if t.is_empty() {
        return Err(CompareError::Empty { what: what.into() });
    }
    let mut previous = f64::NEG_INFINITY;
    for (index, &ti) in t.iter().enumerate() {
        if !ti.is_finite() {
            return Err(CompareError::NonFinite {
                what: what.into(),
                index,
                t_s: f64::NAN,
                field: "t".into(),
                value: ti.to_string(),
            });
        }
        if ti <= previous {
            return Err(CompareError::NonIncreasingTime {
                what: what.into(),
                index,
                t_s: ti,
                previous_s: previous,
            });
        }
        previous = ti;
    }
    Ok(())
}

/// The union of the sample times of several grids inside their common span
/// [max of the starts, min of the ends], sorted, exact duplicates removed. Each grid is
/// named for the error message. Fails when the common span has no positive length.
pub(crate) fn union_grid_named(grids: &[(&str, &[f64])]) -> Result<Vec<f64>, CompareError> {
    if grids.is_empty() {
        return Err(CompareError::InvalidInput {
            what: "grids".into(),
            message: "no grid given".into(),
        });
    }
    for (name, g) in grids {
        check_times(g, name)?;
    }
    let start = |g: &[f64]| g[0];
    let end = |g: &[f64]| g[g.len() - 1];
    let (i_lo, lo) = grids
        .iter()
        .enumerate()
        .map(|(i, (_, g))| (i, start(g)))
        .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
    let (i_hi, hi) = grids
        .iter()
        .enumerate()
        .map(|(i, (_, g))| (i, end(g)))
        .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    if lo >= hi {
        let (a, b) = (grids[i_lo], grids[i_hi]);
        return Err(CompareError::NoOverlap {
            a: a.0.into(),
            a_start_s: start(a.1),
            a_end_s: end(a.1),
            b: b.0.into(),
            b_start_s: start(b.1),
            b_end_s: end(b.1),
        });
    }
    let mut all: Vec<f64> = grids
        .iter()
        .flat_map(|(_, g)| g.iter().copied())
        .filter(|&t| t >= lo && t <= hi)
        .collect();
    all.sort_by(f64::total_cmp);
    all.dedup();
    Ok(all)
}

/// The union of two grids' times inside their overlap (see [`Series`] and
/// [`mod@crate::resample`]). Fails with [`CompareError::NoOverlap`] when the spans share no
/// positive length.
pub fn union_grid(a: &[f64], b: &[f64]) -> Result<Vec<f64>, CompareError> {
    union_grid_named(&[("a", a), ("b", b)])
}

/// A sampled signal (see the module docs for the interpolation and integration rules).
/// Always holds at least one sample; times are finite and strictly increasing.
#[derive(Clone, Debug, PartialEq)]
pub struct Series<V> {
    t_s: Vec<f64>,
    values: Vec<V>,
    jump_before: Vec<bool>,
}

impl<V: Value> Series<V> {
    /// A continuous (no jumps) series.
    pub fn new(t_s: Vec<f64>, values: Vec<V>) -> Result<Self, CompareError> {
        let n = t_s.len();
        Self::with_jumps(t_s, values, vec![false; n])
    }

    /// A series with explicit jump flags: `jump_before[j]` means the signal holds
    /// `values[j-1]` on [t_{j−1}, t_j) and jumps to `values[j]` at t_j. The flag of the
    /// first sample is ignored.
    pub fn with_jumps(
        t_s: Vec<f64>,
        values: Vec<V>,
        mut jump_before: Vec<bool>,
    ) -> Result<Self, CompareError> {
        if values.len() != t_s.len() || jump_before.len() != t_s.len() {
            return Err(CompareError::InvalidInput {
                what: "series".into(),
                message: format!(
                    "{} times, {} values and {} jump flags: the lengths must agree",
                    t_s.len(),
                    values.len(),
                    jump_before.len()
                ),
            });
        }
        check_times(&t_s, "series")?;
        if let Some(index) = values.iter().position(|v| !v.all_finite()) {
            return Err(CompareError::NonFinite {
                what: "series".into(),
                index,
                t_s: t_s[index],
                field: "value".into(),
                value: format!("{:?}", values[index]),
            });
        }
        jump_before[0] = false;
        Ok(Series {
            t_s,
            values,
            jump_before,
        })
    }

    /// Marks the instants `breaks_s` as jumps (the value just after the jump is the value
    /// of the next sample). A break within `snap_s` of a sample marks that sample; a break
    /// strictly between two samples inserts a sample there holding the later value (so the
    /// signal is the earlier value before the break and the later one after it). Breaks at
    /// or before the first sample or after the last one are ignored.
    pub fn mark_breaks(&self, breaks_s: &[f64], snap_s: f64) -> Result<Self, CompareError> {
        if let Some(index) = breaks_s.iter().position(|b| !b.is_finite()) {
            return Err(CompareError::NonFinite {
                what: "breaks".into(),
                index,
                t_s: f64::NAN,
                field: "t".into(),
                value: breaks_s[index].to_string(),
            });
        }
        if !(snap_s >= 0.0 && snap_s.is_finite()) {
            return Err(CompareError::InvalidInput {
                what: "snap_s".into(),
                message: format!("must be finite and ≥ 0, got {snap_s}"),
            });
        }
        let n = self.t_s.len();
        let (t0, tn) = (self.t_s[0], self.t_s[n - 1]);
        let mut breaks: Vec<f64> = breaks_s.to_vec();
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        let mut marks = self.jump_before.clone();
        let mut inserts: Vec<(usize, f64)> = Vec::new();
        for b in breaks {
            if b <= t0 + snap_s || b > tn + snap_s {
                continue;
            }
            let i = self.t_s.partition_point(|&x| x < b); // first t_i ≥ b; i ≥ 1
            let d_right = if i < n {
                self.t_s[i] - b
            } else {
                f64::INFINITY
            };
            let d_left = b - self.t_s[i - 1];
            if d_right <= snap_s && d_right <= d_left {
                marks[i] = true;
            } else if d_left <= snap_s {
                if i - 1 > 0 {
                    marks[i - 1] = true;
                }
            } else if i < n {
                inserts.push((i, b));
            }
        }
        let mut t = Vec::with_capacity(n + inserts.len());
        let mut v = Vec::with_capacity(n + inserts.len());
        let mut j = Vec::with_capacity(n + inserts.len());
        let mut next = inserts.iter().peekable();
        for (i, ((&ti, &vi), &mi)) in self.t_s.iter().zip(&self.values).zip(&marks).enumerate() {
            while let Some(&&(at, b)) = next.peek() {
                if at != i {
                    break;
                }
                t.push(b);
                v.push(vi);
                j.push(true);
                next.next();
            }
            t.push(ti);
            v.push(vi);
            j.push(mi);
        }
        Series::with_jumps(t, v, j)
    }

    /// The sample times, s.
    pub fn t_s(&self) -> &[f64] {
        &self.t_s
    }

    /// The sample values.
    pub fn values(&self) -> &[V] {
        &self.values
    }

    /// The jump flags (see [`Series::with_jumps`]).
    pub fn jump_before(&self) -> &[bool] {
        &self.jump_before
    }

    /// Number of samples (≥ 1).
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    /// Always false: a series holds at least one sample.
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// First time, s.
    pub fn start_s(&self) -> f64 {
        self.t_s[0]
    }

    /// Last time, s.
    pub fn end_s(&self) -> f64 {
        self.t_s[self.t_s.len() - 1]
    }

    /// Span T = t_last − t_first, s.
    pub fn duration_s(&self) -> f64 {
        self.end_s() - self.start_s()
    }

    /// The value at `t_s` (right-continuous at jumps).
    pub fn at(&self, t_s: f64) -> Result<V, CompareError> {
        let n = self.t_s.len();
        if !(t_s >= self.t_s[0] && t_s <= self.t_s[n - 1]) {
            return Err(CompareError::OutsideSpan {
                what: "series".into(),
                t_s,
                start_s: self.t_s[0],
                end_s: self.t_s[n - 1],
            });
        }
        let i = self.t_s.partition_point(|&x| x <= t_s); // ≥ 1
        if i == n || self.t_s[i - 1] == t_s {
            return Ok(self.values[i - 1]);
        }
        if self.jump_before[i] {
            return Ok(self.values[i - 1]);
        }
        let s = (t_s - self.t_s[i - 1]) / (self.t_s[i] - self.t_s[i - 1]);
        Ok(self.values[i - 1] + (self.values[i] - self.values[i - 1]) * s)
    }

    /// The series evaluated on `grid_s` (finite, strictly increasing, inside the span). An
    /// interval of the new grid is marked as ending in a jump when a jump of this series
    /// falls in (g_{j−1}, g_j].
    pub fn resample(&self, grid_s: &[f64]) -> Result<Self, CompareError> {
        check_times(grid_s, "grid")?;
        let values = grid_s
            .iter()
            .map(|&t| self.at(t))
            .collect::<Result<Vec<_>, _>>()?;
        let mut jumps = vec![false; grid_s.len()];
        for (i, _) in self.jump_before.iter().enumerate().filter(|(_, j)| **j) {
            let ti = self.t_s[i];
            let j = grid_s.partition_point(|&g| g < ti);
            if j >= 1 && j < grid_s.len() {
                jumps[j] = true;
            }
        }
        Series::with_jumps(grid_s.to_vec(), values, jumps)
    }

    /// The part of the series on [t0_s, t1_s] (both inside the span, t0 < t1), with the
    /// end points as samples.
    pub fn window(&self, t0_s: f64, t1_s: f64) -> Result<Self, CompareError> {
        if t0_s.partial_cmp(&t1_s) != Some(std::cmp::Ordering::Less) {
            return Err(CompareError::InvalidInput {
                what: "window".into(),
                message: format!("[{t0_s}, {t1_s}] s is empty"),
            });
        }
        let v0 = self.at(t0_s)?;
        let v1 = self.at(t1_s)?;
        let mut t = vec![t0_s];
        let mut v = vec![v0];
        let mut j = vec![false];
        let lo = self.t_s.partition_point(|&x| x <= t0_s);
        let hi = self.t_s.partition_point(|&x| x < t1_s);
        for i in lo..hi {
            t.push(self.t_s[i]);
            v.push(self.values[i]);
            j.push(self.jump_before[i]);
        }
        t.push(t1_s);
        v.push(v1);
        j.push(hi < self.t_s.len() && self.t_s[hi] == t1_s && self.jump_before[hi]);
        Series::with_jumps(t, v, j)
    }

    /// The samples inside [t0_s, t1_s] only (no value interpolated at the ends), or None
    /// when fewer than two lie there. Jumps between them are kept.
    pub fn samples_within(&self, t0_s: f64, t1_s: f64) -> Option<Self> {
        let lo = self.t_s.partition_point(|&x| x < t0_s);
        let hi = self.t_s.partition_point(|&x| x <= t1_s);
        if hi < lo + 2 {
            return None;
        }
        let mut jump_before = self.jump_before[lo..hi].to_vec();
        jump_before[0] = false;
        Some(Series {
            t_s: self.t_s[lo..hi].to_vec(),
            values: self.values[lo..hi].to_vec(),
            jump_before,
        })
    }

    /// The series with `f` applied to every value (same times, same jumps).
    pub fn map<W: Value>(&self, f: impl Fn(V) -> W) -> Series<W> {
        Series {
            t_s: self.t_s.clone(),
            values: self.values.iter().map(|&v| f(v)).collect(),
            jump_before: self.jump_before.clone(),
        }
    }

    /// ∫x dt over the span (see the module docs); zero for a single sample.
    pub fn integral(&self) -> V {
        let mut acc = V::zero();
        for j in 1..self.t_s.len() {
            let dt = self.t_s[j] - self.t_s[j - 1];
            acc = acc
                + if self.jump_before[j] {
                    self.values[j - 1] * dt
                } else {
                    (self.values[j - 1] + self.values[j]) * (0.5 * dt)
                };
        }
        acc
    }

    /// ∫|x|² dt over the span by the same rule.
    pub fn integral_norm_sq(&self) -> f64 {
        let mut acc = 0.0;
        for j in 1..self.t_s.len() {
            let dt = self.t_s[j] - self.t_s[j - 1];
            acc += if self.jump_before[j] {
                self.values[j - 1].norm_sq() * dt
            } else {
                0.5 * dt * (self.values[j - 1].norm_sq() + self.values[j].norm_sq())
            };
        }
        acc
    }

    /// ∫|x| dt over the span by the same rule.
    pub fn integral_norm(&self) -> f64 {
        self.map(|v| v.norm_sq().sqrt()).integral()
    }

    /// RMS = sqrt(∫|x|² dt / T) (for a vector: the RMS of its norm).
    pub fn rms(&self) -> Result<f64, CompareError> {
        if self.t_s.len() < 2 {
            return Err(CompareError::TooShort {
                what: "series".into(),
                samples: self.t_s.len(),
            });
        }
        Ok((self.integral_norm_sq() / self.duration_s()).sqrt())
    }

    /// Time mean ∫x dt / T.
    pub fn mean(&self) -> Result<V, CompareError> {
        if self.t_s.len() < 2 {
            return Err(CompareError::TooShort {
                what: "series".into(),
                samples: self.t_s.len(),
            });
        }
        Ok(self.integral() * (1.0 / self.duration_s()))
    }

    /// The sample with the largest norm (the first one on ties).
    pub fn peak_norm(&self) -> Peak {
        let mut best = Peak {
            t_s: self.t_s[0],
            value: self.values[0].norm_sq().sqrt(),
        };
        for (t, v) in self.t_s.iter().zip(&self.values) {
            let n = v.norm_sq().sqrt();
            if n > best.value {
                best = Peak { t_s: *t, value: n };
            }
        }
        best
    }
}

impl Series<f64> {
    /// The sample with the largest |x|, reported with its sign.
    pub fn peak_abs(&self) -> Peak {
        let mut best = Peak {
            t_s: self.t_s[0],
            value: self.values[0],
        };
        for (t, v) in self.t_s.iter().zip(&self.values) {
            if v.abs() > best.value.abs() {
                best = Peak { t_s: *t, value: *v };
            }
        }
        best
    }
}

impl Series<Vector3<f64>> {
    /// Component `i` (0, 1, 2) as a scalar series.
    pub fn component(&self, i: usize) -> Series<f64> {
        let i = i.min(2);
        self.map(|v| v[i])
    }

    /// The norm |x| as a scalar series.
    pub fn norm(&self) -> Series<f64> {
        self.map(|v| v.norm())
    }
}

/// Two series on their common grid: the union of both sample times inside the overlap,
/// each resampled there; an interval ends in a jump when it does in either.
pub fn on_common_grid<V: Value>(
    a: &Series<V>,
    b: &Series<V>,
) -> Result<(Series<V>, Series<V>), CompareError> {
    let grid = union_grid_named(&[("first series", a.t_s()), ("second series", b.t_s())])?;
    let (ra, rb) = (a.resample(&grid)?, b.resample(&grid)?);
    let jumps: Vec<bool> = ra
        .jump_before
        .iter()
        .zip(&rb.jump_before)
        .map(|(x, y)| *x || *y)
        .collect();
    Ok((
        Series {
            jump_before: jumps.clone(),
            ..ra
        },
        Series {
            jump_before: jumps,
            ..rb
        },
    ))
}

/// a − b on their common grid (see [`on_common_grid`]).
pub fn difference<V: Value>(a: &Series<V>, b: &Series<V>) -> Result<Series<V>, CompareError> {
    let (ra, rb) = on_common_grid(a, b)?;
    let values = ra
        .values
        .iter()
        .zip(&rb.values)
        .map(|(x, y)| *x - *y)
        .collect();
    Ok(Series { values, ..ra })
}
