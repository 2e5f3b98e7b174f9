//! The audit of a whole flight (docs/physics.md §11): P and H of every body — satellite,
//! IPS, every cover on board or gone — about the CoM of them all, per stage; the energy
//! never rising inside a stage; and each separation's energy jump against ½ μ ΔV² with the
//! effective mass μ recomputed from the rest's mass properties at that instant.

use nalgebra::{Matrix3, Vector3};
use spinsat_scenario::{BodyState, Case, FlightTrajectory, ModelKind, Scenario};

use super::{Audit, audit_with};
use crate::error::CompareError;
use crate::kinematics::unit;
use crate::metrics::ratio;

/// One stage of a flight: the stowed flight, the flight after each separation, the
/// deployment and free flight.
#[derive(Clone, Debug, PartialEq)]
pub struct StageAudit {
    /// `stowed flight`, `after cover 2`, `deployment and free flight`.
    pub name: String,
    /// First and last row of the stage, s.
    pub t_from_s: f64,
    /// Last row, s.
    pub t_to_s: f64,
    /// Rows in the stage.
    pub rows: usize,
    /// max |P − P(0)| over the stage / the flight's momentum scale (every body).
    pub momentum_drift_rel: f64,
    /// max |H − H(0)| over the stage / |H(0)|.
    pub angular_momentum_drift_rel: f64,
    /// Largest energy rise inside the stage / its energy at the start.
    pub energy_rise_rel: f64,
    /// (E(end) − E(start)) / E(start) over the stage.
    pub energy_change_rel: f64,
}

/// One cover separation: the energy jump between the row before and the separation's row.
#[derive(Clone, Debug, PartialEq)]
pub struct SeparationCheck {
    /// The cover, 0-based.
    pub cover: usize,
    /// Its separation instant, s.
    pub t_s: f64,
    /// E(t_c) − E(row before), J.
    pub energy_jump_j: f64,
    /// ½ μ ΔV², J.
    pub expected_j: f64,
    /// μ recomputed from the states, kg.
    pub effective_mass_kg: f64,
}

impl SeparationCheck {
    /// |jump − expected| / expected.
    pub fn rel_error(&self) -> f64 {
        ratio(
            (self.energy_jump_j - self.expected_j).abs(),
            self.expected_j,
        )
    }
}

/// Result of [`audit_flight`].
#[derive(Clone, Debug, PartialEq)]
pub struct FlightAudit {
    /// The audit over the whole flight, every body counted (its energy figures include the
    /// separations' jumps; see `stages` for the energy).
    pub whole: Audit,
    /// The stages in time order.
    pub stages: Vec<StageAudit>,
    /// The separations in time order.
    pub separations: Vec<SeparationCheck>,
}

/// The effective mass μ of cover `c` leaving the bodies on board at row `i` of `flight`:
/// 1/μ = 1/m_c + 1/M + (ρ′ × n)ᵀ I⁻¹ (ρ′ × n), with M and I (about its CoM) of the rest —
/// the satellite, the IPS and the covers still attached at that row — ρ′ from the rest's CoM
/// to the cover's, n = R0 e_k (docs/physics.md §11).
pub fn effective_mass_kg(
    scenario: &Scenario,
    case: &Case,
    flight: &FlightTrajectory,
    i: usize,
    c: usize,
) -> Result<f64, CompareError> {
    let s = &scenario.for_case(case);
    let sample = &flight.trajectory.samples[i];
    let t = sample.t_s;
    let plan = case.flight.as_ref();
    let mut rest: Vec<(f64, Matrix3<f64>, BodyState)> = Vec::new();
    for (b, body) in sample.bodies.iter().enumerate() {
        let (m, j) = if b == 0 {
            (s.satellite.mass_kg, s.satellite.inertia_kg_m2)
        } else {
            let mp = match case.model {
                ModelKind::Unfold => s.unfold_pack_mass_properties(b - 1),
                ModelKind::Expand => s.expand_ips_mass_properties_of(b - 1),
            };
            (mp.mass_kg, mp.inertia_kg_m2)
        };
        rest.push((m, j, *body));
    }
    for (d, body) in flight.covers[i].iter().enumerate() {
        let attached = plan.is_some_and(|p| p.separation_s.get(d).is_some_and(|&ts| t < ts));
        if d != c && attached {
            let (mp, _) = s.cover_mass_properties(d);
            rest.push((mp.mass_kg, mp.inertia_kg_m2, *body));
        }
    }
    let mass: f64 = rest.iter().map(|r| r.0).sum();
    let com = rest.iter().map(|r| r.2.r_m * r.0).sum::<Vector3<f64>>() / mass;
    let mut inertia = Matrix3::zeros();
    for (m, j, b) in &rest {
        let q = unit(&b.q).ok_or_else(|| CompareError::DegenerateQuaternion {
            what: "flight".into(),
            body: "a body on board".into(),
            t_s: t,
        })?;
        let r = q.to_rotation_matrix();
        let d = b.r_m - com;
        inertia += r.matrix() * j * r.matrix().transpose()
            + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m;
    }
    let q0 = unit(&sample.bodies[0].q).ok_or_else(|| CompareError::DegenerateQuaternion {
        what: "flight".into(),
        body: "sat".into(),
        t_s: t,
    })?;
    let n = q0 * s.cover_separation_direction(c);
    let arm = (flight.covers[i][c].r_m - com).cross(&n);
    let inv_i = inertia.try_inverse().unwrap_or_else(Matrix3::zeros);
    let (mc, _) = s.cover_mass_properties(c);
    Ok(1.0 / (1.0 / mc.mass_kg + 1.0 / mass + arm.dot(&(inv_i * arm))))
}

