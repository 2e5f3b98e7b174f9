//! Attitude helpers shared by every metric: normalization, Euler angles (intrinsic
//! z-y′-x″), angle wrapping, relative attitudes, rotation vectors, hinge angles, the
//! tie stretch of model E and the normalized lerp used by the resampler.

use std::f64::consts::{PI, TAU};

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use spinsat_scenario::{BodyState, Scenario};

/// Names of the Euler-angle components in the order this crate stores them.
pub const EULER_COMPONENTS: [&str; 3] = ["yaw", "pitch", "roll"];

/// `q / |q|`, or `None` when |q| is zero or not finite.
pub fn unit(q: &Quaternion<f64>) -> Option<UnitQuaternion<f64>> {
    let n = q.norm();
    (n > 0.0 && n.is_finite()).then(|| UnitQuaternion::new_unchecked(q / n))
}

/// Intrinsic z-y′-x″ Euler angles (yaw, pitch, roll) of R = Rz(yaw)·Ry(pitch)·Rx(roll),
/// rad, in that order. (nalgebra's `euler_angles()` returns them as (roll, pitch, yaw).)
/// Pitch is in [−π/2, π/2]; near ±π/2 yaw and roll are ill-conditioned (gimbal lock).
pub fn euler_ypr_rad(q: &UnitQuaternion<f64>) -> [f64; 3] {
    let (roll, pitch, yaw) = q.euler_angles();
    [yaw, pitch, roll]
}

/// An angle in degrees wrapped to (−180, 180].
pub fn wrap_deg(x: f64) -> f64 {
    let w = x.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

/// An angle in radians wrapped to (−π, π].
pub fn wrap_rad(x: f64) -> f64 {
    let w = x.rem_euclid(TAU);
    if w > PI { w - TAU } else { w }
}

/// Relative attitude δq = q0* ⊗ qk (Bk → B0).
pub fn relative(q0: &UnitQuaternion<f64>, qk: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    q0.inverse() * qk
}

/// Rotation vector θ of a unit quaternion along the shortest arc (|θ| ≤ π):
/// θ = 2·atan2(|v|, w)·v/|v| after flipping q to w ≥ 0.
pub fn rotation_vector(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (mut w, mut v) = (q.w, q.imag());
    if w < 0.0 {
        w = -w;
        v = -v;
    }
    let s = v.norm();
    if s == 0.0 {
        Vector3::zeros()
    } else {
        v * (2.0 * s.atan2(w) / s)
    }
}

/// Angle between two attitudes, the angle of a* ⊗ b, rad in [0, π].
pub fn attitude_error_rad(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    let d = a.inverse() * b;
    2.0 * d.imag().norm().atan2(d.w.abs())
}

/// Hinge angle α of a relative attitude δq, read as a rotation about x:
/// α = 2·atan2(δq_x, δq_w) wrapped to (−π, π] (independent of the sign of δq). Any
/// rotation about y or z (which a hinge constraint forbids) is ignored.
pub fn hinge_angle_rad(dq: &UnitQuaternion<f64>) -> f64 {
    wrap_rad(2.0 * dq.i.atan2(dq.w))
}

/// Normalized linear interpolation of two quaternions at fraction `s` ∈ [0, 1], `b`
/// first flipped into `a`'s hemisphere (q and −q are the same attitude). Returns `a`
/// unchanged for s = 0 and when the interpolant vanishes.
pub fn nlerp(a: &Quaternion<f64>, b: &Quaternion<f64>, s: f64) -> Quaternion<f64> {
    if s == 0.0 {
        return *a;
    }
    let b = if a.dot(b) < 0.0 { -b } else { *b };
    let q = a + (b - a) * s;
    let n = q.norm();
    if n > 0.0 && n.is_finite() { q / n } else { *a }
}

/// Stretch δ = |r_k − (r0 + R0 a_k)| − L_max of the stop tie of IPS `k` (0-based, model
/// E) and its rate δ̇ = û·(v_k − v0 − R0(ω0 × a_k)), û the unit vector from the tie
/// point to the IPS CoM. Returns `None` when the satellite quaternion is zero.
pub fn tie_stretch(
    scenario: &Scenario,
    k: usize,
    sat: &BodyState,
    ips: &BodyState,
) -> Option<(f64, f64)> {
    let r0 = unit(&sat.q)?.to_rotation_matrix();
    let a = scenario.expand_tie_point_m(k);
    let u = ips.r_m - (sat.r_m + r0 * a);
    let s = u.norm();
    let delta = s - scenario.expand.tie_length_m;
    let v_rel = ips.v_m_s - sat.v_m_s - r0 * sat.w_rad_s.cross(&a);
    let rate = if s > 0.0 { u.dot(&v_rel) / s } else { 0.0 };
    Some((delta, rate))
}
