//! Model E in rapier: the satellite and n spheres as free rigid bodies; every connection is a
//! force/torque pair that this module computes from the body states at the start of each
//! step and applies to both bodies (rapier integrates them, forces held over the step).
//!
//! * 6-DOF spring–damper (paper eq. 11 as refined in docs/physics.md §4): on IPS k at its
//!   CoM, in Bk, F = −g_Δ − (ΞẎ)_Δ, M = Δ × g_Δ − J_r⁻ᵀ(θ) g_θ − (ΞẎ)_θ with g = K(Δ, θ),
//!   Ẏ = (Δ̇, ω_rel); the opposite wrench acts on the satellite at the same point.
//! * Stop: a tension-only tie from a_k (satellite) to the IPS CoM, T = k_stop δ + c_stop δ̇
//!   while taut, along the tie on both attachment points. Tightening (δ ↑ 0, or T ↑ 0 with
//!   δ > 0) and slackening (T ↓ 0) are *located*: a step that would cross a switching
//!   function is redone from the saved state with its length found by the Illinois method, so
//!   every pulse starts and ends exactly on its event (the tension jumps to c_stop·δ̇ on the
//!   row of the tightening).
//! * Lock: until its release an IPS is part of the satellite's rigid body (its parry mass
//!   properties added at the stowed pose) — exact; at release it becomes a free body with the
//!   co-rotating velocity (zero relative velocity, no impulse).
//!
//! Rapier joints were not used for these laws: a joint motor acts on the relative motion of
//! its two anchor frames, so its damping would act on v_k − v(ξ_k) instead of docs'
//! Δ̇ (which differs by ω0 × Δ ≈ 3 m/s here), and its softness is scaled by the constraint's
//! effective mass; a rope/limit joint is a soft constraint, not k_stop δ + c_stop δ̇. Applied
//! forces reproduce the law exactly; the only error left is the time step's.

use nalgebra::{Matrix3, UnitQuaternion, Vector3, Vector6};
use rapier3d_f64::prelude::{PhysicsWorld, Pose, RigidBodyBuilder, RigidBodyHandle, Vector};
use spinsat_scenario::{BodyState, Case, Sample};

use crate::ReferenceError;
use crate::convert::{pose, uq_from, v_from, v_to};
use crate::model::{ExpandModel, Inertial};
use crate::run::{Pulse, RowFlags, RunOutput, StopEvent, check_states, composite_states, unit};
use crate::schedule::{Clock, insert_times};
use crate::unfold::{insert_body, new_world, stowed_composite};

/// The connection law of one IPS evaluated at one state.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Connection {
    /// Force on the IPS at its CoM, N frame, N.
    pub f_ips_n: Vector3<f64>,
    /// Torque on the IPS about its CoM, N frame, N·m.
    pub m_ips_n: Vector3<f64>,
    /// Force on the satellite, N frame, N.
    pub f_sat_n: Vector3<f64>,
    /// Torque on the satellite about the satellite's CoM, N frame, N·m.
    pub m_sat_n: Vector3<f64>,
    /// Tie stretch δ = s − L_max, m.
    pub delta_m: f64,
    /// Tie stretch rate δ̇, m/s.
    #[allow(dead_code)] // read by the tests
    pub delta_dot_m_s: f64,
    /// Tension if the tie were taut, k δ + c δ̇, N.
    pub tension_if_taut_n: f64,
    /// Tension applied (0 when slack), N.
    pub tension_n: f64,
    /// Spring + stop potential, J.
    pub energy_j: f64,
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// J_r⁻ᵀ(θ): with dθ/dt = J_r⁻¹(θ) ω_rel the torque conjugate to ∂V/∂θ is −J_r⁻ᵀ ∂V/∂θ.
/// J_r⁻¹ = I + ½[θ]× + (1/θ² − (1 + cos θ)/(2 θ sin θ)) [θ]×².
fn right_jacobian_inv_transpose(theta: &Vector3<f64>) -> Matrix3<f64> {
    let a = theta.norm();
    let s = skew(theta);
    let c2 = if a < 1e-4 {
        1.0 / 12.0 + a * a / 720.0
    } else {
        1.0 / (a * a) - (1.0 + a.cos()) / (2.0 * a * a.sin())
    };
    let jr_inv = Matrix3::identity() + 0.5 * s + c2 * s * s;
    jr_inv.transpose()
}

