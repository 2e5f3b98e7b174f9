//! Conversions between nalgebra (the crate's boundary and its own bookkeeping) and rapier's
//! glam types (`Vector` = `DVec3`, `Rotation` = `DQuat`, `Pose`). Nothing of glam leaves the
//! crate.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::{Matrix, Pose, Rotation, Vector};

/// nalgebra → glam vector.
pub(crate) fn v_to(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// glam → nalgebra vector.
pub(crate) fn v_from(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// nalgebra → glam rotation.
pub(crate) fn q_to(q: &UnitQuaternion<f64>) -> Rotation {
    Rotation::from_xyzw(q.i, q.j, q.k, q.w)
}

/// glam rotation → nalgebra quaternion, as stored (not renormalized).
pub(crate) fn q_from(q: Rotation) -> Quaternion<f64> {
    Quaternion::new(q.w, q.x, q.y, q.z)
}

/// glam rotation → nalgebra unit quaternion (renormalized, for the kinematics).
pub(crate) fn uq_from(q: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(q_from(q))
}

/// A pose from a nalgebra translation and rotation.
pub(crate) fn pose(r: &Vector3<f64>, q: &UnitQuaternion<f64>) -> Pose {
    Pose::from_parts(v_to(r), q_to(q))
}

/// glam → nalgebra matrix.
pub(crate) fn m_from(m: &Matrix) -> Matrix3<f64> {
    let c = m.to_cols_array();
    // glam is column-major.
    Matrix3::new(c[0], c[3], c[6], c[1], c[4], c[7], c[2], c[5], c[8])
}

/// nalgebra → glam matrix.
pub(crate) fn m_to(m: &Matrix3<f64>) -> Matrix {
    Matrix::from_cols_array(&[
        m[(0, 0)],
        m[(1, 0)],
        m[(2, 0)],
        m[(0, 1)],
        m[(1, 1)],
        m[(2, 1)],
        m[(0, 2)],
        m[(1, 2)],
        m[(2, 2)],
    ])
}
