//! Model U in rapier: the satellite and n cuboid packs on revolute hinges about x through
//! P_k, hinge torque −I_h(Kα + Ξα̇), packs locked at α0 until their release.
//!
//! * [`JointKind::Multibody`]: one reduced-coordinate multibody (free root = satellite, one
//!   revolute link per pack). The hinge spring is the multibody's passive joint spring on
//!   AngX (k = I_h·K, rest 0) and the damper its per-DoF damping (c = I_h·Ξ), both
//!   integrated implicitly; the default damping 0.1 of every angular DoF (root spin included)
//!   is zeroed. A locked pack is a *kinematic* joint whose velocity stays 0 — an exact lock
//!   (its row is removed from the mass matrix); release clears the kinematic flag, which is
//!   release with zero relative velocity. (A joint motor would panic next to a kinematic DoF
//!   in rapier 0.36, hence the passive spring.)
//! * [`JointKind::Impulse`]: maximal coordinates. Until its release a pack is part of the
//!   satellite's rigid body (its parry mass properties added at the stowed pose — an exact
//!   lock); at release it becomes a body of its own with the co-rotating velocity, joined by a
//!   revolute impulse joint with a `ForceBased` position motor (target 0, k = I_h·K,
//!   c = I_h·Ξ).
//!
//! [`JointKind::Multibody`]: crate::JointKind::Multibody
//! [`JointKind::Impulse`]: crate::JointKind::Impulse

use nalgebra::{UnitQuaternion, Vector3};
use rapier3d_f64::prelude::{
    GenericJointBuilder, JointAxesMask, JointAxis, MotorModel, MultibodyIndex, PhysicsWorld, Pose,
    RigidBodyBuilder, RigidBodyHandle, Vector,
};
use spinsat_scenario::BodyState;

use crate::ReferenceError;
use crate::convert::{pose, q_from, uq_from, v_from, v_to};
use crate::model::{Inertial, InitialState, UnfoldModel};
use crate::run::{body_state, composite_states};

mod drive;
mod latch;

pub(crate) use drive::{Span, drive, loads_from_momentum, run};

/// A model-U world that can be stepped.
pub(crate) trait UnfoldSim {
    /// Unlock pack k (zero relative velocity).
    fn release(&mut self, k: usize) -> Result<(), ReferenceError>;
    /// Body states now: satellite, then packs.
    fn bodies(&self) -> Vec<BodyState>;
    /// One rapier step of length `h_s`.
    fn step(&mut self, h_s: f64);
    /// Steps after a release whose momentum change is not the connection load: a new
    /// impulse joint's first two steps carry a start-up transient of its solver (the same
    /// at one substep whatever the step, the second a hundredth of the first — the motion is
    /// unaffected, the error being one step's worth of velocity). The release row's loads are measured over the
    /// step after them (first order: the row then holds F_d(t + 2h)).
    fn release_transient_steps(&self) -> usize {
        0
    }
    /// Latch hinge k now (docs/physics.md §10): lock it with the impulse that keeps every
    /// other generalized momentum.
    fn lock(&mut self, _k: usize) -> Result<(), ReferenceError> {
        Err(internal(
            "a hinge latch needs the multibody joints (JointKind::Multibody)",
        ))
    }
    /// States of bodies that ride along besides the satellite and the packs (a flight's
    /// covers), in order.
    fn extras(&self) -> Vec<BodyState> {
        Vec::new()
    }
    /// The next scheduled action after `t_s` (a cover separation), s.
    fn next_action_s(&self, _t_s: f64) -> f64 {
        f64::INFINITY
    }
    /// Perform the actions scheduled at `t_s` (within `tol_s`).
    fn act(&mut self, _t_s: f64, _tol_s: f64) -> Result<(), ReferenceError> {
        Ok(())
    }
}

pub(crate) fn new_world(dt_s: f64, substeps: usize) -> PhysicsWorld {
    let mut world = PhysicsWorld {
        gravity: Vector::ZERO,
        ..Default::default()
    };
    world.integration_parameters.dt = dt_s;
    world.integration_parameters.num_solver_iterations = substeps;
    // No silent speed cap (rapier's default clamps |v| to 400 m/s): a blow-up must show.
    world.integration_parameters.normalized_max_linear_velocity = f64::MAX;
    world
}

/// Insert a body with its mass properties computed at once (rapier would compute them at
/// the body's first step; `mass()` reads 0 until then), awake, and without rapier's angular
/// speed cap (π/4 rad per step unless fast rotation is allowed).
pub(crate) fn insert_body(world: &mut PhysicsWorld, builder: RigidBodyBuilder) -> RigidBodyHandle {
    let handle = world.bodies.insert(builder);
    let rb = &mut world.bodies[handle];
    rb.recompute_mass_properties_from_colliders(&world.colliders);
    rb.set_allow_fast_rotation(true);
    rb.wake_up(true);
    handle
}