/// The connection of IPS `k` (coupled formulation) at the given states.
pub(crate) fn connection(
    model: &ExpandModel,
    k: usize,
    sat: &BodyState,
    ips: &BodyState,
    taut: bool,
) -> Connection {
    let q0 = unit(&sat.q);
    let qk = unit(&ips.q);
    let dq = q0.inverse() * qk;
    let rho = q0.inverse() * (ips.r_m - sat.r_m);
    let delta = dq.inverse() * (rho - model.anchor_m[k]);
    let delta_dot = qk.inverse() * (ips.v_m_s - sat.v_m_s - q0 * sat.w_rad_s.cross(&rho));
    let theta = dq.scaled_axis();
    let w_rel = ips.w_rad_s - dq.inverse() * sat.w_rad_s;
    let y = Vector6::new(delta.x, delta.y, delta.z, theta.x, theta.y, theta.z);
    let y_dot = Vector6::new(
        delta_dot.x,
        delta_dot.y,
        delta_dot.z,
        w_rel.x,
        w_rel.y,
        w_rel.z,
    );
    let g = model.stiffness * y;
    let d = model.damping * y_dot;
    let g_delta = g.fixed_rows::<3>(0).into_owned();
    let g_theta = g.fixed_rows::<3>(3).into_owned();
    let f_k = -g_delta - d.fixed_rows::<3>(0);
    let m_k = delta.cross(&g_delta)
        - right_jacobian_inv_transpose(&theta) * g_theta
        - d.fixed_rows::<3>(3);
    let f_spring_n = qk * f_k;
    let m_spring_n = qk * m_k;

    // Stop tie from a_k to the IPS CoM.
    let a_n = sat.r_m + q0 * model.tie_m[k];
    let u = ips.r_m - a_n;
    let s = u.norm();
    let u_hat = if s > 0.0 { u / s } else { Vector3::zeros() };
    let v_a = sat.v_m_s + q0 * sat.w_rad_s.cross(&model.tie_m[k]);
    let delta_m = s - model.tie_length_m;
    let delta_dot_m_s = u_hat.dot(&(ips.v_m_s - v_a));
    let tension_if_taut_n = model.stop_k_n_per_m * delta_m + model.stop_c_n_s_per_m * delta_dot_m_s;
    let tension_n = if taut { tension_if_taut_n } else { 0.0 };
    let f_stop_n = -u_hat * tension_n;

    let lever_n = ips.r_m - sat.r_m;
    let energy_j = 0.5 * y.dot(&(model.stiffness * y))
        + if delta_m > 0.0 {
            0.5 * model.stop_k_n_per_m * delta_m * delta_m
        } else {
            0.0
        };
    Connection {
        f_ips_n: f_spring_n + f_stop_n,
        m_ips_n: m_spring_n,
        f_sat_n: -f_spring_n - f_stop_n,
        m_sat_n: -m_spring_n - lever_n.cross(&f_spring_n) - (a_n - sat.r_m).cross(&f_stop_n),
        delta_m,
        delta_dot_m_s,
        tension_if_taut_n,
        tension_n,
        energy_j,
    }
}

