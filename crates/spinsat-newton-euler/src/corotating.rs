//! Model E integrated in the satellite's frame (docs/physics.md §8): the same equations,
//! the state of each released IPS written relative to the satellite.
//!
//! Model E's state is inertial: each IPS's position, attitude and velocity in N. Once the
//! tie is taut its 1e8 N/m act along the tie, a direction that turns with the spin, and an
//! implicit method's Newton matrix formed at a step's start is then wrong by the angle the
//! spin turns in the step: the iterations stop converging beyond steps of about a
//! millisecond whatever the tolerance. In the satellite's frame the tie turns only as fast
//! as the IPS swings, and the stiff part of the Jacobian holds over long steps.
//!
//! The wrapper changes coordinates only; every force and every event is still computed
//! by the model from the inertial state. Per released IPS k (13 numbers, as before):
//!
//! * ρ_k = R0ᵀ (r_k − r0), the offset in B0;
//! * δq_k = q0* ⊗ q_k, the attitude relative to B0;
//! * u_k = R0ᵀ (v_k − v0), the velocity difference in B0 (not its rate in B0);
//! * ω_k, the angular velocity in Bk, unchanged.
//!
//! The satellite's 13 numbers and a flight's cover slots stay as they are. A stowed IPS's
//! slots are unused by the model and copied unchanged.

use nalgebra::{DMatrix, Quaternion, Vector3};
use spinsat_scenario::Sample;

use crate::SimError;
use crate::kin::{quat, set_quat, set_v3, v3};
use crate::ode::{HybridSystem, fd_step};
use crate::record::{Deploy, Sampler};

const BODY: usize = 13;
const R: usize = 0;
const Q: usize = 3;
const V: usize = 7;
const W: usize = 10;

/// A model E system (or a flight around one) integrated in co-rotating coordinates.
pub(crate) struct Corotating<S> {
    pub(crate) inner: S,
    /// Per IPS: released (its slots are relative).
    released: Vec<bool>,
    /// The inertial state and its rate, scratch.
    y: Vec<f64>,
    dy: Vec<f64>,
}

impl<S: Deploy> Corotating<S> {
    /// Wrap `inner`, whose state starts with the satellite and `n_ips` IPS of 13 numbers.
    pub(crate) fn new(inner: S, n_ips: usize) -> Corotating<S> {
        let n = inner.dim();
        Corotating {
            inner,
            released: vec![false; n_ips],
            y: vec![0.0; n],
            dy: vec![0.0; n],
        }
    }

    fn released(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.released.len()).filter(|&k| self.released[k])
    }

    /// The inertial state of the co-rotating state `x`, into `y`.
    fn to_inertial(&self, x: &[f64], y: &mut [f64]) {
        y.copy_from_slice(x);
        let q0 = quat(x, Q);
        let (r0, v0) = (v3(x, R), v3(x, V));
        for k in self.released() {
            let b = BODY * (k + 1);
            let (rho, u) = (v3(x, b + R), v3(x, b + V));
            set_v3(y, b + R, &(r0 + rotate(&q0, &rho)));
            set_quat(y, b + Q, &(q0 * quat(x, b + Q)));
            set_v3(y, b + V, &(v0 + rotate(&q0, &u)));
        }
    }

    /// The co-rotating state of the inertial state `y`, into `x` (released IPS only; the
    /// other slots copied).
    fn to_corotating(&self, y: &[f64], x: &mut [f64]) {
        x.copy_from_slice(y);
        let q0c = nalgebra::UnitQuaternion::new_normalize(quat(y, Q))
            .conjugate()
            .into_inner();
        let (r0, v0) = (v3(y, R), v3(y, V));
        for k in self.released() {
            let b = BODY * (k + 1);
            set_v3(x, b + R, &rotate(&q0c, &(v3(y, b + R) - r0)));
            set_quat(x, b + Q, &(q0c * quat(y, b + Q)));
            set_v3(x, b + V, &rotate(&q0c, &(v3(y, b + V) - v0)));
        }
    }

    /// Convert, run `f` on the inertial state (which it may change), convert back.
    fn inertially<T>(&mut self, x: &mut [f64], f: impl FnOnce(&mut S, &mut [f64]) -> T) -> T {
        let mut y = std::mem::take(&mut self.y);
        self.to_inertial(x, &mut y);
        let out = f(&mut self.inner, &mut y);
        self.to_corotating(&y, x);
        self.y = y;
        out
    }

    /// With the inertial state of `x` in `self.y`.
    fn with_inertial<T>(&mut self, x: &[f64], f: impl FnOnce(&mut S, &[f64]) -> T) -> T {
        let mut y = std::mem::take(&mut self.y);
        self.to_inertial(x, &mut y);
        let out = f(&mut self.inner, &y);
        self.y = y;
        out
    }
}