/// Audit the flight `case` from its trajectory and covers (see the module docs).
pub fn audit_flight(
    scenario: &Scenario,
    case: &Case,
    flight: &FlightTrajectory,
) -> Result<FlightAudit, CompareError> {
    let whole = audit_with(scenario, case, &flight.trajectory, Some(&flight.covers))?;
    let t = &whole.series.t_s;
    let e = whole.series.energy_j();
    let plan = case.flight.clone().unwrap_or(spinsat_scenario::FlightPlan {
        separation_s: Vec::new(),
        deploy_s: 0.0,
    });
    let seps = plan.separations();
    let row_at = |ts: f64| t.partition_point(|&x| x < ts - 1e-12 * ts.abs().max(1.0));
    // Stage boundaries: each separation's row, then the deployment.
    let mut bounds: Vec<(usize, String)> = vec![(0, "stowed flight".into())];
    for &(c, ts) in &seps {
        bounds.push((row_at(ts), format!("after cover {}", c + 1)));
    }
    bounds.push((row_at(plan.deploy_s), "deployment and free flight".into()));
    bounds.dedup_by_key(|b| b.0);
    let n = t.len();
    let mut stages = Vec::new();
    for (j, (from, name)) in bounds.iter().enumerate() {
        let to = bounds.get(j + 1).map_or(n, |b| b.0);
        if *from >= to {
            continue;
        }
        let (p0, h0) = (
            whole.series.momentum_n_s[0],
            whole.series.angular_momentum_n_m_s[0],
        );
        let dp = (*from..to)
            .map(|i| (whole.series.momentum_n_s[i] - p0).norm())
            .fold(0.0, f64::max);
        let dh = (*from..to)
            .map(|i| (whole.series.angular_momentum_n_m_s[i] - h0).norm())
            .fold(0.0, f64::max);
        let (mut low, mut rise) = (e[*from], 0.0_f64);
        for &x in &e[*from..to] {
            low = low.min(x);
            rise = rise.max(x - low);
        }
        stages.push(StageAudit {
            name: name.clone(),
            t_from_s: t[*from],
            t_to_s: t[to - 1],
            rows: to - from,
            momentum_drift_rel: ratio(dp, whole.momentum_scale_n_s),
            angular_momentum_drift_rel: ratio(dh, h0.norm()),
            energy_rise_rel: ratio(rise, e[*from]),
            energy_change_rel: ratio(e[to - 1] - e[*from], e[*from]),
        });
    }
    let mut separations = Vec::new();
    for &(c, ts) in &seps {
        let i = row_at(ts);
        if i == 0 || i >= n {
            continue;
        }
        let mu = effective_mass_kg(scenario, case, flight, i, c)?;
        let dv = scenario.covers[c].separation_speed_m_s;
        separations.push(SeparationCheck {
            cover: c,
            t_s: t[i],
            energy_jump_j: e[i] - e[i - 1],
            expected_j: 0.5 * mu * dv * dv,
            effective_mass_kg: mu,
        });
    }
    Ok(FlightAudit {
        whole,
        stages,
        separations,
    })
}
