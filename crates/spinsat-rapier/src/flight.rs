//! A whole flight of model U in rapier (docs/physics.md §11). The stowed flight is one rigid
//! body — the satellite with its stowed packs and attached covers, parry mass properties and
//! the covers' given inertias — whose covers leave at their instants: each becomes a free
//! rapier body, the rest takes the opposite impulse, both sized from this crate's own
//! composite of the rest (J = μ ΔV, 1/μ = 1/m_c + 1/M + (ρ′ × n)ᵀ I⁻¹ (ρ′ × n)). At the
//! deployment the satellite's state is handed to the multibody of model U (the packs
//! stowed, kinematic until their release), the departed covers riding along as free bodies,
//! to the end of the flight. A Richardson pair extrapolates every row, covers included.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::{PhysicsWorld, RigidBodyHandle};
use spinsat_scenario::{BodyState, Case, FlightTrajectory, ModelKind, Scenario};

use crate::convert::{q_from, uq_from, v_from, v_to};
use crate::model::{Inertial, InitialState, UnfoldModel};
use crate::richardson::Richardson;
use crate::run::{RunOutput, body_state, composite_states};
use crate::schedule::insert_times;
use crate::settings::Deadline;
use crate::simulate::{check_case, output_times};
use crate::unfold::{
    MultibodySim, Span, UnfoldSim, drive, dynamic_body, insert_body, internal, new_world,
    stowed_composite,
};
use crate::{ReferenceError, ReferenceSettings, richardson};

/// A cover as this crate builds it.
#[derive(Clone, Copy, Debug)]
struct CoverBody {
    /// Mass and central inertia in B0 (its frame while attached), CoM in B0.
    inertial: Inertial,
    /// Separation direction e_k in B0.
    n: Vector3<f64>,
    speed_m_s: f64,
    t_s: f64,
}

fn covers_of(scenario: &Scenario, case: &Case) -> Vec<CoverBody> {
    let plan = case.flight.as_ref();
    scenario
        .covers
        .iter()
        .enumerate()
        .map(|(c, cover)| {
            let rot = scenario.ips.azimuth_rotation(cover.ips);
            let own = Inertial {
                mass_kg: cover.mass_kg,
                com_m: Vector3::zeros(),
                inertia_kg_m2: cover.inertia_ips_kg_m2,
            };
            CoverBody {
                inertial: own.placed(&(rot * cover.com_ips_m), &rot),
                n: scenario.ips.radial(cover.ips),
                speed_m_s: cover.separation_speed_m_s,
                t_s: plan.map_or(f64::INFINITY, |p| p.separation_s[c]),
            }
        })
        .collect()
}

/// The stowed flight: the satellite, its stowed packs and attached covers as one body.
struct Stowed<'m> {
    model: &'m UnfoldModel,
    covers: &'m [CoverBody],
    world: PhysicsWorld,
    body: RigidBodyHandle,
    attached: Vec<bool>,
    free: Vec<Option<RigidBodyHandle>>,
    composite: Inertial,
}

impl<'m> Stowed<'m> {
    fn new(model: &'m UnfoldModel, covers: &'m [CoverBody], dt_s: f64, substeps: usize) -> Self {
        let mut world = new_world(dt_s, substeps);
        let attached = vec![true; covers.len()];
        let composite = composite(model, covers, &attached);
        let body = insert_body(&mut world, stowed_composite(&model.initial, &composite));
        Stowed {
            model,
            covers,
            world,
            body,
            attached,
            free: vec![None; covers.len()],
            composite,
        }
    }