pub(crate) fn dynamic_body(
    r_m: &Vector3<f64>,
    q: &UnitQuaternion<f64>,
    body: &Inertial,
) -> RigidBodyBuilder {
    RigidBodyBuilder::dynamic()
        .pose(pose(r_m, q))
        .additional_mass_properties(body.to_parry())
        .can_sleep(false)
        .gyroscopic_forces_enabled(true)
}

/// The satellite with every IPS locked, as one rigid body at the initial state: the
/// satellite's velocity and spin, carried to the composite's CoM (off the satellite's).
pub(crate) fn stowed_composite(init: &InitialState, composite: &Inertial) -> RigidBodyBuilder {
    let w_n = init.q * init.w_rad_s;
    let com_n = init.q * composite.com_m;
    dynamic_body(&init.r_m, &init.q, composite)
        .linvel(v_to(&(init.v_m_s + w_n.cross(&com_n))))
        .angvel(v_to(&w_n))
}

// ----------------------------------------------------------------------------------------
// Reduced coordinates.
// ----------------------------------------------------------------------------------------

pub(crate) struct MultibodySim {
    world: PhysicsWorld,
    sat: RigidBodyHandle,
    packs: Vec<RigidBodyHandle>,
    multibody: MultibodyIndex,
    links: Vec<usize>,
    /// The model (mass properties for the latch's mass matrix).
    model: UnfoldModel,
    /// Free rapier bodies riding along (a flight's departed covers), in order.
    pub(crate) free: Vec<RigidBodyHandle>,
    /// Hinges that have latched.
    latched: Vec<bool>,
}

/// Root DoFs of the free satellite: (v, ω) in N.
const ROOT_DOFS: usize = 6;
/// Index of AngX in a joint's spatial layout.
const ANG_X: usize = 3;

impl MultibodySim {
    /// The satellite and its packs, every pack stowed, from the satellite state `init`.
    pub(crate) fn new(
        model: &UnfoldModel,
        init: &InitialState,
        dt_s: f64,
        substeps: usize,
    ) -> Result<MultibodySim, ReferenceError> {
        let mut world = new_world(dt_s, substeps);
        let init = *init;
        let sat = insert_body(
            &mut world,
            dynamic_body(&init.r_m, &init.q, &model.satellite),
        );
        let q_stowed = init.q * UnfoldModel::relative_attitude(model.alpha0_rad);
        let mut packs = Vec::with_capacity(model.n);
        for k in 0..model.n {
            let r = init.r_m + init.q * model.pack_com_m(k, model.alpha0_rad);
            let pack = insert_body(&mut world, dynamic_body(&r, &q_stowed, &model.packs[k]));
            // Frame 1 on the satellite at P_k, frame 2 on the pack at the hinge (−c_k from its
            // CoM), both unrotated: the joint coordinate about x is the hinge angle α.
            let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(Pose::from_translation(v_to(&model.hinge_m[k])))
                .local_frame2(Pose::from_translation(v_to(&(-model.lever_m[k]))))
                .build();
            world
                .multibody_joints
                .insert_kinematic(sat, pack, joint, true)
                .ok_or_else(|| internal("rapier refused the hinge of a pack"))?;
            packs.push(pack);
        }
        let root = *world
            .multibody_joints
            .rigid_body_link(sat)
            .ok_or_else(|| internal("the satellite is not in the multibody"))?;
        let links = packs
            .iter()
            .map(|p| world.multibody_joints.rigid_body_link(*p).map(|l| l.id))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| internal("a pack is not in the multibody"))?;
        let mb = world
            .multibody_joints
            .get_multibody_mut(root.multibody)
            .ok_or_else(|| internal("no multibody"))?;
        if mb.ndofs() != ROOT_DOFS + model.n {
            return Err(internal("unexpected number of multibody DoFs"));
        }
        // The default damping 0.1 on every angular DoF (the free root's spin included) is not
        // physics: zero it, then put the hinge dampers on the hinge DoFs.
        mb.damping_mut().fill(0.0);
        let mut displacement = vec![0.0; mb.ndofs()];
        for k in 0..model.n {
            let link = mb
                .link_mut(links[k])
                .ok_or_else(|| internal("missing link"))?;
            link.joint
                .set_spring(ANG_X, model.spring_n_m_per_rad[k], 0.0);
            mb.damping_mut()[ROOT_DOFS + k] = model.damper_n_m_s_per_rad[k];
            displacement[ROOT_DOFS + k] = model.alpha0_rad;
        }
        // Check the DoF layout (root, then one DoF per pack in insertion order).
        for (k, &id) in links.iter().enumerate() {
            mb.generalized_velocity_mut().fill(0.0);
            mb.generalized_velocity_mut()[ROOT_DOFS + k] = 1.0;
            let link = mb.link(id).ok_or_else(|| internal("missing link"))?;
            if mb.joint_velocity(link).len() != 1 || mb.joint_velocity(link)[0] != 1.0 {
                return Err(internal("unexpected multibody DoF layout"));
            }
        }
        mb.apply_displacements(&displacement);
        let w_n = init.q * init.w_rad_s;
        {
            let mut gv = mb.generalized_velocity_mut();
            gv.fill(0.0);
            for i in 0..3 {
                gv[i] = init.v_m_s[i];
                gv[3 + i] = w_n[i];
            }
        }
        mb.forward_kinematics(&world.bodies, true);
        mb.update_rigid_bodies(&mut world.bodies, true);
        Ok(MultibodySim {
            world,
            sat,
            packs,
            multibody: root.multibody,
            links,
            model: model.clone(),
            free: Vec::new(),
            latched: vec![false; model.n],
        })
    }

    /// Insert a free body that rides along (a departed cover).
    pub(crate) fn insert_free(&mut self, builder: RigidBodyBuilder) -> RigidBodyHandle {
        insert_body(&mut self.world, builder)
    }

    fn generalized_velocity(&self) -> Vec<f64> {
        self.world.multibody_joints[self.multibody]
            .generalized_velocity()
            .iter()
            .copied()
            .collect()
    }
}