impl<S: Deploy> Corotating<S> {
    /// J by forward differences in 27 evaluations whatever the number of IPS and covers
    /// (a column at a time would take one per component: 65 for four IPS, 117 in a
    /// flight), from the structure of the equations:
    ///
    /// * IPS k's inertial rate depends only on the satellite and IPS k, and the
    ///   satellite's rate is a sum over the connections (`Deploy::link_response`), so one
    ///   evaluation with column c of every IPS perturbed gives each IPS's column c: its own
    ///   rows, and the satellite's share of its connection;
    /// * in these coordinates u̇_i = R0ᵀ(v̇_i − v̇0) − ω0 × u_i holds every IPS's column in
    ///   every u̇_i through v̇0: that share is put back from the same split;
    /// * a separated cover is free: its rate depends on itself alone.
    ///
    /// Falls back (None) where the model gives no split.
    fn structured_jacobian(&mut self, t: f64, x: &[f64], jac: &mut DMatrix<f64>) -> Option<usize> {
        let n = x.len();
        let bodies = self.inner.jacobian_bodies();
        let n_ips = self.released.len();
        if bodies.len() < 1 + n_ips || bodies[0] != (0, BODY) {
            return None;
        }
        let mut evals = 0;
        let mut f0 = vec![0.0; n];
        let mut f1 = vec![0.0; n];
        // The base point, with each connection's share of the satellite's rate.
        self.deriv(t, x, &mut f0);
        evals += 1;
        let released: Vec<usize> = self.released().collect();
        let mut base = vec![[0.0; 6]; n_ips];
        for &k in &released {
            base[k] = self.inner.link_response(k)?;
        }
        jac.fill(0.0);
        let mut xp = x.to_vec();
        // The satellite's columns, one at a time.
        for j in 0..BODY {
            let d = fd_step(x[j]);
            xp[j] = x[j] + d;
            self.deriv(t, &xp, &mut f1);
            xp[j] = x[j];
            evals += 1;
            for i in 0..n {
                jac[(i, j)] = (f1[i] - f0[i]) / d;
            }
        }
        // Column c of every released IPS and every cover at once.
        let covers = &bodies[1 + n_ips..];
        let q0 = nalgebra::UnitQuaternion::new_normalize(quat(x, Q));
        let widest = covers
            .iter()
            .map(|b| b.1)
            .chain([BODY])
            .max()
            .unwrap_or(BODY);
        let mut share = vec![[0.0; 6]; n_ips];
        for c in 0..widest {
            let mut steps = vec![0.0; n];
            let cols: Vec<usize> = released
                .iter()
                .map(|&k| BODY * (k + 1) + c)
                .chain(covers.iter().filter(|b| c < b.1).map(|b| b.0 + c))
                .collect();
            for &j in &cols {
                steps[j] = fd_step(x[j]);
                xp[j] = x[j] + steps[j];
            }
            self.deriv(t, &xp, &mut f1);
            evals += 1;
            for &j in &cols {
                xp[j] = x[j];
            }
            for &k in &released {
                let r = self.inner.link_response(k)?;
                for (s, (a, b)) in share[k].iter_mut().zip(r.iter().zip(base[k].iter())) {
                    *s = a - b;
                }
            }
            // Σ over the connections of their shares of R0ᵀv̇0.
            let total: Vector3<f64> = released
                .iter()
                .map(|&k| Vector3::new(share[k][0], share[k][1], share[k][2]))
                .sum();
            for &k in &released {
                let b = BODY * (k + 1);
                let j = b + c;
                let d = steps[j];
                let own = Vector3::new(share[k][0], share[k][1], share[k][2]);
                // Own rows, the other connections' share through v̇0 put back.
                for i in b..b + BODY {
                    jac[(i, j)] = (f1[i] - f0[i]) / d;
                }
                for a in 0..3 {
                    jac[(b + V + a, j)] += (total[a] - own[a]) / d;
                }
                // The satellite's rows: its rate from this connection's share.
                let lin = q0 * own;
                for a in 0..3 {
                    jac[(V + a, j)] = lin[a] / d;
                    jac[(W + a, j)] = share[k][3 + a] / d;
                }
                // Every other IPS's u̇ through v̇0.
                for &i in released.iter().filter(|&&i| i != k) {
                    let bi = BODY * (i + 1);
                    for a in 0..3 {
                        jac[(bi + V + a, j)] = -own[a] / d;
                    }
                }
            }
            for cover in covers.iter().filter(|b| c < b.1) {
                let j = cover.0 + c;
                for i in cover.0..cover.0 + cover.1 {
                    jac[(i, j)] = (f1[i] - f0[i]) / steps[j];
                }
            }
        }
        Some(evals)
    }
}