    /// Cover c leaves (docs/physics.md §11).
    fn separate(&mut self, c: usize) {
        let cover = self.covers[c];
        let rb = &self.world.bodies[self.body];
        let (r0, q0) = (v_from(rb.translation()), uq_from(*rb.rotation()));
        let (v_com, w) = (v_from(rb.linvel()), v_from(rb.angvel()));
        let com_old = r0 + q0 * self.composite.com_m;
        let r_c = r0 + q0 * cover.inertial.com_m;
        let v_c = v_com + w.cross(&(r_c - com_old));
        self.attached[c] = false;
        self.composite = composite(self.model, self.covers, &self.attached);
        let rest = self.composite;
        let com = r0 + q0 * rest.com_m;
        let rot = q0.to_rotation_matrix();
        let i_world = rot.matrix() * rest.inertia_kg_m2 * rot.matrix().transpose();
        let i_inv = i_world.try_inverse().unwrap_or_else(Matrix3::zeros);
        let n = q0 * cover.n;
        let arm = (r_c - com).cross(&n);
        let m_c = cover.inertial.mass_kg;
        let mu = 1.0 / (1.0 / m_c + 1.0 / rest.mass_kg + arm.dot(&(i_inv * arm)));
        let j = mu * cover.speed_m_s;
        let rb = &mut self.world.bodies[self.body];
        rb.set_additional_mass_properties(rest.to_parry(), true);
        rb.recompute_mass_properties_from_colliders(&self.world.colliders);
        let v_rest = v_com + w.cross(&(com - com_old)) - n * (j / rest.mass_kg);
        rb.set_linvel(v_to(&v_rest), true);
        rb.set_angvel(v_to(&(w - i_inv * arm * j)), true);
        let own = Inertial {
            com_m: Vector3::zeros(),
            ..cover.inertial
        };
        let handle = insert_body(
            &mut self.world,
            dynamic_body(&r_c, &q0, &own)
                .linvel(v_to(&(v_c + n * (j / m_c))))
                .angvel(v_to(&w)),
        );
        self.free[c] = Some(handle);
    }
}

/// The satellite with every pack stowed and the `attached` covers, in B0.
fn composite(model: &UnfoldModel, covers: &[CoverBody], attached: &[bool]) -> Inertial {
    let mut parts = vec![model.composite(&vec![true; model.n])];
    parts.extend(
        covers
            .iter()
            .zip(attached)
            .filter(|(_, a)| **a)
            .map(|(c, _)| c.inertial),
    );
    Inertial::composite(&parts)
}

fn free_state(world: &PhysicsWorld, h: RigidBodyHandle) -> BodyState {
    let rb = &world.bodies[h];
    let q = uq_from(*rb.rotation());
    body_state(
        v_from(rb.translation()),
        v_from(rb.linvel()),
        q_from(*rb.rotation()),
        q.inverse() * v_from(rb.angvel()),
    )
}

impl UnfoldSim for Stowed<'_> {
    fn release(&mut self, _k: usize) -> Result<(), ReferenceError> {
        Err(internal("a pack released before the deployment"))
    }

    fn bodies(&self) -> Vec<BodyState> {
        let m = self.model;
        composite_states(
            &self.world,
            self.body,
            &self.composite.com_m,
            &vec![None; m.n],
            |k| {
                (
                    m.pack_com_m(k, m.alpha0_rad),
                    UnfoldModel::relative_attitude(m.alpha0_rad),
                )
            },
        )
    }

    fn extras(&self) -> Vec<BodyState> {
        let sat = self.bodies()[0];
        let q0 = UnitQuaternion::from_quaternion(sat.q);
        let w_n = q0 * sat.w_rad_s;
        (0..self.covers.len())
            .map(|c| match self.free[c] {
                Some(h) => free_state(&self.world, h),
                None => {
                    let rho = q0 * self.covers[c].inertial.com_m;
                    body_state(
                        sat.r_m + rho,
                        sat.v_m_s + w_n.cross(&rho),
                        sat.q,
                        sat.w_rad_s,
                    )
                }
            })
            .collect()
    }

    fn step(&mut self, h_s: f64) {
        self.world.integration_parameters.dt = h_s;
        self.world.step();
    }

    fn next_action_s(&self, t_s: f64) -> f64 {
        self.covers
            .iter()
            .zip(&self.attached)
            .filter(|(c, a)| **a && c.t_s > t_s)
            .map(|(c, _)| c.t_s)
            .fold(f64::INFINITY, f64::min)
    }

    fn act(&mut self, t_s: f64, tol_s: f64) -> Result<(), ReferenceError> {
        for c in 0..self.covers.len() {
            if self.attached[c] && (self.covers[c].t_s - t_s).abs() <= tol_s {
                self.separate(c);
            }
        }
        Ok(())
    }
}

