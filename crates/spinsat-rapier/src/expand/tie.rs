//! The IPS states about their tie points, in B0 — the coordinates a model-E pair is
//! combined in (`expand::pair`): u = ρ_k − a_k (ρ_k = R0ᵀ(r_k − r0)) as its length |u| and
//! direction û, the velocity relative to the tie point w = R0ᵀ(v_k − v0) − ω0 × a_k as its
//! radial part û·w = δ̇ and the rest, the attitude as δq_k = q0*⊗q_k, and ω_k. In them the
//! stop law k_stop δ + c_stop δ̇ is linear, so the Richardson combination of two states has
//! the combination of their tensions.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use spinsat_scenario::BodyState;

use crate::model::ExpandModel;
use crate::richardson::Richardson;

/// An IPS state about its tie point, in B0 (see the module docs).
#[derive(Clone, Copy, Debug)]
pub(super) struct TieCoords {
    /// |u|, m.
    length_m: f64,
    /// û.
    direction: Vector3<f64>,
    /// û·w = δ̇, m/s.
    rate_m_s: f64,
    /// w − (û·w)û, m/s.
    transverse_m_s: Vector3<f64>,
    /// δq_k = q0*⊗q_k.
    dq: Quaternion<f64>,
    /// ω_k in Bk, rad/s.
    w_rad_s: Vector3<f64>,
}

impl Richardson for TieCoords {
    fn richardson(&self, coarse: &TieCoords, ratio: f64) -> TieCoords {
        let d = self.direction.richardson(&coarse.direction, ratio);
        TieCoords {
            length_m: self.length_m.richardson(&coarse.length_m, ratio),
            direction: d / d.norm(),
            rate_m_s: self.rate_m_s.richardson(&coarse.rate_m_s, ratio),
            transverse_m_s: self
                .transverse_m_s
                .richardson(&coarse.transverse_m_s, ratio),
            dq: self.dq.richardson(&coarse.dq, ratio),
            w_rad_s: self.w_rad_s.richardson(&coarse.w_rad_s, ratio),
        }
    }
}

/// The IPS states of `bodies` about their tie points.
pub(super) fn to_tie(model: &ExpandModel, bodies: &[BodyState]) -> Vec<TieCoords> {
    let sat = &bodies[0];
    let q0 = UnitQuaternion::from_quaternion(sat.q);
    bodies[1..]
        .iter()
        .enumerate()
        .map(|(k, b)| {
            let a = model.tie_m[k];
            let u = q0.inverse() * (b.r_m - sat.r_m) - a;
            let w = q0.inverse() * (b.v_m_s - sat.v_m_s) - sat.w_rad_s.cross(&a);
            let length_m = u.norm();
            let direction = u / length_m;
            let rate_m_s = direction.dot(&w);
            TieCoords {
                length_m,
                direction,
                rate_m_s,
                transverse_m_s: w - direction * rate_m_s,
                dq: q0.quaternion().conjugate() * b.q,
                w_rad_s: b.w_rad_s,
            }
        })
        .collect()
}

/// Body states from the satellite's state and the IPS states about their tie points.
pub(super) fn from_tie(model: &ExpandModel, sat: BodyState, ties: &[TieCoords]) -> Vec<BodyState> {
    let q0 = UnitQuaternion::from_quaternion(sat.q);
    let mut out = vec![sat];
    out.extend(ties.iter().enumerate().map(|(k, c)| {
        let a = model.tie_m[k];
        let d = c.direction;
        let transverse = c.transverse_m_s - d * d.dot(&c.transverse_m_s);
        let w = d * c.rate_m_s + transverse;
        BodyState {
            r_m: sat.r_m + q0 * (a + d * c.length_m),
            v_m_s: sat.v_m_s + q0 * (w + sat.w_rad_s.cross(&a)),
            q: *(q0 * UnitQuaternion::from_quaternion(c.dq)).quaternion(),
            w_rad_s: c.w_rad_s,
        }
    }));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expand::law::connection;
    use crate::richardson::combine;
    use crate::run::body_state;
    use spinsat_scenario::Scenario;

    fn model() -> ExpandModel {
        let scenario = Scenario::paper();
        ExpandModel::new(&scenario, scenario.case("expand-te0.01").unwrap())
    }

    fn states() -> Vec<BodyState> {
        let q0 = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3);
        let sat = body_state(
            Vector3::new(0.01, -0.02, 0.03),
            Vector3::new(0.1, 0.2, -0.1),
            *q0.quaternion(),
            Vector3::new(10.0, 0.03, 0.03),
        );
        let ips = |k: usize, r: f64| {
            let e = Vector3::new(0.0, (k as f64 * 2.1).cos(), (k as f64 * 2.1).sin());
            body_state(
                sat.r_m + q0 * (e * r + Vector3::new(0.01, 0.0, 0.0)),
                Vector3::new(-3.0, 4.0, 1.0) * (k as f64 + 0.5),
                *(q0 * UnitQuaternion::from_euler_angles(0.2, 0.1, -0.15 * k as f64)).quaternion(),
                Vector3::new(9.0, 0.5, -0.2),
            )
        };
        vec![sat, ips(0, 0.9000021), ips(1, 0.85), ips(2, 0.62)]
    }

    #[test]
    fn tie_coordinates_keep_the_stop_law_linear() {
        let m = model();
        let f = states();
        assert!(
            from_tie(&m, f[0], &to_tie(&m, &f))
                .iter()
                .zip(&f)
                .all(|(a, b)| (a.r_m - b.r_m).norm() < 1e-15
                    && (a.v_m_s - b.v_m_s).norm() < 1e-13
                    && (a.q.coords - b.q.coords).norm() < 1e-15),
            "round trip"
        );
        // A coarse state whose IPS has moved along its taut tie (a phase error of the
        // whirl, 1e-4 rad) with a slightly different stretch and rate.
        let mut c = f.clone();
        let q0 = UnitQuaternion::from_quaternion(f[0].q);
        let a = m.tie_m[0];
        let turn = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 1e-4);
        let u = q0.inverse() * (f[1].r_m - f[0].r_m) - a;
        c[1].r_m = f[0].r_m + q0 * (a + turn * u * (1.0 + 1e-8));
        c[1].v_m_s = f[1].v_m_s + q0 * (turn * Vector3::new(0.0, 1e-3, 2e-3));
        let tension = |x: &[BodyState]| connection(&m, 0, &x[0], &x[1], true).tension_if_taut_n;
        let ex = |tie: bool| -> Vec<BodyState> {
            let sat = f[0].richardson(&c[0], 10.0);
            if tie {
                let t: Vec<TieCoords> = to_tie(&m, &f)
                    .iter()
                    .zip(&to_tie(&m, &c))
                    .map(|(a, b)| a.richardson(b, 10.0))
                    .collect();
                from_tie(&m, sat, &t)
            } else {
                f.iter()
                    .zip(&c)
                    .map(|(a, b)| a.richardson(b, 10.0))
                    .collect()
            }
        };
        let linear = combine(tension(&f), tension(&c), 10.0);
        let by_tie = tension(&ex(true)) - linear;
        let cartesian = tension(&ex(false)) - linear;
        assert!(by_tie.abs() < 1e-6, "tie coordinates: {by_tie:e} N");
        // In Cartesian coordinates the combination of two points of the tie's sphere θ apart
        // lies off it by |u|·θ²·r/(2(r − 1))·(r + 1)/r ≈ 1.9e-10 m: 1.9e-2 N on the stop.
        assert!(cartesian.abs() > 1e-2, "Cartesian: {cartesian:e} N");
    }
}
