//! Observed order of convergence from runs at successive step sizes.
//!
//! * Known exact value: p = ln(e1/e2) / ln(h1/h2), e_i = |x_i − x_exact| (or a norm of
//!   the trajectory difference).
//! * Unknown exact value, three runs with h1/h2 = h2/h3 = r:
//!   p = ln(|x1 − x2| / |x2 − x3|) / ln r; Richardson then estimates the limit
//!   x* ≈ x3 + (x3 − x2)/(r^p − 1).

use serde::Serialize;
use spinsat_scenario::Trajectory;

use crate::error::CompareError;
use crate::kinematics::{attitude_error_rad, unit};
use crate::resample::{common_grid_named, resample_unchecked, validate};
use crate::series::Series;

fn invalid(what: &str, message: String) -> CompareError {
    CompareError::InvalidInput {
        what: what.into(),
        message,
    }
}

fn check_steps(h: &[f64]) -> Result<(), CompareError> {
    for (i, x) in h.iter().enumerate() {
        if !(x.is_finite() && *x > 0.0) {
            return Err(invalid(
                "steps",
                format!("h[{i}] = {x} must be finite and > 0"),
            ));
        }
    }
    for (i, w) in h.windows(2).enumerate() {
        if w[0] == w[1] {
            return Err(invalid(
                "steps",
                format!("h[{i}] = h[{}] = {}: the steps must differ", i + 1, w[0]),
            ));
        }
    }
    Ok(())
}

/// Observed order from two runs with errors `e` against a known exact value:
/// p = ln(e1/e2) / ln(h1/h2).
pub fn order_known(h: [f64; 2], e: [f64; 2]) -> Result<f64, CompareError> {
    check_steps(&h)?;
    for (i, x) in e.iter().enumerate() {
        if !(x.is_finite() && *x > 0.0) {
            return Err(invalid(
                "errors",
                format!("e[{i}] = {x}: errors must be finite and > 0 (a zero error has no order)"),
            ));
        }
    }
    Ok((e[0] / e[1]).ln() / (h[0] / h[1]).ln())
}

/// Observed orders of successive pairs of runs (h_i, e_i), i = 0..n: n − 1 orders.
pub fn orders_known(h: &[f64], e: &[f64]) -> Result<Vec<f64>, CompareError> {
    if h.len() != e.len() || h.len() < 2 {
        return Err(invalid(
            "runs",
            format!(
                "{} steps and {} errors: need the same number, at least two",
                h.len(),
                e.len()
            ),
        ));
    }
    (0..h.len() - 1)
        .map(|i| order_known([h[i], h[i + 1]], [e[i], e[i + 1]]))
        .collect()
}

/// The common ratio r = h1/h2 = h2/h3 of three steps (relative mismatch ≤ 1e-9).
fn ratio_of(h: [f64; 3]) -> Result<f64, CompareError> {
    check_steps(&h)?;
    let (r1, r2) = (h[0] / h[1], h[1] / h[2]);
    if ((r1 - r2) / r1).abs() > 1e-9 {
        return Err(invalid(
            "steps",
            format!(
                "h1/h2 = {r1} and h2/h3 = {r2} differ: the three-run estimate needs a constant ratio"
            ),
        ));
    }
    Ok(r1)
}

/// Observed order from three runs with an unknown exact value (h1/h2 = h2/h3 = r):
/// p = ln(|x1 − x2| / |x2 − x3|) / ln r.
pub fn order_three(x: [f64; 3], h: [f64; 3]) -> Result<f64, CompareError> {
    let r = ratio_of(h)?;
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(invalid(
            "values",
            format!("x[{i}] = {} is not finite", x[i]),
        ));
    }
    order_from_differences((x[0] - x[1]).abs(), (x[1] - x[2]).abs(), r)
}

fn order_from_differences(d12: f64, d23: f64, r: f64) -> Result<f64, CompareError> {
    if !(d12 > 0.0 && d23 > 0.0) {
        return Err(invalid(
            "values",
            format!(
                "successive differences {d12:e} and {d23:e}: both must be > 0 (equal runs have no order)"
            ),
        ));
    }
    Ok((d12 / d23).ln() / r.ln())
}

/// Orders of every three successive runs of a sequence with a constant step ratio.
pub fn orders_three(x: &[f64], h: &[f64]) -> Result<Vec<f64>, CompareError> {
    if x.len() != h.len() || x.len() < 3 {
        return Err(invalid(
            "runs",
            format!(
                "{} values and {} steps: need the same number, at least three",
                x.len(),
                h.len()
            ),
        ));
    }
    (0..x.len() - 2)
        .map(|i| order_three([x[i], x[i + 1], x[i + 2]], [h[i], h[i + 1], h[i + 2]]))
        .collect()
}

/// Richardson extrapolation x* ≈ x_fine + (x_fine − x_coarse)/(r^p − 1), r = h_coarse/h_fine.
pub fn richardson(x_coarse: f64, x_fine: f64, ratio: f64, order: f64) -> f64 {
    x_fine + (x_fine - x_coarse) / (ratio.powf(order) - 1.0)
}

/// Which part of a trajectory a distance measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Quantity {
    /// |r_a − r_b| of body i (0 = satellite), m.
    Position(usize),
    /// |v_a − v_b| of body i, m/s.
    Velocity(usize),
    /// Angle of q_a* ⊗ q_b of body i, rad.
    Attitude(usize),
    /// |ω_a − ω_b| of body i, rad/s.
    AngularVelocity(usize),
    /// |F_d,a − F_d,b|, N.
    DisturbanceForce,
    /// |M_d,a − M_d,b|, N·m.
    DisturbanceTorque,
}