/// R(q) v with q not necessarily of unit norm (its rotation, as `kin::unit` would make it).
fn rotate(q: &Quaternion<f64>, v: &nalgebra::Vector3<f64>) -> nalgebra::Vector3<f64> {
    let qn = nalgebra::UnitQuaternion::new_normalize(*q);
    qn * v
}

impl<S: Deploy> HybridSystem for Corotating<S> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    fn deriv(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        let (mut y, mut dy) = (std::mem::take(&mut self.y), std::mem::take(&mut self.dy));
        self.to_inertial(x, &mut y);
        self.inner.deriv(t, &y, &mut dy);
        dx.copy_from_slice(&dy);
        let q0 = quat(x, Q);
        let q0c = nalgebra::UnitQuaternion::new_normalize(q0).conjugate();
        let w0 = v3(x, W);
        let a0 = v3(&dy, V);
        for k in self.released() {
            let b = BODY * (k + 1);
            let (rho, u) = (v3(x, b + R), v3(x, b + V));
            // ρ̇ = u − ω0 × ρ, u̇ = R0ᵀ(v̇_k − v̇0) − ω0 × u (Ṙ0 = R0 [ω0]×).
            set_v3(dx, b + R, &(u - w0.cross(&rho)));
            set_v3(dx, b + V, &(q0c * (v3(&dy, b + V) - a0) - w0.cross(&u)));
            // δq̇ = ½ δq ⊗ (0, ω_k) − ½ (0, ω0) ⊗ δq.
            let dq = quat(x, b + Q);
            let wk = v3(x, b + W);
            let rate = (dq * Quaternion::from_imag(wk) - Quaternion::from_imag(w0) * dq) * 0.5;
            set_quat(dx, b + Q, &rate);
        }
        self.y = y;
        self.dy = dy;
    }

    fn n_switches(&self) -> usize {
        self.inner.n_switches()
    }

    fn switches(&mut self, t: f64, x: &[f64], g: &mut [f64]) {
        self.with_inertial(x, |s, y| s.switches(t, y, g));
    }

    fn apply_event(&mut self, t: f64, x: &mut [f64], i: usize) {
        self.inertially(x, |s, y| s.apply_event(t, y, i));
    }

    fn project(&self, x: &mut [f64]) -> f64 {
        // The quaternion slots are the same in both coordinates (q0 and δq_k).
        self.inner.project(x)
    }

    fn check(&self, t: f64, x: &[f64]) -> Result<(), SimError> {
        let mut y = vec![0.0; x.len()];
        self.to_inertial(x, &mut y);
        self.inner.check(t, &y)
    }

    fn settling_s(&self) -> f64 {
        self.inner.settling_s()
    }

    fn component_body(&self, i: usize) -> String {
        self.inner.component_body(i)
    }

    fn jacobian(
        &mut self,
        t: f64,
        x: &[f64],
        _f0: &[f64],
        jac: &mut DMatrix<f64>,
    ) -> Option<usize> {
        self.structured_jacobian(t, x, jac)
    }
}

