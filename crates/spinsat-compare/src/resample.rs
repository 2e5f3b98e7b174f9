//! Trajectory validation and resampling onto a common grid.
//!
//! The common grid of two trajectories is the union of both sample times inside their
//! overlap [max(t_a,0, t_b,0), min(t_a,end, t_b,end)] (exact duplicates merged; nearly
//! equal times are kept apart, so each trajectory keeps its own event instants). A
//! trajectory is evaluated between its samples by linear interpolation of every vector,
//! scalar and hinge column and by normalized lerp of the quaternions (the later one
//! flipped into the earlier one's hemisphere); at a sample time it returns that sample
//! exactly (the quaternion as written). Loads are interpolated linearly here; for loads
//! that jump at events use [`crate::Loads`], which honours the jumps.

use nalgebra::Vector3;
use spinsat_scenario::{BodyState, HingeState, Sample, Trajectory, body_name};

use crate::error::CompareError;
use crate::kinematics::nlerp;
use crate::series::{check_times, union_grid_named};

fn finite3(
    v: &Vector3<f64>,
    what: &str,
    index: usize,
    t_s: f64,
    field: impl Fn(usize) -> String,
) -> Result<(), CompareError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(c) => Err(CompareError::NonFinite {
            what: what.into(),
            index,
            t_s,
            field: field(c),
            value: v[c].to_string(),
        }),
    }
}

/// Checks a trajectory for use here: at least one sample, the satellite present, the same
/// numbers of bodies and hinges in every sample, finite values and strictly increasing
/// time. `what` names it in the error.
pub fn validate(traj: &Trajectory, what: &str) -> Result<(), CompareError> {
    let first = traj
        .samples
        .first()
        .ok_or_else(|| CompareError::Empty { what: what.into() })?;
    let (nb, nh) = (first.bodies.len(), first.hinges.len());
    if nb == 0 {
        return Err(CompareError::BodyCount {
            what: what.into(),
            expected: 1,
            found: 0,
            detail: "the satellite must come first".into(),
        });
    }
    let xyz = ["x", "y", "z"];
    let mut previous = f64::NEG_INFINITY;
    for (index, s) in traj.samples.iter().enumerate() {
        let t_s = s.t_s;
        if !t_s.is_finite() {
            return Err(CompareError::NonFinite {
                what: what.into(),
                index,
                t_s: f64::NAN,
                field: "t".into(),
                value: t_s.to_string(),
            });
        }
        if t_s <= previous {
            return Err(CompareError::NonIncreasingTime {
                what: what.into(),
                index,
                t_s,
                previous_s: previous,
            });
        }
        previous = t_s;
        for (item, found, expected) in [
            ("bodies", s.bodies.len(), nb),
            ("hinges", s.hinges.len(), nh),
        ] {
            if found != expected {
                return Err(CompareError::Inconsistent {
                    what: what.into(),
                    index,
                    t_s,
                    item,
                    found,
                    expected,
                });
            }
        }
        for (b, body) in s.bodies.iter().enumerate() {
            let name = body_name(b);
            finite3(&body.r_m, what, index, t_s, |c| {
                format!("{name}_r{}", xyz[c])
            })?;
            finite3(&body.v_m_s, what, index, t_s, |c| {
                format!("{name}_v{}", xyz[c])
            })?;
            finite3(&body.w_rad_s, what, index, t_s, |c| {
                format!("{name}_w{}", xyz[c])
            })?;
            let q = [body.q.w, body.q.i, body.q.j, body.q.k];
            if let Some(c) = q.iter().position(|x| !x.is_finite()) {
                return Err(CompareError::NonFinite {
                    what: what.into(),
                    index,
                    t_s,
                    field: format!("{name}_q{}", ["w", "x", "y", "z"][c]),
                    value: q[c].to_string(),
                });
            }
        }
        for (k, h) in s.hinges.iter().enumerate() {
            for (field, x) in [
                (format!("alpha{}", k + 1), h.alpha_rad),
                (format!("alpha{}_dot", k + 1), h.alpha_dot_rad_s),
            ] {
                if !x.is_finite() {
                    return Err(CompareError::NonFinite {
                        what: what.into(),
                        index,
                        t_s,
                        field,
                        value: x.to_string(),
                    });
                }
            }
        }
        finite3(&s.fd_n, what, index, t_s, |c| format!("fd_{}", xyz[c]))?;
        finite3(&s.md_n_m, what, index, t_s, |c| format!("md_{}", xyz[c]))?;
        if !s.e_spring_j.is_finite() {
            return Err(CompareError::NonFinite {
                what: what.into(),
                index,
                t_s,
                field: "e_spring".into(),
                value: s.e_spring_j.to_string(),
            });
        }
    }
    Ok(())
}

fn lerp3(a: &Vector3<f64>, b: &Vector3<f64>, s: f64) -> Vector3<f64> {
    a + (b - a) * s
}

fn lerp(a: f64, b: f64, s: f64) -> f64 {
    a + (b - a) * s
}