/// F_d, M_d (B0) and e_spring at one state. The released IPS act through their
/// connections; the locked ones ride with the satellite, so the satellite's acceleration
/// follows from the Newton–Euler equations of the composite (satellite + locked IPS) under
/// the released connections, and F_d = m0 a0, M_d = J0 ω̇0 + ω0 × J0 ω0 (lock loads included).
pub(crate) fn loads(
    model: &ExpandModel,
    bodies: &[BodyState],
    flags: &RowFlags,
) -> (Vector3<f64>, Vector3<f64>, f64) {
    let sat = &bodies[0];
    let q0 = unit(&sat.q);
    let mut f_b = Vector3::zeros();
    let mut m_b = Vector3::zeros();
    let mut energy_j = 0.0;
    for k in 0..model.n {
        if flags.released[k] {
            let c = connection(model, k, sat, &bodies[k + 1], flags.taut[k]);
            f_b += q0.inverse() * c.f_sat_n;
            m_b += q0.inverse() * c.m_sat_n;
            energy_j += c.energy_j;
        } else {
            energy_j += locked_energy_j(model, k);
        }
    }
    let locked: Vec<bool> = flags.released.iter().map(|r| !r).collect();
    let comp = model.composite(&locked);
    let w = sat.w_rad_s;
    let c = comp.com_m;
    let tau_c = m_b - c.cross(&f_b);
    let j_c = comp.inertia_kg_m2;
    let wdot = j_c
        .try_inverse()
        .map_or(Vector3::zeros(), |inv| inv * (tau_c - w.cross(&(j_c * w))));
    let a_c = f_b / comp.mass_kg;
    let a0 = a_c + wdot.cross(&(-c)) + w.cross(&w.cross(&(-c)));
    let j0 = model.satellite.inertia_kg_m2;
    let fd = a0 * model.satellite.mass_kg;
    let md = j0 * wdot + w.cross(&(j0 * w));
    (fd, md, energy_j)
}

/// Spring potential of a locked IPS (Δ = (stowed − anchor) in B0, θ = 0).
fn locked_energy_j(model: &ExpandModel, k: usize) -> f64 {
    let d = model.stowed_m[k] - model.anchor_m[k];
    let y = Vector6::new(d.x, d.y, d.z, 0.0, 0.0, 0.0);
    0.5 * y.dot(&(model.stiffness * y))
}

/// Saved kinematic state of every rapier body (for redoing a step).
#[derive(Clone)]
struct Saved {
    bodies: Vec<(RigidBodyHandle, Pose, Vector, Vector)>,
}

struct ExpandSim<'m> {
    model: &'m ExpandModel,
    world: PhysicsWorld,
    sat: RigidBodyHandle,
    ips: Vec<Option<RigidBodyHandle>>,
    flags: RowFlags,
    composite: Inertial,
}