/// How the pointwise distance is reduced over time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Norm {
    /// Largest value over the grid.
    Max,
    /// sqrt(∫d² dt / T) (trapezoid).
    Rms,
    /// The value at the last grid instant.
    Final,
}

fn pointwise(a: &Trajectory, b: &Trajectory, quantity: Quantity) -> Result<Vec<f64>, CompareError> {
    let body = match quantity {
        Quantity::Position(i)
        | Quantity::Velocity(i)
        | Quantity::Attitude(i)
        | Quantity::AngularVelocity(i) => Some(i),
        _ => None,
    };
    if let Some(i) = body {
        for (what, t) in [("a", a), ("b", b)] {
            let found = t.samples[0].bodies.len();
            if i >= found {
                return Err(CompareError::BodyCount {
                    what: what.into(),
                    expected: i + 1,
                    found,
                    detail: format!("the distance asks for body {i}"),
                });
            }
        }
    }
    a.samples
        .iter()
        .zip(&b.samples)
        .map(|(sa, sb)| {
            Ok(match quantity {
                Quantity::Position(i) => (sa.bodies[i].r_m - sb.bodies[i].r_m).norm(),
                Quantity::Velocity(i) => (sa.bodies[i].v_m_s - sb.bodies[i].v_m_s).norm(),
                Quantity::AngularVelocity(i) => {
                    (sa.bodies[i].w_rad_s - sb.bodies[i].w_rad_s).norm()
                }
                Quantity::Attitude(i) => {
                    let degenerate = |what: &str| CompareError::DegenerateQuaternion {
                        what: what.into(),
                        body: spinsat_scenario::body_name(i),
                        t_s: sa.t_s,
                    };
                    let qa = unit(&sa.bodies[i].q).ok_or_else(|| degenerate("a"))?;
                    let qb = unit(&sb.bodies[i].q).ok_or_else(|| degenerate("b"))?;
                    attitude_error_rad(&qa, &qb)
                }
                Quantity::DisturbanceForce => (sa.fd_n - sb.fd_n).norm(),
                Quantity::DisturbanceTorque => (sa.md_n_m - sb.md_n_m).norm(),
            })
        })
        .collect()
}

/// Distance between two trajectories: the pointwise distance of `quantity` on `grid_s`
/// (default: their common grid), reduced by `norm`. For a convergence study give every
/// run the same output grid, or pass one, so interpolation does not pollute the figure.
pub fn trajectory_distance(
    a: &Trajectory,
    b: &Trajectory,
    quantity: Quantity,
    norm: Norm,
    grid_s: Option<&[f64]>,
) -> Result<f64, CompareError> {
    validate(a, "a")?;
    validate(b, "b")?;
    let grid = match grid_s {
        Some(g) => g.to_vec(),
        None => common_grid_named(&[("a", a), ("b", b)])?,
    };
    let ra = resample_unchecked(a, &grid, "a")?;
    let rb = resample_unchecked(b, &grid, "b")?;
    let d = pointwise(&ra, &rb, quantity)?;
    Ok(match norm {
        Norm::Max => d.iter().copied().fold(0.0, f64::max),
        Norm::Final => d[d.len() - 1],
        Norm::Rms => Series::new(grid, d)?.rms()?,
    })
}

/// Observed orders of successive runs `(h_i, trajectory_i)` against a known `exact`
/// trajectory: e_i = distance(run_i, exact), p_i = ln(e_i/e_{i+1}) / ln(h_i/h_{i+1}).
pub fn trajectory_orders_known(
    runs: &[(f64, &Trajectory)],
    exact: &Trajectory,
    quantity: Quantity,
    norm: Norm,
    grid_s: Option<&[f64]>,
) -> Result<Vec<f64>, CompareError> {
    let errors = runs
        .iter()
        .map(|(_, t)| trajectory_distance(t, exact, quantity, norm, grid_s))
        .collect::<Result<Vec<_>, _>>()?;
    let h: Vec<f64> = runs.iter().map(|(h, _)| *h).collect();
    orders_known(&h, &errors)
}

/// Observed order of three runs with an unknown exact trajectory (h1/h2 = h2/h3 = r):
/// p = ln(‖x1 − x2‖ / ‖x2 − x3‖) / ln r, the distances taken on one grid (default: the
/// union of the three grids inside their overlap).
pub fn trajectory_order_three(
    runs: [(f64, &Trajectory); 3],
    quantity: Quantity,
    norm: Norm,
    grid_s: Option<&[f64]>,
) -> Result<f64, CompareError> {
    let r = ratio_of([runs[0].0, runs[1].0, runs[2].0])?;
    for (i, (_, t)) in runs.iter().enumerate() {
        validate(t, &format!("run {}", i + 1))?;
    }
    let grid = match grid_s {
        Some(g) => g.to_vec(),
        None => common_grid_named(&[
            ("run 1", runs[0].1),
            ("run 2", runs[1].1),
            ("run 3", runs[2].1),
        ])?,
    };
    let d12 = trajectory_distance(runs[0].1, runs[1].1, quantity, norm, Some(&grid))?;
    let d23 = trajectory_distance(runs[1].1, runs[2].1, quantity, norm, Some(&grid))?;
    order_from_differences(d12, d23, r)
}