fn lerp_sample(a: &Sample, b: &Sample, t_s: f64) -> Sample {
    let s = (t_s - a.t_s) / (b.t_s - a.t_s);
    Sample {
        t_s,
        bodies: a
            .bodies
            .iter()
            .zip(&b.bodies)
            .map(|(x, y)| BodyState {
                r_m: lerp3(&x.r_m, &y.r_m, s),
                v_m_s: lerp3(&x.v_m_s, &y.v_m_s, s),
                q: nlerp(&x.q, &y.q, s),
                w_rad_s: lerp3(&x.w_rad_s, &y.w_rad_s, s),
            })
            .collect(),
        hinges: a
            .hinges
            .iter()
            .zip(&b.hinges)
            .map(|(x, y)| HingeState {
                alpha_rad: lerp(x.alpha_rad, y.alpha_rad, s),
                alpha_dot_rad_s: lerp(x.alpha_dot_rad_s, y.alpha_dot_rad_s, s),
            })
            .collect(),
        fd_n: lerp3(&a.fd_n, &b.fd_n, s),
        md_n_m: lerp3(&a.md_n_m, &b.md_n_m, s),
        e_spring_j: lerp(a.e_spring_j, b.e_spring_j, s),
    }
}

/// Evaluates a validated trajectory at `t_s` (the sample itself at a sample time).
pub(crate) fn sample_at_unchecked(
    traj: &Trajectory,
    t_s: f64,
    what: &str,
) -> Result<Sample, CompareError> {
    let samples = &traj.samples;
    let n = samples.len();
    let (start_s, end_s) = (samples[0].t_s, samples[n - 1].t_s);
    if !(t_s >= start_s && t_s <= end_s) {
        return Err(CompareError::OutsideSpan {
            what: what.into(),
            t_s,
            start_s,
            end_s,
        });
    }
    let i = samples.partition_point(|s| s.t_s <= t_s); // ≥ 1
    if i == n || samples[i - 1].t_s == t_s {
        return Ok(samples[i - 1].clone());
    }
    Ok(lerp_sample(&samples[i - 1], &samples[i], t_s))
}

/// The trajectory's state at `t_s` (inside its span), interpolated as the module docs say.
pub fn sample_at(traj: &Trajectory, t_s: f64) -> Result<Sample, CompareError> {
    validate(traj, "trajectory")?;
    sample_at_unchecked(traj, t_s, "trajectory")
}

pub(crate) fn resample_unchecked(
    traj: &Trajectory,
    grid_s: &[f64],
    what: &str,
) -> Result<Trajectory, CompareError> {
    check_times(grid_s, "grid")?;
    let samples = grid_s
        .iter()
        .map(|&t| sample_at_unchecked(traj, t, what))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Trajectory { samples })
}

/// The trajectory evaluated on `grid_s` (finite, strictly increasing, inside its span).
pub fn resample(traj: &Trajectory, grid_s: &[f64]) -> Result<Trajectory, CompareError> {
    validate(traj, "trajectory")?;
    resample_unchecked(traj, grid_s, "trajectory")
}

/// The common grid of several validated trajectories, each named for errors.
pub(crate) fn common_grid_named(trajs: &[(&str, &Trajectory)]) -> Result<Vec<f64>, CompareError> {
    let times: Vec<(&str, Vec<f64>)> = trajs.iter().map(|(n, t)| (*n, t.times_s())).collect();
    let refs: Vec<(&str, &[f64])> = times.iter().map(|(n, t)| (*n, t.as_slice())).collect();
    union_grid_named(&refs)
}

/// The common grid of two trajectories: the union of their sample times inside the
/// overlap. [`CompareError::NoOverlap`] when the spans share no positive length.
pub fn common_grid(a: &Trajectory, b: &Trajectory) -> Result<Vec<f64>, CompareError> {
    validate(a, "a")?;
    validate(b, "b")?;
    common_grid_named(&[("a", a), ("b", b)])
}

/// Two trajectories on one grid.
#[derive(Clone, Debug, PartialEq)]
pub struct ResampledPair {
    /// The grid, s.
    pub t_s: Vec<f64>,
    /// The first trajectory on the grid.
    pub a: Trajectory,
    /// The second trajectory on the grid.
    pub b: Trajectory,
}

/// Both trajectories on `grid_s`, or on their [`common_grid`] when `None`. A given grid
/// must lie inside both spans.
pub fn resample_pair(
    a: &Trajectory,
    b: &Trajectory,
    grid_s: Option<&[f64]>,
) -> Result<ResampledPair, CompareError> {
    validate(a, "a")?;
    validate(b, "b")?;
    let grid = match grid_s {
        Some(g) => g.to_vec(),
        None => common_grid_named(&[("a", a), ("b", b)])?,
    };
    Ok(ResampledPair {
        a: resample_unchecked(a, &grid, "a")?,
        b: resample_unchecked(b, &grid, "b")?,
        t_s: grid,
    })
}