impl<S: Deploy> Sampler for Corotating<S> {
    fn sample(&mut self, t: f64, x: &[f64]) -> Result<Sample, SimError> {
        self.with_inertial(x, |s, y| s.sample(t, y))
    }
}

impl<S: Deploy> Deploy for Corotating<S> {
    fn initial_state(&self, s: &spinsat_scenario::Scenario) -> Vec<f64> {
        // Every IPS stowed: the coordinates agree.
        self.inner.initial_state(s)
    }

    fn release(&mut self, k: usize, x: &mut [f64]) {
        let mut y = std::mem::take(&mut self.y);
        self.to_inertial(x, &mut y);
        self.inner.release(k, &mut y);
        self.released[k] = true;
        self.to_corotating(&y, x);
        self.y = y;
    }

    fn separate(&mut self, c: usize, t: f64, x: &mut [f64]) {
        self.inertially(x, |s, y| s.separate(c, t, y));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expand::Expand;
    use nalgebra::Vector3;
    use spinsat_scenario::Scenario;

    /// The structured Jacobian (27 evaluations) equals the one formed a column at a time
    /// (65 evaluations) on a deployed model E state with every tie taut, moving and
    /// spinning: the split of the satellite's rate by connection is exact, so the two
    /// differ only by the differences' round-off.
    #[test]
    fn structured_jacobian_equals_the_columnwise_one() {
        let s = Scenario::paper();
        let n = s.ips.count;
        let mut c = Corotating::new(Expand::new(&s, false), n);
        let mut x = c.initial_state(&s);
        for k in 0..n {
            c.release(k, &mut x);
        }
        // Each IPS 0.1 mm beyond its taut tie, drifting, and turning on its own.
        for k in 0..n {
            let b = BODY * (k + 1);
            let a = s.expand_tie_point_m(k);
            let out = (v3(&x, b + R) - a).normalize();
            let rho = a + out * (s.expand.tie_length_m + 1e-4) + Vector3::z() * 0.02;
            set_v3(&mut x, b + R, &rho);
            set_v3(&mut x, b + V, &Vector3::new(0.01, -0.02, 0.03 * k as f64));
            let w = v3(&x, W) + Vector3::new(0.1, 0.0, -0.2);
            set_v3(&mut x, b + W, &w);
        }
        let mut y = vec![0.0; x.len()];
        c.to_inertial(&x, &mut y);
        c.inner.free_all(&y);
        let m = x.len();
        let mut f0 = vec![0.0; m];
        c.deriv(0.0, &x, &mut f0);
        let mut structured = DMatrix::zeros(m, m);
        let evals = c.jacobian(0.0, &x, &f0, &mut structured).unwrap();
        assert_eq!(evals, 27);
        let mut columns = DMatrix::zeros(m, m);
        let (mut xp, mut f1) = (x.clone(), vec![0.0; m]);
        for j in 0..m {
            let d = fd_step(x[j]);
            xp[j] = x[j] + d;
            c.deriv(0.0, &xp, &mut f1);
            xp[j] = x[j];
            for i in 0..m {
                columns[(i, j)] = (f1[i] - f0[i]) / d;
            }
        }
        let scale = columns.abs().max();
        let diff = (&structured - &columns).abs().max();
        // The stiff entries are k/m ≈ 5e7 s⁻². Both are forward differences, whose error is
        // δ·∂²f: the tie's direction turns with the offset, ∂²f ≈ k/(m L) ≈ 1.7e8 s⁻²/m,
        // times δ ≈ 1.5e-8 m gives ≈ 2.5 s⁻², 5e-8 of k/m, and the structured one moves
        // four IPS at once. Measured 1.2 s⁻² (2.3e-8); a connection's share left out or
        // counted twice would be k/M0 ≈ 1e5 s⁻².
        assert!(scale > 1e7, "the ties are taut: {scale:e}");
        assert!(diff <= 1e-7 * scale, "{diff:e} of {scale:e}");
    }
}