impl UnfoldSim for MultibodySim {
    fn release(&mut self, k: usize) -> Result<(), ReferenceError> {
        let mb = self
            .world
            .multibody_joints
            .get_multibody_mut(self.multibody)
            .ok_or_else(|| internal("no multibody"))?;
        let link = mb
            .link_mut(self.links[k])
            .ok_or_else(|| internal("missing link"))?;
        link.joint.kinematic = false;
        Ok(())
    }

    fn lock(&mut self, k: usize) -> Result<(), ReferenceError> {
        self.lock_hinge(k)
    }

    fn extras(&self) -> Vec<BodyState> {
        self.free
            .iter()
            .map(|&h| {
                let rb = &self.world.bodies[h];
                let q = uq_from(*rb.rotation());
                body_state(
                    v_from(rb.translation()),
                    v_from(rb.linvel()),
                    q_from(*rb.rotation()),
                    q.inverse() * v_from(rb.angvel()),
                )
            })
            .collect()
    }

    fn bodies(&self) -> Vec<BodyState> {
        // Link velocities stored in the rigid bodies are one substep stale after a step: use
        // the generalized velocity and the body Jacobians (current after the last forward
        // kinematics) instead.
        let mb = &self.world.multibody_joints[self.multibody];
        let gv = self.generalized_velocity();
        let rb = &self.world.bodies[self.sat];
        let q0 = uq_from(*rb.rotation());
        let w0_n = Vector3::new(gv[3], gv[4], gv[5]);
        let mut out = vec![body_state(
            v_from(rb.translation()),
            Vector3::new(gv[0], gv[1], gv[2]),
            q_from(*rb.rotation()),
            q0.inverse() * w0_n,
        )];
        for (k, &pack) in self.packs.iter().enumerate() {
            let j = mb.body_jacobian(self.links[k]);
            let mut vel = [0.0; 6];
            for (row, v) in vel.iter_mut().enumerate() {
                *v = (0..gv.len()).map(|c| j[(row, c)] * gv[c]).sum();
            }
            let rb = &self.world.bodies[pack];
            let qk = uq_from(*rb.rotation());
            out.push(body_state(
                v_from(rb.translation()),
                Vector3::new(vel[0], vel[1], vel[2]),
                q_from(*rb.rotation()),
                qk.inverse() * Vector3::new(vel[3], vel[4], vel[5]),
            ));
        }
        out
    }

    fn step(&mut self, h_s: f64) {
        self.world.integration_parameters.dt = h_s;
        self.world.step();
    }
}

// ----------------------------------------------------------------------------------------
// Maximal coordinates.
// ----------------------------------------------------------------------------------------