impl<'m> ExpandSim<'m> {
    fn new(model: &'m ExpandModel, dt_s: f64) -> ExpandSim<'m> {
        let mut world = new_world(dt_s, 1);
        let init = model.initial;
        let locked = vec![true; model.n];
        let composite = model.composite(&locked);
        let sat = insert_body(&mut world, stowed_composite(&init, &composite));
        ExpandSim {
            model,
            world,
            sat,
            ips: vec![None; model.n],
            flags: RowFlags {
                released: vec![false; model.n],
                taut: vec![false; model.n],
            },
            composite,
        }
    }

    fn release(&mut self, k: usize) {
        if self.flags.released[k] {
            return;
        }
        let model = self.model;
        let rb = &self.world.bodies[self.sat];
        let r0 = v_from(rb.translation());
        let q0 = uq_from(*rb.rotation());
        let v_com = v_from(rb.linvel());
        let w_n = v_from(rb.angvel());
        let com_old = r0 + q0 * self.composite.com_m;
        self.flags.released[k] = true;
        let locked: Vec<bool> = self.flags.released.iter().map(|r| !r).collect();
        self.composite = model.composite(&locked);
        let com_new = r0 + q0 * self.composite.com_m;
        let r_k = r0 + q0 * model.stowed_m[k];
        let rb = &mut self.world.bodies[self.sat];
        rb.set_additional_mass_properties(self.composite.to_parry(), true);
        rb.recompute_mass_properties_from_colliders(&self.world.colliders);
        rb.set_linvel(v_to(&(v_com + w_n.cross(&(com_new - com_old)))), true);
        let body = insert_body(
            &mut self.world,
            RigidBodyBuilder::dynamic()
                .pose(pose(&r_k, &q0))
                .additional_mass_properties(model.sphere.to_parry())
                .linvel(v_to(&(v_com + w_n.cross(&(r_k - com_old)))))
                .angvel(v_to(&w_n))
                .can_sleep(false)
                .gyroscopic_forces_enabled(true),
        );
        self.ips[k] = Some(body);
    }

    fn bodies(&self) -> Vec<BodyState> {
        let model = self.model;
        composite_states(
            &self.world,
            self.sat,
            &self.composite.com_m,
            &self.ips,
            |k| (model.stowed_m[k], UnitQuaternion::identity()),
        )
    }

    /// Connection of every released IPS at the current state and regime.
    fn connections(&self, bodies: &[BodyState]) -> Vec<Option<Connection>> {
        (0..self.model.n)
            .map(|k| {
                self.flags.released[k].then(|| {
                    connection(
                        self.model,
                        k,
                        &bodies[0],
                        &bodies[k + 1],
                        self.flags.taut[k],
                    )
                })
            })
            .collect()
    }

    /// Put the connection forces of this state on the rapier bodies (held over the step).
    fn apply(&mut self, conns: &[Option<Connection>], bodies: &[BodyState]) {
        let r0 = bodies[0].r_m;
        let q0 = unit(&bodies[0].q);
        let com = r0 + q0 * self.composite.com_m;
        let mut f_sat = Vector3::zeros();
        let mut m_sat = Vector3::zeros(); // about the satellite CoM
        for (k, c) in conns.iter().enumerate() {
            let (Some(c), Some(h)) = (c, self.ips[k]) else {
                continue;
            };
            let rb = &mut self.world.bodies[h];
            rb.reset_forces(false);
            rb.reset_torques(false);
            rb.add_force(v_to(&c.f_ips_n), false);
            rb.add_torque(v_to(&c.m_ips_n), false);
            f_sat += c.f_sat_n;
            m_sat += c.m_sat_n;
        }
        let rb = &mut self.world.bodies[self.sat];
        rb.reset_forces(false);
        rb.reset_torques(false);
        rb.add_force(v_to(&f_sat), false);
        // rapier applies the force at the body's CoM (the composite's): move the torque there.
        rb.add_torque(v_to(&(m_sat - (com - r0).cross(&f_sat))), false);
    }

    fn save(&self) -> Saved {
        let mut handles = vec![self.sat];
        handles.extend(self.ips.iter().flatten());
        Saved {
            bodies: handles
                .into_iter()
                .map(|h| {
                    let rb = &self.world.bodies[h];
                    (h, *rb.position(), rb.linvel(), rb.angvel())
                })
                .collect(),
        }
    }

    fn restore(&mut self, saved: &Saved) {
        for (h, p, v, w) in &saved.bodies {
            let rb = &mut self.world.bodies[*h];
            rb.set_position(*p, false);
            rb.set_linvel(*v, false);
            rb.set_angvel(*w, false);
        }
    }

    fn step(&mut self, h_s: f64) {
        self.world.integration_parameters.dt = h_s;
        self.world.step();
    }
}

/// Which way a tie may switch during a step, with the function whose zero is the event
/// (negative before, positive after).
#[derive(Clone, Copy, Debug)]
enum Switch {
    /// Slack, δ ≤ 0: tightening when δ crosses 0.
    StretchUp,
    /// Slack, δ > 0 but k δ + c δ̇ ≤ 0: tightening when the would-be tension crosses 0.
    TensionUp,
    /// Taut: slackening when the tension falls to 0.
    TensionDown,
}

impl Switch {
    fn of(c: &Connection, taut: bool) -> Switch {
        if taut {
            Switch::TensionDown
        } else if c.delta_m <= 0.0 {
            Switch::StretchUp
        } else {
            Switch::TensionUp
        }
    }

