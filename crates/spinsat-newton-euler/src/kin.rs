//! Small kinematic helpers: state slicing, quaternion rates, the SO(3) logarithm and the
//! inverse right Jacobian, an allocation-free Cholesky solve.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3, Vector6};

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

/// J_r⁻ᵀ(θ) g without forming the matrix, for θ = log(q) (q in the hemisphere w ≥ 0):
/// g − ½ θ × g + c θ × (θ × g). The coefficient c = 1/θ² − (1 + cos θ)/(2θ sin θ) is
/// taken from the quaternion that θ came from, 1/θ² − w/(2θ|v|) (half-angle identities),
/// so the derivative evaluation of model E calls no trigonometry here; below θ = 1e-2 its
/// series 1/12 + θ²/720 + θ⁴/30240 (next term θ⁶/1.2e6 < 1e-18) avoids the cancellation.
pub fn jr_inv_t_mul(
    q: &UnitQuaternion<f64>,
    theta: &Vector3<f64>,
    g: &Vector3<f64>,
) -> Vector3<f64> {
    let a = theta.norm();
    let c = if a < 1e-2 {
        let a2 = a * a;
        1.0 / 12.0 + a2 / 720.0 + a2 * a2 / 30240.0
    } else {
        let w = q.w.abs();
        let s = q.imag().norm();
        1.0 / (a * a) - w / (2.0 * a * s)
    };
    let tg = theta.cross(g);
    g - tg * 0.5 + theta.cross(&tg) * c
}

/// The 6-vector (a; b).
pub fn stack(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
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
    fn closed_form_jr_inv_t_mul_equals_the_matrix_form() {
        let g = Vector3::new(0.7, -0.2, 1.3);
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        for angle in [0.0, 1e-9, 1e-4, 9.99e-3, 1.001e-2, 0.3, 2.0, 3.1] {
            let q = UnitQuaternion::from_scaled_axis(axis * angle);
            let theta = log(&q);
            assert_relative_eq!(
                jr_inv_t_mul(&q, &theta, &g),
                jr_inv_t(&theta) * g,
                epsilon = 1e-13,
                max_relative = 1e-12
            );
        }
    }
}
