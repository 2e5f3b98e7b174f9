//! Deviations of the satellite from the free-flight baseline (docs/physics.md §5, paper §4.1).

use std::f64::consts::TAU;

use nalgebra::Vector3;
use spinsat_scenario::{Sample, Trajectory};

use crate::error::CompareError;
use crate::kinematics::{euler_ypr_rad, unit, wrap_deg};
use crate::resample::{common_grid_named, resample_unchecked, validate};
use crate::series::{Series, check_times};

/// The satellite's deviations from free flight, on a common grid:
///
/// * `e_r_m` = r0 − r0_ff and `e_v_m_s` = v0 − v0_ff, in N;
/// * `e_a_deg` = Euler(q0) − Euler(q0_ff), intrinsic z-y′-x″, each difference wrapped to
///   (−180°, 180°], stored as **(yaw, pitch, roll)** in the (x, y, z) slots
///   ([`crate::kinematics::EULER_COMPONENTS`]); roll is the spin phase;
/// * `e_w_rad_s` = ω0 − ω0_ff, each in its own B0 (as the paper does).
///
/// The deviations are computed at the grid samples; because e_a is wrapped, interpolating
/// it between samples across a wrap is meaningless — use the series on its own grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Deviations {
    /// e_r, m.
    pub e_r_m: Series<Vector3<f64>>,
    /// e_v, m/s.
    pub e_v_m_s: Series<Vector3<f64>>,
    /// e_a as (yaw, pitch, roll), deg.
    pub e_a_deg: Series<Vector3<f64>>,
    /// e_ω, rad/s.
    pub e_w_rad_s: Series<Vector3<f64>>,
}

impl Deviations {
    /// e_ω in rev/s (e_ω / 2π).
    pub fn e_w_rev_s(&self) -> Series<Vector3<f64>> {
        self.e_w_rad_s.map(|w| w / TAU)
    }

    /// The grid, s.
    pub fn t_s(&self) -> &[f64] {
        self.e_r_m.t_s()
    }
}

fn euler_deg(s: &Sample, what: &str) -> Result<Vector3<f64>, CompareError> {
    let q = unit(&s.bodies[0].q).ok_or_else(|| CompareError::DegenerateQuaternion {
        what: what.into(),
        body: "sat".into(),
        t_s: s.t_s,
    })?;
    let [y, p, r] = euler_ypr_rad(&q);
    Ok(Vector3::new(y.to_degrees(), p.to_degrees(), r.to_degrees()))
}

/// Deviations of `model` from `free_flight` on their common grid (the union of both
/// sample times inside the overlap).
pub fn deviations(
    model: &Trajectory,
    free_flight: &Trajectory,
) -> Result<Deviations, CompareError> {
    validate(model, "model")?;
    validate(free_flight, "free flight")?;
    let grid = common_grid_named(&[("model", model), ("free flight", free_flight)])?;
    deviations_unchecked(model, free_flight, &grid, "model")
}

/// Deviations of `model` from `free_flight` on a given grid (inside both spans).
pub fn deviations_on(
    model: &Trajectory,
    free_flight: &Trajectory,
    grid_s: &[f64],
) -> Result<Deviations, CompareError> {
    validate(model, "model")?;
    validate(free_flight, "free flight")?;
    deviations_unchecked(model, free_flight, grid_s, "model")
}

pub(crate) fn deviations_unchecked(
    model: &Trajectory,
    free_flight: &Trajectory,
    grid_s: &[f64],
    what: &str,
) -> Result<Deviations, CompareError> {
    check_times(grid_s, "grid")?;
    let m = resample_unchecked(model, grid_s, what)?;
    let f = resample_unchecked(free_flight, grid_s, "free flight")?;
    let n = grid_s.len();
    let (mut er, mut ev, mut ea, mut ew) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for (sm, sf) in m.samples.iter().zip(&f.samples) {
        let (bm, bf) = (&sm.bodies[0], &sf.bodies[0]);
        er.push(bm.r_m - bf.r_m);
        ev.push(bm.v_m_s - bf.v_m_s);
        ew.push(bm.w_rad_s - bf.w_rad_s);
        let d = euler_deg(sm, what)? - euler_deg(sf, "free flight")?;
        ea.push(d.map(wrap_deg));
    }
    let t = grid_s.to_vec();
    Ok(Deviations {
        e_r_m: Series::new(t.clone(), er)?,
        e_v_m_s: Series::new(t.clone(), ev)?,
        e_a_deg: Series::new(t.clone(), ea)?,
        e_w_rad_s: Series::new(t, ew)?,
    })
}
