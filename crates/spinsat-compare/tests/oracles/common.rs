//! Synthetic trajectories with known answers.

#![allow(dead_code)]

use nalgebra::{UnitQuaternion, Vector3};
use spinsat_scenario::{BodyState, Case, HingeState, ModelKind, Sample, Scenario, Trajectory};

pub fn body(
    r: Vector3<f64>,
    v: Vector3<f64>,
    q: UnitQuaternion<f64>,
    w: Vector3<f64>,
) -> BodyState {
    BodyState {
        r_m: r,
        v_m_s: v,
        q: *q.quaternion(),
        w_rad_s: w,
    }
}

pub fn rest() -> BodyState {
    body(
        Vector3::zeros(),
        Vector3::zeros(),
        UnitQuaternion::identity(),
        Vector3::zeros(),
    )
}

/// 0, h, 2h, … ≤ t_end, computed as i·h.
pub fn grid(t_end: f64, h: f64) -> Vec<f64> {
    let n = (t_end / h + 1e-9).floor() as usize;
    (0..=n).map(|i| i as f64 * h).collect()
}

/// Sorted union of several time lists (exact duplicates removed).
pub fn merge(lists: &[Vec<f64>]) -> Vec<f64> {
    let mut all: Vec<f64> = lists.iter().flatten().copied().collect();
    all.sort_by(f64::total_cmp);
    all.dedup();
    all
}

pub fn sample(t: f64, bodies: Vec<BodyState>) -> Sample {
    Sample {
        t_s: t,
        bodies,
        hinges: Vec::new(),
        fd_n: Vector3::zeros(),
        md_n_m: Vector3::zeros(),
        e_spring_j: 0.0,
    }
}

/// A trajectory of the satellite alone whose state is a function of time.
pub fn sat_only(times: &[f64], f: impl Fn(f64) -> BodyState) -> Trajectory {
    Trajectory {
        samples: times.iter().map(|&t| sample(t, vec![f(t)])).collect(),
    }
}

pub fn case(s: &Scenario, model: ModelKind) -> Case {
    let name = match model {
        ModelKind::Unfold => "unfold-te0.01",
        ModelKind::Expand => "expand-te0.01",
    };
    s.case(name).unwrap().clone()
}

/// Potential of the locked (stowed) IPS, closed form: U n·½ I_h K α0², E n·½ k_r |0.28|²
/// (isotropic paper fixture, θ = 0, tie slack).
pub fn locked_potential(s: &Scenario, model: ModelKind) -> f64 {
    let n = s.ips.count as f64;
    match model {
        ModelKind::Unfold => {
            n * 0.5
                * s.unfold_hinge_inertia_kg_m2()
                * s.unfold.stiffness_per_s2
                * s.unfold.stowed_angle_rad.powi(2)
        }
        ModelKind::Expand => {
            let d = s.expand.anchor_radius_m - s.expand.stowed_radius_m;
            n * 0.5 * s.expand.stiffness[(0, 0)] * d * d
        }
    }
}

/// The rigid composite with every IPS locked in its stowed pose, spinning at `spin`
/// rad/s about body x (a principal axis of the 3-fold symmetric composite, through its
/// CoM, which is the satellite's), its CoM moving at `v_c` from `r_c`: the exact
/// torque-free motion, so P, H and E are constant.
pub fn rigid_spin(
    s: &Scenario,
    model: ModelKind,
    q_init: UnitQuaternion<f64>,
    spin: f64,
    r_c: Vector3<f64>,
    v_c: Vector3<f64>,
    times: &[f64],
) -> Trajectory {
    let w0 = Vector3::new(spin, 0.0, 0.0);
    let alpha0 = s.unfold.stowed_angle_rad;
    let samples = times
        .iter()
        .map(|&t| {
            let q0 = q_init * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), spin * t);
            let r0 = r_c + v_c * t;
            let mut bodies = vec![body(r0, v_c, q0, w0)];
            for k in 0..s.ips.count {
                let (rho, dq) = match model {
                    ModelKind::Unfold => (
                        s.unfold_pack_com_m(k, alpha0),
                        Scenario::unfold_relative_attitude(alpha0),
                    ),
                    ModelKind::Expand => (s.expand_stowed_com_m(k), UnitQuaternion::identity()),
                };
                let wk = dq.inverse() * w0;
                bodies.push(body(r0 + q0 * rho, v_c + q0 * w0.cross(&rho), q0 * dq, wk));
            }
            Sample {
                t_s: t,
                bodies,
                hinges: match model {
                    ModelKind::Unfold => vec![
                        HingeState {
                            alpha_rad: alpha0,
                            alpha_dot_rad_s: 0.0,
                        };
                        s.ips.count
                    ],
                    ModelKind::Expand => Vec::new(),
                },
                fd_n: Vector3::zeros(),
                md_n_m: Vector3::zeros(),
                e_spring_j: locked_potential(s, model),
            }
        })
        .collect();
    Trajectory { samples }
}

/// Model E with one IPS on the y axis (e_1 = ŷ), the satellite at rest: the tie stretch
/// follows `profile(t) = (δ, δ̇)` exactly, and F_d is the stop tension on the satellite,
/// T ŷ with T = k δ + c δ̇ while δ ≥ 0 and T > 0 (at δ = 0 the value just after the
/// onset).
pub fn one_tie(profile: impl Fn(f64) -> (f64, f64), times: &[f64]) -> (Scenario, Case, Trajectory) {
    let mut s = Scenario::paper();
    s.ips.count = 1;
    let case = case(&s, ModelKind::Expand);
    let (k, c) = (
        s.expand.stop_stiffness_n_per_m,
        s.expand.stop_damping_n_s_per_m,
    );
    let base = s.expand.tie_radius_m + s.expand.tie_length_m;
    let samples = times
        .iter()
        .map(|&t| {
            let (d, dd) = profile(t);
            let f = k * d + c * dd;
            let tension = if d >= 0.0 && f > 0.0 { f } else { 0.0 };
            let ips = body(
                Vector3::new(0.0, base + d, 0.0),
                Vector3::new(0.0, dd, 0.0),
                UnitQuaternion::identity(),
                Vector3::zeros(),
            );
            Sample {
                fd_n: Vector3::new(0.0, tension, 0.0),
                ..sample(t, vec![rest(), ips])
            }
        })
        .collect();
    (s, case, Trajectory { samples })
}

/// Model U hinges α_k(t) on a satellite spinning at `spin` about x (so α must be read
/// from the *relative* attitude); hinge columns filled with the same α.
pub fn unfold_hinges(
    s: &Scenario,
    spin: f64,
    alpha: impl Fn(usize, f64) -> f64,
    times: &[f64],
) -> Trajectory {
    let samples = times
        .iter()
        .map(|&t| {
            let q0 = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), spin * t);
            let mut bodies = vec![body(
                Vector3::zeros(),
                Vector3::zeros(),
                q0,
                Vector3::new(spin, 0.0, 0.0),
            )];
            let mut hinges = Vec::new();
            for k in 0..s.ips.count {
                let a = alpha(k, t);
                let dq = Scenario::unfold_relative_attitude(a);
                bodies.push(body(
                    q0 * s.unfold_pack_com_m(k, a),
                    Vector3::zeros(),
                    q0 * dq,
                    Vector3::zeros(),
                ));
                hinges.push(HingeState {
                    alpha_rad: a,
                    alpha_dot_rad_s: 0.0,
                });
            }
            Sample {
                hinges,
                ..sample(t, bodies)
            }
        })
        .collect();
    Trajectory { samples }
}
