//! A whole flight in rapier (docs/physics.md §11), model U or E. The stowed flight is one
//! rigid body — the satellite with its stowed IPS and attached covers, parry mass properties
//! and the covers' given inertias — whose covers leave at their instants: each becomes a free
//! rapier body, the rest takes the opposite impulse, both sized from this crate's own
//! composite of the rest (J = μ ΔV, 1/μ = 1/m_c + 1/M + (ρ′ × n)ᵀ I⁻¹ (ρ′ × n)). At the
//! deployment the satellite's state is handed to the deployment's own machinery:
//!
//! * model U: the multibody (the packs stowed, kinematic until their release), the
//!   departed covers riding along as free bodies, to the end of the flight; a Richardson
//!   pair extrapolates every row, covers included;
//! * model E: the run of `expand` started at the deployment from the handed-over state
//!   (every IPS locked until its release), its pair extrapolated on its stop events as in
//!   a case. Nothing acts on a departed cover, so the covers go on in the stowed flight's
//!   own world (the satellite left there is no longer looked at), on the rows the
//!   deployment delivered; their pair is extrapolated row by row.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::{PhysicsWorld, RigidBodyHandle};
use spinsat_scenario::{BodyState, Case, FlightPlan, FlightTrajectory, ModelKind, Scenario};

use crate::convert::{q_from, uq_from, v_from, v_to};
use crate::expand;
use crate::model::{ExpandModel, Inertial, InitialState, UnfoldModel};
use crate::richardson::Richardson;
use crate::run::{RunOutput, body_state, composite_states};
use crate::schedule::insert_times;
use crate::settings::Deadline;
use crate::simulate::{check_case, check_expand_step, output_times};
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

/// The satellite with every IPS stowed, and where each stowed IPS sits: CoM in B0 and
/// attitude relative to B0.
#[derive(Clone, Debug)]
struct StowedBase {
    composite: Inertial,
    poses: Vec<(Vector3<f64>, UnitQuaternion<f64>)>,
}

impl StowedBase {
    fn unfold(model: &UnfoldModel) -> StowedBase {
        StowedBase {
            composite: model.composite(&vec![true; model.n]),
            poses: (0..model.n)
                .map(|k| {
                    (
                        model.pack_com_m(k, model.alpha0_rad),
                        UnfoldModel::relative_attitude(model.alpha0_rad),
                    )
                })
                .collect(),
        }
    }

    fn expand(model: &ExpandModel) -> StowedBase {
        StowedBase {
            composite: model.composite(&vec![true; model.n]),
            poses: model
                .stowed_m
                .iter()
                .map(|&r| (r, UnitQuaternion::identity()))
                .collect(),
        }
    }
}

/// The stowed flight: the satellite, its stowed IPS and attached covers as one body.
struct Stowed<'m> {
    base: &'m StowedBase,
    covers: &'m [CoverBody],
    world: PhysicsWorld,
    body: RigidBodyHandle,
    attached: Vec<bool>,
    free: Vec<Option<RigidBodyHandle>>,
    composite: Inertial,
}

