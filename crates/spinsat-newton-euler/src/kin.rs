//! Small kinematic helpers: state slicing, quaternion rates, the SO(3) logarithm and the
//! inverse right Jacobian, an allocation-free Cholesky solve.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Read a 3-vector at `i`.
#[inline]
pub fn v3(y: &[f64], i: usize) -> Vector3<f64> {
    Vector3::new(y[i], y[i + 1], y[i + 2])
}

/// Write a 3-vector at `i`.
#[inline]
pub fn set_v3(y: &mut [f64], i: usize, v: &Vector3<f64>) {
    y[i..i + 3].copy_from_slice(v.as_slice());
}

/// Read a quaternion stored scalar first at `i` (not normalized).
#[inline]
pub fn quat(y: &[f64], i: usize) -> Quaternion<f64> {
    Quaternion::new(y[i], y[i + 1], y[i + 2], y[i + 3])
}

/// Write a quaternion scalar first at `i`.
#[inline]
pub fn set_quat(y: &mut [f64], i: usize, q: &Quaternion<f64>) {
    y[i] = q.w;
    y[i + 1] = q.i;
    y[i + 2] = q.j;
    y[i + 3] = q.k;
}

/// Unit quaternion of a stored (nearly unit) quaternion, normalized. Inside a step the
/// stored quaternion drifts from unit length by the local error only; normalizing before
/// forming the rotation matrix keeps R orthogonal.
#[inline]
pub fn unit(y: &[f64], i: usize) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(quat(y, i))
}

/// q̇ = ½ q ⊗ (0, ω), ω in the body frame.
#[inline]
pub fn quat_rate(q: &Quaternion<f64>, w: &Vector3<f64>) -> Quaternion<f64> {
    q * Quaternion::from_imag(*w) * 0.5
}

/// Normalize the quaternion at `i` in place; returns ||q| − 1| before.
#[inline]
pub fn normalize_at(y: &mut [f64], i: usize) -> f64 {
    let q = quat(y, i);
    let n = q.norm();
    set_quat(y, i, &(q / n));
    (n - 1.0).abs()
}

/// Cross-product matrix [a]× with [a]× b = a × b.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    a.cross_matrix()
}

/// Rotation vector θ of a unit quaternion, shortest arc (|θ| ≤ π).
pub fn log(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let q = if q.w < 0.0 {
        -q.into_inner()
    } else {
        q.into_inner()
    };
    let s = q.imag().norm();
    if s < 1e-8 {
        // θ = 2 v / w (1 + s²/(3w²)…): exact to O(s³), far below round-off here.
        q.imag() * (2.0 / q.w) * (1.0 - s * s / (3.0 * q.w * q.w))
    } else {
        q.imag() * (2.0 * s.atan2(q.w) / s)
    }
}

/// J_r⁻ᵀ(θ), the transposed inverse right Jacobian of SO(3): dθ/dt = J_r⁻¹(θ) ω_body, so a
/// potential V(θ) exerts the body-frame torque −J_r⁻ᵀ ∂V/∂θ.
/// J_r⁻¹ = I + ½[θ]× + (1/θ² − (1 + cos θ)/(2θ sin θ)) [θ]×².
pub fn jr_inv_t(theta: &Vector3<f64>) -> Matrix3<f64> {
    let a = theta.norm();
    let c = if a < 1e-4 {
        1.0 / 12.0 + a * a / 720.0
    } else {
        1.0 / (a * a) - (1.0 + a.cos()) / (2.0 * a * a.sin())
    };
    let k = skew(theta);
    Matrix3::identity() - k * 0.5 + k * k * c
}

/// Solve A x = b in place for a symmetric positive definite `n`×`n` A stored row-major in
/// `a` (overwritten by its Cholesky factor); `b` becomes x. Returns false if A is not
/// positive definite. Hand-written because nalgebra's `Cholesky` consumes an owned
/// matrix: for the dynamic sizes here that is an allocation per derivative evaluation.
pub fn cholesky_solve(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k * n + i] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn closed_form_log_inverts_axis_angle() {
        for angle in [1e-12, 1e-6, 0.3, 2.0, 3.1] {
            let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
            let q = UnitQuaternion::from_scaled_axis(axis * angle);
            assert_relative_eq!(log(&q), axis * angle, epsilon = 1e-14, max_relative = 1e-12);
        }
    }

    #[test]
    fn closed_form_jr_inv_matches_finite_difference_of_log() {
        // d/dt log(q ⊗ exp(ω dt/2)) = J_r⁻¹ ω.
        let theta = Vector3::new(0.4, -1.1, 0.7);
        let q = UnitQuaternion::from_scaled_axis(theta);
        let w = Vector3::new(0.2, 0.5, -0.3);
        let dt = 1e-6;
        let qp = q * UnitQuaternion::from_scaled_axis(w * dt);
        let qm = q * UnitQuaternion::from_scaled_axis(-w * dt);
        let rate = (log(&qp) - log(&qm)) / (2.0 * dt);
        let jinv = jr_inv_t(&theta).transpose();
        assert_relative_eq!(rate, jinv * w, epsilon = 1e-8);
    }

    #[test]
    fn closed_form_cholesky_solves_spd_system() {
        let m = nalgebra::Matrix4::new(
            4.0, 1.0, 0.5, 0.0, 1.0, 3.0, 0.2, 0.1, 0.5, 0.2, 2.0, 0.3, 0.0, 0.1, 0.3, 1.0,
        );
        let x = nalgebra::Vector4::new(1.0, -2.0, 0.5, 3.0);
        let b = m * x;
        let mut a: Vec<f64> = (0..16).map(|k| m[(k / 4, k % 4)]).collect();
        let mut bb: Vec<f64> = b.iter().copied().collect();
        assert!(cholesky_solve(&mut a, &mut bb, 4));
        for i in 0..4 {
            assert_relative_eq!(bb[i], x[i], epsilon = 1e-13);
        }
        let mut not_pd = vec![1.0, 2.0, 2.0, 1.0];
        assert!(!cholesky_solve(&mut not_pd, &mut [1.0, 1.0], 2));
    }
}
