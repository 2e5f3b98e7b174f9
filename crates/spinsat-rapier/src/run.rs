//! What one rapier run produces before any extrapolation, and helpers shared by the models.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use spinsat_scenario::{BodyState, Sample, body_name};

use crate::ReferenceError;

/// Per-row facts a run knows besides the trajectory (needed to recompute the loads of an
/// extrapolated state).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct RowFlags {
    /// IPS k released (its lock gone) at this row.
    pub released: Vec<bool>,
    /// Model E: the stop tie of IPS k is taut at this row (the regime just after an event).
    pub taut: Vec<bool>,
}

/// A stop event of model E, located to the step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopEvent {
    /// IPS index, 1-based as in the CSV (`ips1` …).
    pub ips: usize,
    /// Instant of the event, s.
    pub t_s: f64,
    /// `true` for a tightening (the tie becomes taut), `false` for a slackening.
    pub tightening: bool,
    /// Tension just after the event, N (c_stop·δ̇ at a tightening, 0 at a slackening).
    pub tension_n: f64,
}

/// One stop pulse of model E: from a tightening to the next slackening of that tie, or to
/// the end of the pulse window (ten decay times of the tie's transient) if it stays taut.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pulse {
    /// IPS index, 1-based.
    pub ips: usize,
    /// Tightening instant, s.
    pub t_start_s: f64,
    /// End of the integration: the slackening, or the end of the pulse window, s.
    pub t_end_s: f64,
    /// Tension impulse ∫T dt over the pulse (trapezoid over the steps), N·s.
    pub impulse_n_s: f64,
    /// Peak tension over the pulse, N.
    pub peak_n: f64,
}

/// The disturbance on the satellite as rapier integrated it over one of its steps: from the
/// satellite's momentum change across the step (lock loads included), in B0 as the
/// trajectory's F_d, M_d — F_d = R0ᵀ m0 (v0⁺ − v0)/h, M_d = J0 ω̇0 + ω0 × J0 ω0 with
/// ω̇0 = R0ᵀ(R0⁺ω0⁺ − R0 ω0)/h. rapier holds the applied forces over the step, so this is the
/// load at the start of the step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepLoads {
    /// Start of the step, s.
    pub t_start_s: f64,
    /// Length of the step, s.
    pub step_s: f64,
    /// F_d, N.
    pub fd_n: Vector3<f64>,
    /// M_d, N·m.
    pub md_n_m: Vector3<f64>,
}

/// One run at one step size.
#[derive(Clone, Debug, Default)]
pub(crate) struct RunOutput {
    pub samples: Vec<Sample>,
    /// Per row, the bodies riding along (a flight's covers; empty otherwise).
    pub extras: Vec<Vec<BodyState>>,
    /// Model U: the hinges latched on a located crossing, (hinge, the crossing interpolated
    /// on its step), in time order.
    pub latches: Vec<(usize, f64)>,
    pub flags: Vec<RowFlags>,
    pub events: Vec<StopEvent>,
    pub pulses: Vec<Pulse>,
    pub steps: u64,
}

/// A body state from nalgebra parts.
pub(crate) fn body_state(
    r_m: Vector3<f64>,
    v_m_s: Vector3<f64>,
    q: Quaternion<f64>,
    w_rad_s: Vector3<f64>,
) -> BodyState {
    BodyState {
        r_m,
        v_m_s,
        q,
        w_rad_s,
    }
}

/// Body states of a satellite that carries its locked IPS as one rapier body `sat` (whose
/// CoM sits at `com_b0_m` in B0), followed by one state per IPS: a free IPS is its own
/// rapier body (`free[k]`), a locked one sits at `locked_pose(k)` = (CoM ρ_k in B0,
/// attitude δq_k relative to B0) and moves with the composite.
pub(crate) fn composite_states(
    world: &rapier3d_f64::prelude::PhysicsWorld,
    sat: rapier3d_f64::prelude::RigidBodyHandle,
    com_b0_m: &Vector3<f64>,
    free: &[Option<rapier3d_f64::prelude::RigidBodyHandle>],
    locked_pose: impl Fn(usize) -> (Vector3<f64>, UnitQuaternion<f64>),
) -> Vec<BodyState> {
    use crate::convert::{q_from, uq_from, v_from};
    let rb = &world.bodies[sat];
    let r0 = v_from(rb.translation());
    let q0 = uq_from(*rb.rotation());
    let w_n = v_from(rb.angvel());
    let w_b = q0.inverse() * w_n;
    let com = r0 + q0 * com_b0_m;
    let v_com = v_from(rb.linvel());
    let point_velocity = |p: &Vector3<f64>| v_com + w_n.cross(&(p - com));
    let mut out = vec![body_state(
        r0,
        point_velocity(&r0),
        q_from(*rb.rotation()),
        w_b,
    )];
    for (k, handle) in free.iter().enumerate() {
        match handle {
            Some(h) => {
                let rb = &world.bodies[*h];
                let qk = uq_from(*rb.rotation());
                out.push(body_state(
                    v_from(rb.translation()),
                    v_from(rb.linvel()),
                    q_from(*rb.rotation()),
                    qk.inverse() * v_from(rb.angvel()),
                ));
            }
            None => {
                let (rho, dq) = locked_pose(k);
                let r_k = r0 + q0 * rho;
                out.push(body_state(
                    r_k,
                    point_velocity(&r_k),
                    *(q0 * dq).quaternion(),
                    dq.inverse() * w_b,
                ));
            }
        }
    }
    out
}

/// The attitude of a stored body state as a unit quaternion.
pub(crate) fn unit(q: &Quaternion<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(*q)
}

/// Stop with an error naming the time and the body if any state is not finite or has run
/// away (|v| > 1e4 m/s, |ω| > 1e4 rad/s).
pub(crate) fn check_states(t_s: f64, bodies: &[BodyState]) -> Result<(), ReferenceError> {
    for (b, s) in bodies.iter().enumerate() {
        let finite = s
            .r_m
            .iter()
            .chain(s.v_m_s.iter())
            .chain(s.w_rad_s.iter())
            .all(|x| x.is_finite())
            && s.q.coords.iter().all(|x| x.is_finite());
        let runaway = s.v_m_s.norm() > 1e4 || s.w_rad_s.norm() > 1e4;
        if !finite || runaway {
            return Err(ReferenceError::Diverged {
                t_s,
                body: body_name(b),
                message: if finite {
                    format!(
                        "|v| = {:.3e} m/s, |ω| = {:.3e} rad/s",
                        s.v_m_s.norm(),
                        s.w_rad_s.norm()
                    )
                } else {
                    "state is not finite".into()
                },
            });
        }
    }
    Ok(())
}