impl<'m> Stowed<'m> {
    fn new(
        base: &'m StowedBase,
        initial: InitialState,
        covers: &'m [CoverBody],
        dt_s: f64,
        substeps: usize,
    ) -> Self {
        let mut world = new_world(dt_s, substeps);
        let attached = vec![true; covers.len()];
        let composite = composite(base, covers, &attached);
        let body = insert_body(&mut world, stowed_composite(&initial, &composite));
        Stowed {
            base,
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
        self.composite = composite(self.base, self.covers, &self.attached);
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

/// The satellite with every IPS stowed and the `attached` covers, in B0.
fn composite(base: &StowedBase, covers: &[CoverBody], attached: &[bool]) -> Inertial {
    let mut parts = vec![base.composite];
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
        composite_states(
            &self.world,
            self.body,
            &self.composite.com_m,
            &vec![None; self.base.poses.len()],
            |k| self.base.poses[k],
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

/// The reference trajectory of the flight `case`, model U or E (see the module docs).
pub fn simulate_flight(
    scenario: &Scenario,
    case: &Case,
    settings: &ReferenceSettings,
) -> Result<FlightTrajectory, ReferenceError> {
    settings.validate()?;
    check_case(scenario, case)?;
    let Some(plan) = &case.flight else {
        return Err(ReferenceError::BadScenario {
            message: format!(
                "case `{}` is not a flight ([[flight]]): run it with `simulate`",
                case.name
            ),
        });
    };
    match case.model {
        ModelKind::Unfold => unfold_flight(scenario, case, plan, settings),
        ModelKind::Expand => expand_flight(scenario, case, plan, settings),
    }
}

/// The rows of the stowed flight: the case's rows before the deployment and the rows after
/// every separation.
fn stowed_rows(case: &Case, plan: &FlightPlan, release_s: &[f64], dt_s: f64) -> Vec<f64> {
    let mut outputs = output_times(case, release_s, dt_s);
    for &t in &plan.separation_s {
        let rows: Vec<f64> = case.event_output_times_s(t);
        insert_times(&mut outputs, &rows, 1e-12);
    }
    outputs
}

/// The rows' covers of a Richardson pair, combined row by row.
fn combine_covers(
    fine: &[Vec<BodyState>],
    coarse: &[Vec<BodyState>],
    ratio: f64,
) -> Vec<Vec<BodyState>> {
    fine.iter()
        .zip(coarse)
        .map(|(f, c)| {
            f.iter()
                .zip(c)
                .map(|(a, b)| a.richardson(b, ratio))
                .collect()
        })
        .collect()
}

fn unfold_flight(
    scenario: &Scenario,
    case: &Case,
    plan: &FlightPlan,
    settings: &ReferenceSettings,
) -> Result<FlightTrajectory, ReferenceError> {
    let mut model = UnfoldModel::new(scenario, case);
    model.deadline = Deadline::start(&settings.budget);
    let covers = covers_of(scenario, case);
    let outputs = stowed_rows(case, plan, &model.release_s, settings.dt_s);
    let run = |dt: f64| {
        run_unfold_flight(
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
    Ok(FlightTrajectory {
        trajectory: spinsat_scenario::Trajectory { samples },
        covers: combine_covers(&fine.extras, &coarse.extras, ratio),
    })
}

/// The stowed flight at step `dt_s` to the deployment, rows at `outputs` before it; the
/// world is returned at the deployment. `driver` steps it (its IPS never released).
fn stowed_flight<'m>(
    base: &'m StowedBase,
    driver: &UnfoldModel,
    covers: &'m [CoverBody],
    outputs: &[f64],
    deploy_s: f64,
    dt_s: f64,
    substeps: usize,
) -> Result<(Stowed<'m>, RunOutput), ReferenceError> {
    let before: Vec<f64> = outputs.iter().copied().filter(|&t| t < deploy_s).collect();
    let mut stowed = Stowed::new(base, driver.initial, covers, dt_s, substeps);
    let out = drive(
        &mut stowed,
        driver,
        &before,
        dt_s,
        Span {
            t0_s: 0.0,
            t_end_s: before.last().copied().unwrap_or(0.0),
            stop_s: deploy_s,
        },
        &|_| {},
    )?;
    Ok((stowed, out))
}

/// The satellite's own state in a stowed flight's world, as a state to start from.
fn hand_over(stowed: &Stowed) -> InitialState {
    let sat = stowed.bodies()[0];
    InitialState {
        r_m: sat.r_m,
        v_m_s: sat.v_m_s,
        q: UnitQuaternion::from_quaternion(sat.q),
        w_rad_s: sat.w_rad_s,
    }
}

/// One run of model U's flight at step `dt_s`: the stowed flight to the deployment, then
/// the multibody from the satellite's state there.
fn run_unfold_flight(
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
    let base = StowedBase::unfold(model);
    let (stowed, mut first) =
        stowed_flight(&base, model, covers, outputs, deploy_s, dt_s, substeps)?;
    // The hand-over: the satellite's own state, the departed covers as free bodies.
    let init = hand_over(&stowed);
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

fn expand_flight(
    scenario: &Scenario,
    case: &Case,
    plan: &FlightPlan,
    settings: &ReferenceSettings,
) -> Result<FlightTrajectory, ReferenceError> {
    let deadline = Deadline::start(&settings.budget);
    let mut model = ExpandModel::new(scenario, case);
    model.deadline = deadline;
    let ratio = settings.richardson_ratio as f64;
    let (dt, pair) = (settings.expand_dt_s, settings.expand_richardson);
    if pair {
        check_expand_step(&model, dt * ratio, "expand_dt_s (× richardson_ratio)")?;
    } else {
        check_expand_step(&model, dt, "expand_dt_s")?;
    }
    let base = StowedBase::expand(&model);
    // The stowed flight is stepped by model U's loop, with a driver that releases nothing
    // and never latches (it only carries the satellite's mass properties and the budget).
    let mut driver = UnfoldModel::new(scenario, case);
    driver.release_s = vec![f64::INFINITY; driver.n];
    driver.latch = false;
    driver.deadline = deadline;
    let covers = covers_of(scenario, case);
    let outputs = stowed_rows(case, plan, &model.release_s, dt);
    let stowed_energy = expand::stowed_energy_j(&model);
    let stage = |dt_s: f64| {
        let (stowed, mut out) =
            stowed_flight(&base, &driver, &covers, &outputs, plan.deploy_s, dt_s, 1)?;
        for s in &mut out.samples {
            s.hinges.clear();
            s.e_spring_j = stowed_energy;
        }
        let mut m = model.clone();
        m.initial = hand_over(&stowed);
        m.start_s = plan.deploy_s;
        Ok::<_, ReferenceError>((stowed, out, m))
    };
    let end_s = crate::simulate::end_of(case);
    let refine = settings.expand_pulse_refinement;
    let (mut stowed_f, out_f, model_f) = stage(dt)?;
    let mut coarse = if pair { Some(stage(dt * ratio)?) } else { None };
    let (run_f, _) = expand::run(&model_f, dt, refine, end_s, &[], &|_| {})?;
    let run_c = match &coarse {
        Some((_, _, m)) => Some(expand::run(m, dt * ratio, refine, end_s, &[], &|_| {})?.0),
        None => None,
    };
    let d = expand::deliver(
        &model_f,
        case,
        &run_f,
        run_c.as_ref().map(|c| (c, ratio)),
        None,
    )?;
    let rows: Vec<f64> = d.samples.iter().map(|s| s.t_s).collect();
    // The departed covers on the deployment's rows, in the stowed flight's world.
    let covers_after = |stowed: &mut Stowed, dt_s: f64| {
        drive(
            stowed,
            &driver,
            &rows,
            dt_s,
            Span {
                t0_s: plan.deploy_s,
                t_end_s: rows.last().copied().unwrap_or(plan.deploy_s),
                stop_s: f64::INFINITY,
            },
            &|_| {},
        )
    };
    let after_f = covers_after(&mut stowed_f, dt)?;
    let (mut samples, cover_rows) = match coarse.as_mut() {
        Some((stowed_c, out_c, _)) if d.extrapolated => {
            let after_c = covers_after(stowed_c, dt * ratio)?;
            let mut samples = richardson::extrapolate(&out_f.samples, &out_c.samples, ratio)?;
            for s in &mut samples {
                s.e_spring_j = stowed_energy;
            }
            let mut cover_rows = combine_covers(&out_f.extras, &out_c.extras, ratio);
            cover_rows.extend(combine_covers(&after_f.extras, &after_c.extras, ratio));
            (samples, cover_rows)
        }
        // A single run, or a pair whose events did not match (the deployment is then the
        // fine run's, and so is the rest).
        _ => {
            let mut cover_rows = out_f.extras;
            cover_rows.extend(after_f.extras);
            (out_f.samples, cover_rows)
        }
    };
    samples.extend(d.samples);
    if cover_rows.len() != samples.len() {
        return Err(internal("the covers' rows do not match the flight's"));
    }
    Ok(FlightTrajectory {
        trajectory: spinsat_scenario::Trajectory { samples },
        covers: cover_rows,
    })
}
