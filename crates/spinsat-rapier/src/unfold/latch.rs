//! The hinge latch in the multibody (docs/physics.md §10): the link is made kinematic — its
//! row leaves the mass matrix, an exact lock — after its generalized velocity is set to 0
//! and the others to the projection that keeps every other generalized momentum, with the
//! mass matrix assembled from rapier's own body Jacobians: M = Σ_i J_iᵀ diag(m_i, I_i) J_i
//! (J_i maps the generalized velocity to the link's CoM velocity and angular velocity).

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6};

use super::{MultibodySim, ROOT_DOFS, internal};
use crate::ReferenceError;
use crate::convert::uq_from;

impl MultibodySim {
    /// Latch hinge k: u⁺ = u⁻ − α̇_k M⁻¹e_k / (M⁻¹)_kk over the DoFs that are not kinematic.
    pub(super) fn lock_hinge(&mut self, k: usize) -> Result<(), ReferenceError> {
        if self.latched[k] {
            return Ok(());
        }
        let mb = &self.world.multibody_joints[self.multibody];
        let n = mb.ndofs();
        let u = DVector::from_iterator(n, mb.generalized_velocity().iter().copied());
        // The mass matrix over every DoF from the links' Jacobians and mass properties.
        let mut m = DMatrix::zeros(n, n);
        let root = self
            .world
            .multibody_joints
            .rigid_body_link(self.sat)
            .map(|l| l.id);
        let parts = std::iter::once((self.sat, root, self.model.satellite)).chain(
            self.packs
                .iter()
                .zip(&self.links)
                .zip(&self.model.packs)
                .map(|((p, l), i)| (*p, Some(*l), *i)),
        );
        for (handle, link, inertial) in parts {
            let link = link.ok_or_else(|| internal("missing root link"))?;
            let j = mb.body_jacobian(link);
            let r = uq_from(*self.world.bodies[handle].rotation()).to_rotation_matrix();
            let inertia = r.matrix() * inertial.inertia_kg_m2 * r.matrix().transpose();
            let mut d = Matrix6::zeros();
            d.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(Matrix3::identity() * inertial.mass_kg));
            d.fixed_view_mut::<3, 3>(3, 3).copy_from(&inertia);
            let jd = DMatrix::from_fn(6, n, |row, c| j[(row, c)]);
            let d = DMatrix::from_fn(6, 6, |a, b| d[(a, b)]);
            m += jd.transpose() * d * &jd;
        }
        // The DoFs that move: the root and the hinges that are not kinematic (k among them).
        let kinematic: Vec<bool> = self
            .links
            .iter()
            .map(|&l| mb.link(l).is_none_or(|l| l.joint.kinematic))
            .collect();
        let moving: Vec<usize> = (0..n)
            .filter(|&i| i < ROOT_DOFS || !kinematic[i - ROOT_DOFS])
            .collect();
        let q = moving.len();
        let sub = DMatrix::from_fn(q, q, |a, b| m[(moving[a], moving[b])]);
        let kk = moving
            .iter()
            .position(|&i| i == ROOT_DOFS + k)
            .ok_or_else(|| internal("the latched hinge is not a DoF"))?;
        let chol = sub
            .cholesky()
            .ok_or_else(|| internal("the multibody mass matrix is not positive definite"))?;
        let mut e = DVector::zeros(q);
        e[kk] = 1.0;
        let col = chol.solve(&e);
        let rate = u[ROOT_DOFS + k];
        let mb = self
            .world
            .multibody_joints
            .get_multibody_mut(self.multibody)
            .ok_or_else(|| internal("no multibody"))?;
        let mut gv = mb.generalized_velocity_mut();
        for (a, &i) in moving.iter().enumerate() {
            gv[i] -= rate * col[a] / col[kk];
        }
        gv[ROOT_DOFS + k] = 0.0;
        let link = mb
            .link_mut(self.links[k])
            .ok_or_else(|| internal("missing link"))?;
        link.joint.kinematic = true;
        self.latched[k] = true;
        Ok(())
    }
}