/// The reference trajectory of the flight `case` of model U (see the module docs).
pub fn simulate_flight(
    scenario: &Scenario,
    case: &Case,
    settings: &ReferenceSettings,
) -> Result<FlightTrajectory, ReferenceError> {
    settings.validate()?;
    check_case(scenario, case)?;
    let (Some(plan), ModelKind::Unfold) = (&case.flight, case.model) else {
        return Err(ReferenceError::BadScenario {
            message: format!(
                "case `{}`: the reference runs whole flights of model U",
                case.name
            ),
        });
    };
    let mut model = UnfoldModel::new(scenario, case);
    model.deadline = Deadline::start(&settings.budget);
    let covers = covers_of(scenario, case);
    let mut outputs = output_times(case, &model.release_s, settings.dt_s);
    for &t in &plan.separation_s {
        let rows: Vec<f64> = case.event_output_times_s(t);
        insert_times(&mut outputs, &rows, 1e-12);
    }
    let run = |dt: f64| {
        run_flight(
            &model,
            &covers,
            &outputs,
            plan.deploy_s,
            dt,
            settings.substeps,
        )
    };
    let fine = run(settings.dt_s)?;
    if !settings.richardson {
        return Ok(FlightTrajectory {
            trajectory: spinsat_scenario::Trajectory {
                samples: fine.samples,
            },
            covers: fine.extras,
        });
    }
    let ratio = settings.richardson_ratio as f64;
    let coarse = run(settings.dt_s * ratio)?;
    let mut samples = richardson::extrapolate(&fine.samples, &coarse.samples, ratio)?;
    for s in &mut samples {
        let alphas: Vec<f64> = s.hinges.iter().map(|h| h.alpha_rad).collect();
        s.e_spring_j = model.spring_energy_j(&alphas);
    }
    let covers = fine
        .extras
        .iter()
        .zip(&coarse.extras)
        .map(|(f, c)| {
            f.iter()
                .zip(c)
                .map(|(a, b)| a.richardson(b, ratio))
                .collect()
        })
        .collect();
    Ok(FlightTrajectory {
        trajectory: spinsat_scenario::Trajectory { samples },
        covers,
    })
}

/// One run of the flight at step `dt_s`: the stowed flight to the deployment, then the
/// multibody from the satellite's state there.
fn run_flight(
    model: &UnfoldModel,
    covers: &[CoverBody],
    outputs: &[f64],
    deploy_s: f64,
    dt_s: f64,
    substeps: usize,
) -> Result<RunOutput, ReferenceError> {
    let end = *outputs
        .last()
        .ok_or_else(|| internal("no output instants"))?;
    let before: Vec<f64> = outputs.iter().copied().filter(|&t| t < deploy_s).collect();
    let mut stowed = Stowed::new(model, covers, dt_s, substeps);
    let mut first = drive(
        &mut stowed,
        model,
        &before,
        dt_s,
        Span {
            t0_s: 0.0,
            t_end_s: before.last().copied().unwrap_or(0.0),
            stop_s: deploy_s,
        },
        &|_| {},
    )?;
    // The hand-over: the satellite's own state, the departed covers as free bodies.
    let sat = stowed.bodies()[0];
    let init = InitialState {
        r_m: sat.r_m,
        v_m_s: sat.v_m_s,
        q: UnitQuaternion::from_quaternion(sat.q),
        w_rad_s: sat.w_rad_s,
    };
    let mut sim = MultibodySim::new(model, &init, dt_s, substeps)?;
    for (c, state) in stowed.extras().iter().enumerate() {
        let q = UnitQuaternion::from_quaternion(state.q);
        let own = Inertial {
            com_m: Vector3::zeros(),
            ..covers[c].inertial
        };
        let h = sim.insert_free(
            dynamic_body(&state.r_m, &q, &own)
                .linvel(v_to(&state.v_m_s))
                .angvel(v_to(&(q * state.w_rad_s))),
        );
        sim.free.push(h);
    }
    let second = drive(
        &mut sim,
        model,
        outputs,
        dt_s,
        Span {
            t0_s: deploy_s,
            t_end_s: end,
            stop_s: f64::INFINITY,
        },
        &|_| {},
    )?;
    first.samples.extend(second.samples);
    first.extras.extend(second.extras);
    first.steps += second.steps;
    Ok(first)
}