    /// The event function (≤ 0 before, > 0 once the tie has switched).
    fn value(self, c: &Connection) -> f64 {
        match self {
            Switch::StretchUp => {
                if c.delta_m > 0.0 && c.tension_if_taut_n <= 0.0 {
                    // Over-stretched but moving inwards: not taut (yet).
                    -f64::MIN_POSITIVE
                } else {
                    c.delta_m
                }
            }
            Switch::TensionUp => {
                if c.delta_m <= 0.0 {
                    c.delta_m.min(-f64::MIN_POSITIVE)
                } else {
                    c.tension_if_taut_n
                }
            }
            Switch::TensionDown => -c.tension_if_taut_n.min(c.delta_m * 1e30),
        }
    }
}

/// More stop events than this in one run is chattering, not physics.
const MAX_STOP_EVENTS: usize = 100_000;

/// Run model E at one step size. `outputs` are the base and release rows; when
/// `event_rows` is set every located tightening adds `case.event_output_times_s(t)` rows.
pub(crate) fn run(
    model: &ExpandModel,
    case: &Case,
    outputs: &[f64],
    event_rows: bool,
    dt_s: f64,
    pulse_refinement: usize,
    progress: &dyn Fn(f64),
) -> Result<RunOutput, ReferenceError> {
    let clock = Clock::new(dt_s);
    // Inside a stop pulse the step is dt/pulse_refinement, on the same grid.
    let fine_clock = Clock {
        dt_s: dt_s / pulse_refinement as f64,
        tol_s: clock.tol_s / pulse_refinement as f64,
    };
    let pulse_window_s = model.stop_pulse_window_s();
    let mut pulse_until_s = vec![f64::NEG_INFINITY; model.n];
    let mut outputs = outputs.to_vec();
    let end_s = *outputs.last().ok_or_else(|| ReferenceError::Rapier {
        message: "no output instants".into(),
    })?;
    let mut sim = ExpandSim::new(model, dt_s);
    let mut out = RunOutput::default();
    let mut t_s = 0.0;
    let mut next_out = 0;
    let report_every = ((end_s / dt_s) as u64 / 200).max(1);
    // Open pulses: index into out.impulses_n_s per IPS.
    let mut open_pulse: Vec<Option<usize>> = vec![None; model.n];
    loop {
        for k in 0..model.n {
            if !sim.flags.released[k] && model.release_s[k] <= t_s + clock.tol_at(t_s) {
                sim.release(k);
            }
        }
        let now = sim.bodies();
        check_states(t_s, &now)?;
        let conns = sim.connections(&now);
        if next_out < outputs.len() && outputs[next_out] <= t_s + clock.tol_at(t_s) {
            let (fd_n, md_n_m, e_spring_j) = loads(model, &now, &sim.flags);
            out.samples.push(Sample {
                t_s: outputs[next_out],
                bodies: now.clone(),
                hinges: Vec::new(),
                fd_n,
                md_n_m,
                e_spring_j,
            });
            out.flags.push(sim.flags.clone());
            next_out += 1;
            if next_out >= outputs.len() {
                break;
            }
        }
        let next_release = (0..model.n)
            .filter(|&k| !sim.flags.released[k])
            .map(|k| model.release_s[k])
            .fold(f64::INFINITY, f64::min);
        let next_output = outputs.get(next_out).copied().unwrap_or(f64::INFINITY);
        let next_window_end = (0..model.n)
            .filter(|&k| open_pulse[k].is_some() && pulse_until_s[k] > t_s + clock.tol_at(t_s))
            .map(|k| pulse_until_s[k])
            .fold(f64::INFINITY, f64::min);
        let in_pulse =
            (0..model.n).any(|k| sim.flags.taut[k] && t_s < pulse_until_s[k] - clock.tol_at(t_s));
        let t_next = if in_pulse {
            fine_clock.next_end(t_s, next_release.min(next_output).min(next_window_end))
        } else {
            clock.next_end(t_s, next_release.min(next_output).min(next_window_end))
        };
        let h_full = t_next - t_s;

        let switches: Vec<Option<Switch>> = conns
            .iter()
            .enumerate()
            .map(|(k, c)| c.as_ref().map(|c| Switch::of(c, sim.flags.taut[k])))
            .collect();
        let saved = sim.save();
        sim.apply(&conns, &now);
        sim.step(h_full);
        out.steps += 1;

        // Did a tie switch within the step? Locate the earliest switch.
        let after = sim.bodies();
        let crossed = |sim: &ExpandSim, bodies: &[BodyState]| -> Vec<usize> {
            (0..model.n)
                .filter(|&k| {
                    switches[k].is_some_and(|s| {
                        let c = connection(model, k, &bodies[0], &bodies[k + 1], sim.flags.taut[k]);
                        s.value(&c) > 0.0
                    })
                })
                .collect()
        };
        let hits = crossed(&sim, &after);
        let mut h_taken = h_full;
        let mut event: Option<usize> = None;
        if !hits.is_empty() {
            let mut best = (h_full, hits[0]);
            for &k in &hits {
                let s = switches[k].unwrap_or(Switch::StretchUp);
                let f = |sim: &mut ExpandSim, h: f64| -> f64 {
                    sim.restore(&saved);
                    sim.apply(&conns, &now);
                    sim.step(h);
                    let b = sim.bodies();
                    let c = connection(model, k, &b[0], &b[k + 1], sim.flags.taut[k]);
                    s.value(&c)
                };
                let f_start = conns[k].as_ref().map_or(0.0, |c| s.value(c)).min(0.0);
                let h_k = illinois(&mut sim, f, f_start, h_full, fine_clock.tol_s.min(1e-13));
                if h_k < best.0 {
                    best = (h_k, k);
                }
            }
            h_taken = best.0;
            event = Some(best.1);
            sim.restore(&saved);
            sim.apply(&conns, &now);
            sim.step(h_taken);
        }
        let after = sim.bodies();
        // Tension impulse (trapezoid) of the open pulses over this step.
        for k in 0..model.n {
            if let (Some(i), Some(c0)) = (open_pulse[k], conns[k].as_ref()) {
                let c1 = connection(model, k, &after[0], &after[k + 1], true);
                let p = &mut out.pulses[i];
                p.impulse_n_s += 0.5 * (c0.tension_n + c1.tension_if_taut_n.max(0.0)) * h_taken;
                p.peak_n = p.peak_n.max(c1.tension_if_taut_n);
            }
        }
        t_s += h_taken;
        if h_taken == h_full {
            t_s = t_next;
        }
        for k in 0..model.n {
            if let Some(i) = open_pulse[k]
                && t_s >= pulse_until_s[k] - clock.tol_at(t_s)
            {
                out.pulses[i].t_end_s = t_s;
                open_pulse[k] = None;
            }
        }
        if let Some(k) = event {
            let taut = !sim.flags.taut[k];
            sim.flags.taut[k] = taut;
            let c = connection(model, k, &after[0], &after[k + 1], taut);
            out.events.push(StopEvent {
                ips: k + 1,
                t_s,
                tightening: taut,
                tension_n: c.tension_n,
            });
            if out.events.len() > MAX_STOP_EVENTS {
                return Err(ReferenceError::Diverged {
                    t_s,
                    body: spinsat_scenario::body_name(k + 1),
                    message: format!(
                        "its stop switched more than {MAX_STOP_EVENTS} times (chattering)"
                    ),
                });
            }
            if taut {
                pulse_until_s[k] = t_s + pulse_window_s;
                open_pulse[k] = Some(out.pulses.len());
                out.pulses.push(Pulse {
                    ips: k + 1,
                    t_start_s: t_s,
                    t_end_s: t_s,
                    impulse_n_s: 0.0,
                    peak_n: c.tension_n,
                });
                if event_rows {
                    let rows: Vec<f64> = case
                        .event_output_times_s(t_s)
                        .into_iter()
                        .filter(|&x| x < end_s)
                        .collect();
                    insert_times(&mut outputs, &rows, clock.tol_at(t_s));
                }
            } else {
                pulse_until_s[k] = f64::NEG_INFINITY;
                if let Some(i) = open_pulse[k].take() {
                    out.pulses[i].t_end_s = t_s;
                }
            }
        }
        if out.steps % report_every == 0 {
            progress((t_s / end_s).min(1.0));
        }
    }
    for (k, open) in open_pulse.iter().enumerate() {
        if let Some(i) = *open {
            out.pulses[i].t_end_s = t_s.min(pulse_until_s[k]);
        }
    }
    progress(1.0);
    Ok(out)
}

/// Smallest step length in (0, h_max] at which `f` turns positive (f(0) ≤ 0 < f(h_max)),
/// by the Illinois variant of regula falsi; returns the positive side of the final bracket.
fn illinois(
    sim: &mut ExpandSim,
    mut f: impl FnMut(&mut ExpandSim, f64) -> f64,
    f_start: f64,
    h_max: f64,
    tol_s: f64,
) -> f64 {
    let (mut a, mut fa) = (0.0, f_start);
    let (mut b, mut fb) = (h_max, f(sim, h_max));
    if fb <= 0.0 {
        return h_max;
    }
    let mut side = 0;
    for _ in 0..100 {
        if b - a <= tol_s {
            break;
        }
        let mut c = if fb - fa > 0.0 {
            b - fb * (b - a) / (fb - fa)
        } else {
            0.5 * (a + b)
        };
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let fc = f(sim, c);
        if fc > 0.0 {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::body_state;
    use nalgebra::{Matrix6, UnitQuaternion};
    use spinsat_scenario::Scenario;

    fn model() -> ExpandModel {
        let scenario = Scenario::paper();
        let case = scenario.case("expand-te0.01").unwrap().clone();
        ExpandModel::new(&scenario, &case)
    }

    fn states() -> (BodyState, BodyState) {
        let q0 = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3);
        let qk = q0 * UnitQuaternion::from_euler_angles(0.2, 0.1, -0.15);
        let sat = body_state(
            Vector3::new(0.01, -0.02, 0.03),
            Vector3::new(0.1, 0.2, -0.1),
            *q0.quaternion(),
            Vector3::new(10.0, 0.03, 0.03),
        );
        let ips = body_state(
            sat.r_m + q0 * Vector3::new(0.05, 0.85, 0.1),
            Vector3::new(-3.0, 4.0, 1.0),
            *qk.quaternion(),
            Vector3::new(9.0, 0.5, -0.2),
        );
        (sat, ips)
    }

    #[test]
    fn right_jacobian_maps_relative_rate_to_rotation_vector_rate() {
        // θ(δR·exp(ε ŵ)) = θ + ε J_r⁻¹(θ) w + O(ε²).
        let theta = Vector3::new(0.7, -0.4, 1.1);
        let w = Vector3::new(0.3, 0.8, -0.5);
        let eps = 1e-6;
        let r = UnitQuaternion::from_scaled_axis(theta);
        let plus = (r * UnitQuaternion::from_scaled_axis(w * eps)).scaled_axis();
        let minus = (r * UnitQuaternion::from_scaled_axis(-w * eps)).scaled_axis();
        let numeric = (plus - minus) / (2.0 * eps);
        let analytic = right_jacobian_inv_transpose(&theta).transpose() * w;
        assert!(
            (numeric - analytic).norm() < 1e-8,
            "{numeric} vs {analytic}"
        );
    }

    #[test]
    fn conservative_wrench_derives_from_the_potential() {
        // Anisotropic stiffness, no damping, stop slack: the force on the IPS is −∂V/∂r_k and
        // its torque −∂V/∂φ (φ a body-frame rotation of the IPS), by central differences.
        let mut m = model();
        let a = Matrix6::from_fn(|i, j| ((i * 7 + j * 3) % 5) as f64 - 2.0);
        m.stiffness = a * a.transpose() + Matrix6::identity() * 10.0;
        m.damping = Matrix6::zeros();
        let (sat, ips) = states();
        let c = connection(&m, 0, &sat, &ips, false);
        let v = |ips: &BodyState| connection(&m, 0, &sat, ips, false).energy_j;
        let h = 1e-6;
        for axis in 0..3 {
            let mut dr = Vector3::zeros();
            dr[axis] = h;
            let (mut p, mut q) = (ips, ips);
            p.r_m += dr;
            q.r_m -= dr;
            let f = -(v(&p) - v(&q)) / (2.0 * h);
            assert!(
                (f - c.f_ips_n[axis]).abs() < 1e-5 * c.f_ips_n.norm(),
                "force {axis}"
            );
            let qk = unit(&ips.q);
            let mut dphi = Vector3::zeros();
            dphi[axis] = h;
            p = ips;
            q = ips;
            p.q = *(qk * UnitQuaternion::from_scaled_axis(dphi)).quaternion();
            q.q = *(qk * UnitQuaternion::from_scaled_axis(-dphi)).quaternion();
            let m_body = -(v(&p) - v(&q)) / (2.0 * h);
            let m_analytic = qk.inverse() * c.m_ips_n;
            assert!(
                (m_body - m_analytic[axis]).abs() < 1e-5 * c.m_ips_n.norm(),
                "torque {axis}"
            );
        }
    }

    #[test]
    fn connection_is_an_action_reaction_pair() {
        // Zero net force and zero net torque about any point: angular momentum is exact.
        let m = model();
        let (sat, ips) = states();
        let c = connection(&m, 0, &sat, &ips, true);
        assert!((c.f_ips_n + c.f_sat_n).norm() < 1e-9 * c.f_ips_n.norm());
        let about_origin =
            c.m_ips_n + ips.r_m.cross(&c.f_ips_n) + c.m_sat_n + sat.r_m.cross(&c.f_sat_n);
        assert!(
            about_origin.norm() < 1e-9 * c.f_ips_n.norm(),
            "{about_origin}"
        );
        // Stop law T = k δ + c δ̇ along the tie.
        let expected = m.stop_k_n_per_m * c.delta_m + m.stop_c_n_s_per_m * c.delta_dot_m_s;
        assert_eq!(c.tension_n, expected);
    }

    #[test]
    fn dampers_never_deliver_power() {
        // Spring off: the connection's power on the pair, F·(v_k − v_sat(r_k)) + torques, is ≤ 0.
        let mut m = model();
        m.stiffness = Matrix6::zeros();
        let (sat, ips) = states();
        let c = connection(&m, 0, &sat, &ips, false);
        let q0 = unit(&sat.q);
        let w0_n = q0 * sat.w_rad_s;
        let wk_n = unit(&ips.q) * ips.w_rad_s;
        let power = c.f_ips_n.dot(&ips.v_m_s)
            + c.m_ips_n.dot(&wk_n)
            + c.f_sat_n.dot(&sat.v_m_s)
            + c.m_sat_n.dot(&w0_n);
        assert!(power <= 0.0, "{power}");
    }

    #[test]
    fn a_redone_step_is_bit_identical() {
        // Event location redoes steps from saved states: that must not perturb the run.
        let m = model();
        let mut sim = ExpandSim::new(&m, 1e-5);
        sim.release(0);
        for _ in 0..10 {
            let now = sim.bodies();
            let conns = sim.connections(&now);
            sim.apply(&conns, &now);
            sim.step(1e-5);
        }
        let now = sim.bodies();
        let conns = sim.connections(&now);
        let saved = sim.save();
        sim.apply(&conns, &now);
        sim.step(1e-5);
        let first = sim.bodies();
        sim.restore(&saved);
        sim.apply(&conns, &now);
        sim.step(3e-6);
        sim.restore(&saved);
        sim.apply(&conns, &now);
        sim.step(1e-5);
        assert_eq!(first, sim.bodies());
    }
}
