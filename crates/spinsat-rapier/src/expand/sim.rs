//! The rapier world of model E: the satellite (carrying its locked IPS) and the released
//! IPS as free bodies; releases, the connection forces put on the bodies, one step, and the
//! saved body states a step is redone from.

use nalgebra::{UnitQuaternion, Vector3};
use rapier3d_f64::prelude::{PhysicsWorld, Pose, RigidBodyBuilder, RigidBodyHandle, Vector};
use spinsat_scenario::BodyState;

use super::law::{Connection, connection};
use crate::convert::{pose, uq_from, v_from, v_to};
use crate::model::{ExpandModel, Inertial};
use crate::run::{RowFlags, composite_states, unit};
use crate::unfold::{insert_body, new_world, stowed_composite};

/// Saved kinematic state of every rapier body (for redoing a step): the satellite, then
/// the released IPS in index order — so that it can also be restored into another world
/// built with the same releases.
#[derive(Clone)]
pub(super) struct Saved {
    bodies: Vec<(Pose, Vector, Vector)>,
}

pub(super) struct ExpandSim<'m> {
    model: &'m ExpandModel,
    world: PhysicsWorld,
    sat: RigidBodyHandle,
    ips: Vec<Option<RigidBodyHandle>>,
    pub(super) flags: RowFlags,
    composite: Inertial,
}

impl<'m> ExpandSim<'m> {
    pub(super) fn new(model: &'m ExpandModel, dt_s: f64) -> ExpandSim<'m> {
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

    pub(super) fn release(&mut self, k: usize) {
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
                .additional_mass_properties(model.spheres[k].to_parry())
                .linvel(v_to(&(v_com + w_n.cross(&(r_k - com_old)))))
                .angvel(v_to(&w_n))
                .can_sleep(false)
                .gyroscopic_forces_enabled(true),
        );
        self.ips[k] = Some(body);
    }

    pub(super) fn bodies(&self) -> Vec<BodyState> {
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
    pub(super) fn connections(&self, bodies: &[BodyState]) -> Vec<Option<Connection>> {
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
    pub(super) fn apply(&mut self, conns: &[Option<Connection>], bodies: &[BodyState]) {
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

    fn handles(&self) -> impl Iterator<Item = RigidBodyHandle> + '_ {
        std::iter::once(self.sat).chain(self.ips.iter().flatten().copied())
    }

    pub(super) fn save(&self) -> Saved {
        Saved {
            bodies: self
                .handles()
                .map(|h| {
                    let rb = &self.world.bodies[h];
                    (*rb.position(), rb.linvel(), rb.angvel())
                })
                .collect(),
        }
    }

    /// Restore saved body states; the world must hold the same bodies (same releases).
    pub(super) fn restore(&mut self, saved: &Saved) {
        let handles: Vec<RigidBodyHandle> = self.handles().collect();
        debug_assert_eq!(handles.len(), saved.bodies.len());
        for (h, (p, v, w)) in handles.into_iter().zip(&saved.bodies) {
            let rb = &mut self.world.bodies[h];
            rb.set_position(*p, false);
            rb.set_linvel(*v, false);
            rb.set_angvel(*w, false);
        }
    }

    pub(super) fn step(&mut self, h_s: f64) {
        self.world.integration_parameters.dt = h_s;
        self.world.step();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use spinsat_scenario::Scenario;

    fn model() -> ExpandModel {
        let scenario = Scenario::paper();
        let case = scenario.case("expand-te0.01").unwrap().clone();
        ExpandModel::new(&scenario, &case)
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