pub(crate) struct ImpulseSim<'m> {
    model: &'m UnfoldModel,
    world: PhysicsWorld,
    sat: RigidBodyHandle,
    packs: Vec<Option<RigidBodyHandle>>,
    locked: Vec<bool>,
    /// Current composite (satellite + locked packs) in B0.
    composite: Inertial,
}

impl<'m> ImpulseSim<'m> {
    pub(crate) fn new(model: &'m UnfoldModel, dt_s: f64, substeps: usize) -> ImpulseSim<'m> {
        let mut world = new_world(dt_s, substeps);
        let init = model.initial;
        let locked = vec![true; model.n];
        let composite = model.composite(&locked);
        let sat = insert_body(&mut world, stowed_composite(&init, &composite));
        ImpulseSim {
            model,
            world,
            sat,
            packs: vec![None; model.n],
            locked,
            composite,
        }
    }
}

impl UnfoldSim for ImpulseSim<'_> {
    fn release_transient_steps(&self) -> usize {
        2
    }

    fn release(&mut self, k: usize) -> Result<(), ReferenceError> {
        if !self.locked[k] {
            return Ok(());
        }
        let model = self.model;
        let rb = &self.world.bodies[self.sat];
        let r0 = v_from(rb.translation());
        let q0 = uq_from(*rb.rotation());
        let v_com = v_from(rb.linvel());
        let w_n = v_from(rb.angvel());
        let com_old = r0 + q0 * self.composite.com_m;
        self.locked[k] = false;
        self.composite = model.composite(&self.locked);
        let com_new = r0 + q0 * self.composite.com_m;
        let r_k = r0 + q0 * model.pack_com_m(k, model.alpha0_rad);
        let q_k = q0 * UnfoldModel::relative_attitude(model.alpha0_rad);
        let rb = &mut self.world.bodies[self.sat];
        rb.set_additional_mass_properties(self.composite.to_parry(), true);
        rb.recompute_mass_properties_from_colliders(&self.world.colliders);
        rb.set_linvel(v_to(&(v_com + w_n.cross(&(com_new - com_old)))), true);
        let pack = insert_body(
            &mut self.world,
            dynamic_body(&r_k, &q_k, &model.packs[k])
                .linvel(v_to(&(v_com + w_n.cross(&(r_k - com_old)))))
                .angvel(v_to(&w_n)),
        );
        // Joint angle measured from frame 1 (at P_k, unrotated) to frame 2 (the hinge point
        // on the pack, unrotated): α.
        let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(Pose::from_translation(v_to(&model.hinge_m[k])))
            .local_frame2(Pose::from_translation(v_to(&(-model.lever_m[k]))))
            .motor_model(JointAxis::AngX, MotorModel::ForceBased)
            .motor_position(
                JointAxis::AngX,
                0.0,
                model.spring_n_m_per_rad[k],
                model.damper_n_m_s_per_rad[k],
            )
            .build();
        self.world
            .impulse_joints
            .insert(self.sat, pack, joint, true);
        self.packs[k] = Some(pack);
        Ok(())
    }

    fn bodies(&self) -> Vec<BodyState> {
        let model = self.model;
        composite_states(
            &self.world,
            self.sat,
            &self.composite.com_m,
            &self.packs,
            |k| {
                (
                    model.pack_com_m(k, model.alpha0_rad),
                    UnfoldModel::relative_attitude(model.alpha0_rad),
                )
            },
        )
    }

    fn step(&mut self, h_s: f64) {
        self.world.integration_parameters.dt = h_s;
        self.world.step();
    }
}

pub(crate) fn internal(message: &str) -> ReferenceError {
    ReferenceError::Rapier {
        message: message.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Inertial;
    use nalgebra::Matrix3;

    fn body() -> RigidBodyBuilder {
        let inertial = Inertial {
            mass_kg: 150.0,
            com_m: Vector3::zeros(),
            inertia_kg_m2: Matrix3::from_diagonal(&Vector3::new(27.0, 49.625, 49.625)),
        };
        dynamic_body(&Vector3::zeros(), &UnitQuaternion::identity(), &inertial)
            .angvel(v_to(&Vector3::new(10.0, 0.03, 0.03)))
    }

    #[test]
    fn a_new_body_spins_as_given() {
        // Torque-free first step: ω changes only by the gyroscopic term, O(h·|ω|²·0.01).
        let mut world = new_world(1e-3, 1);
        let b = insert_body(&mut world, body());
        assert!(
            (world.bodies[b].mass() - 150.0).abs() < 1e-12,
            "mass known before a step"
        );
        world.step();
        let w = v_from(world.bodies[b].angvel());
        assert!((w - Vector3::new(10.0, 0.03, 0.03)).norm() < 1e-3, "{w}");
    }
}
