//! Model E, spring expansion (paper §3.2; docs/physics.md §4).
//!
//! State y = 13 numbers per body, satellite first: [r (N) | q (4) | v (N) | ω (own
//! frame)]. Before its release an IPS is rigidly locked at its stowed pose and carried by
//! the satellite (its slots are stale and rebuilt from the satellite's state when needed);
//! after release it is a free body acted on by its 6-DOF spring–damper and its
//! tension-only stop. The stop's tightening and slackening are located as events.

use nalgebra::{Cholesky, Matrix3, Matrix6, U6, UnitQuaternion, Vector3};
use spinsat_scenario::{BodyState, Sample, Scenario, body_name};

use crate::SimError;
use crate::covers::Covers;
use crate::kin::{self, quat_rate, set_quat, set_v3, stack, v3};
use crate::ode::HybridSystem;
use crate::record::{Deploy, Sampler};

const BODY: usize = 13;
const R: usize = 0;
const Q: usize = 3;
const V: usize = 7;
const W: usize = 10;

/// Loads of one released connection.
struct Link {
    /// Force on the IPS, in N (spring + damper + stop).
    force_n: Vector3<f64>,
    /// Torque on the IPS about its CoM, in Bk.
    torque_bk: Vector3<f64>,
    /// Force on the satellite, in B0.
    sat_force_b0: Vector3<f64>,
    /// Torque on the satellite about its CoM, in B0.
    sat_torque_b0: Vector3<f64>,
}

pub(crate) struct Expand {
    paper: bool,
    n: usize,
    m0: f64,
    j0: Matrix3<f64>,
    /// Per IPS: mass, central inertia (Bk) and its inverse.
    mk: Vec<f64>,
    jk: Vec<Matrix3<f64>>,
    jk_inv: Vec<Matrix3<f64>>,
    /// Stowed CoM ρ_k in B0 (attitude B0).
    stowed: Vec<Vector3<f64>>,
    /// Spring anchors ξ_k in B0.
    anchor: Vec<Vector3<f64>>,
    /// Stop tie points a_k in B0.
    tie: Vec<Vector3<f64>>,
    tie_len: f64,
    /// Per IPS: the 6-DOF stiffness and damping (the fixture's times the case's factors).
    stiff: Vec<Matrix6<f64>>,
    damp: Vec<Matrix6<f64>>,
    k_stop: f64,
    c_stop: f64,
    released: Vec<bool>,
    taut: Vec<bool>,
    /// The flight's covers while they are carried (none for a deployment case).
    pub(crate) covers: Covers,
    /// Cholesky factor of the 6×6 mass matrix of the satellite with its locked IPS (None
    /// if singular); refreshed at every release.
    locked_factor: Option<Cholesky<f64, U6>>,
    // Results of the last evaluation.
    a0: Vector3<f64>,
    w0_dot: Vector3<f64>,
    fd: Vector3<f64>,
    md: Vector3<f64>,
    links: Vec<Option<Link>>,
}

/// Relative kinematics of IPS k with respect to the satellite.
struct Rel {
    delta: Vector3<f64>,
    theta: Vector3<f64>,
    /// Vector part of δq (hemisphere w ≥ 0) and its scalar part: the paper's coordinate.
    dq_vec: Vector3<f64>,
    dq_w: f64,
    /// δq itself (for J_r⁻ᵀ without trigonometry).
    dq: UnitQuaternion<f64>,
    delta_dot: Vector3<f64>,
    w_rel: Vector3<f64>,
    /// δR_k (Bk → B0).
    drot: Matrix3<f64>,
    /// ρ_k = R0ᵀ (r_k − r_0).
    rho: Vector3<f64>,
    /// R_k (Bk → N).
    rkm: Matrix3<f64>,
}

/// The satellite's kinematics at one state, computed once per evaluation: every
/// connection needs R0 and its transpose, which were formed per connection and again per
/// stop (callgrind: 5 % of the instructions of a model-E run at rtol 1e-8).
struct Sat {
    r: Vector3<f64>,
    v: Vector3<f64>,
    w: Vector3<f64>,
    q: UnitQuaternion<f64>,
    /// R0 (B0 → N) and R0ᵀ.
    rm: Matrix3<f64>,
    rt: Matrix3<f64>,
}

impl Sat {
    fn new(y: &[f64]) -> Sat {
        let q = kin::unit(y, Q);
        let rm = *q.to_rotation_matrix().matrix();
        Sat {
            r: v3(y, R),
            v: v3(y, V),
            w: v3(y, W),
            q,
            rm,
            rt: rm.transpose(),
        }
    }
}

/// Stop state of IPS k.
struct Tie {
    /// Unit vector from a_k to the IPS CoM, in N.
    u: Vector3<f64>,
    stretch_m: f64,
    rate_m_s: f64,
}

impl Expand {
    pub(crate) fn new(s: &Scenario, paper: bool) -> Expand {
        let n = s.ips.count;
        let ips: Vec<_> = (0..n).map(|k| s.expand_ips_mass_properties_of(k)).collect();
        let mut e = Expand {
            paper,
            n,
            m0: s.satellite.mass_kg,
            j0: s.satellite.inertia_kg_m2,
            mk: ips.iter().map(|p| p.mass_kg).collect(),
            jk: ips.iter().map(|p| p.inertia_kg_m2).collect(),
            jk_inv: ips
                .iter()
                .map(|p| p.inertia_kg_m2.try_inverse().unwrap_or_else(Matrix3::zeros))
                .collect(),
            stowed: (0..n).map(|k| s.expand_stowed_com_m(k)).collect(),
            anchor: (0..n).map(|k| s.expand_anchor_m(k)).collect(),
            tie: (0..n).map(|k| s.expand_tie_point_m(k)).collect(),
            tie_len: s.expand.tie_length_m,
            stiff: (0..n)
                .map(|k| s.expand.stiffness * s.ips.spring_scale_of(k))
                .collect(),
            damp: (0..n)
                .map(|k| s.expand.damping * s.ips.damper_scale_of(k))
                .collect(),
            k_stop: s.expand.stop_stiffness_n_per_m,
            c_stop: s.expand.stop_damping_n_s_per_m,
            released: vec![false; n],
            taut: vec![false; n],
            covers: Covers::default(),
            locked_factor: None,
            a0: Vector3::zeros(),
            w0_dot: Vector3::zeros(),
            fd: Vector3::zeros(),
            md: Vector3::zeros(),
            links: (0..n).map(|_| None).collect(),
        };
        e.refresh_locked_factor();
        e
    }

    /// Every IPS free, its tie taut where `y` stretches it (the linearisation about a
    /// deployed state, docs/physics.md §13).
    pub(crate) fn free_all(&mut self, y: &[f64]) {
        self.released.fill(true);
        self.refresh_locked_factor();
        for k in 0..self.n {
            self.taut[k] = self.tie_switch(y, k) > 0.0;
        }
    }

    fn base(k: usize) -> usize {
        BODY * (k + 1)
    }

    /// Write the rigidly-locked state of IPS k (stowed pose, co-rotating) into y.
    fn attach(&self, y: &mut [f64], k: usize) {
        let q0 = kin::unit(y, Q);
        let w0 = v3(y, W);
        let b = Expand::base(k);
        let r = v3(y, R) + q0 * self.stowed[k];
        let v = v3(y, V) + q0 * w0.cross(&self.stowed[k]);
        set_v3(y, b + R, &r);
        set_quat(y, b + Q, q0.as_ref());
        set_v3(y, b + V, &v);
        set_v3(y, b + W, &w0);
    }

    fn relative(&self, sat: &Sat, y: &[f64], k: usize) -> Rel {
        let b = Expand::base(k);
        let qk = kin::unit(y, b + Q);
        let rkm = *qk.to_rotation_matrix().matrix();
        let dq = sat.q.inverse() * qk;
        let drot = sat.rt * rkm;
        let rho = sat.rt * (v3(y, b + R) - sat.r);
        let delta = drot.transpose() * (rho - self.anchor[k]);
        let rel_v_n = v3(y, b + V) - sat.v - sat.rm * sat.w.cross(&rho);
        let delta_dot = rkm.transpose() * rel_v_n;
        let w_rel = v3(y, b + W) - drot.transpose() * sat.w;
        let dqh = if dq.w < 0.0 {
            -dq.into_inner()
        } else {
            dq.into_inner()
        };
        Rel {
            delta,
            theta: kin::log(&dq),
            dq_vec: dqh.imag(),
            dq_w: dqh.w,
            dq,
            delta_dot,
            w_rel,
            drot,
            rho,
            rkm,
        }
    }

    fn tie_state(&self, sat: &Sat, y: &[f64], k: usize) -> Tie {
        let b = Expand::base(k);
        let a_n = sat.r + sat.rm * self.tie[k];
        let u = v3(y, b + R) - a_n;
        let s = u.norm();
        let u = if s > 0.0 { u / s } else { Vector3::x() };
        let va = sat.v + sat.rm * sat.w.cross(&self.tie[k]);
        Tie {
            u,
            stretch_m: s - self.tie_len,
            rate_m_s: u.dot(&(v3(y, b + V) - va)),
        }
    }

    /// Spring–damper wrench on IPS k at its CoM in Bk, and the spring potential.
    fn spring(&self, rel: &Rel, k: usize) -> (Vector3<f64>, Vector3<f64>, f64) {
        let (stiff, damp) = (&self.stiff[k], &self.damp[k]);
        if self.paper {
            // Paper eq. 11 literally: stiffness on [Δ; vec δq], damping on their time
            // derivatives (dΔ/dt = Δ̇ − ω_rel × Δ, d vec δq/dt = ½(w ω_rel + vec × ω_rel)).
            let x = stack(&rel.delta, &rel.dq_vec);
            let ddelta = rel.delta_dot - rel.w_rel.cross(&rel.delta);
            let dvec = (rel.w_rel * rel.dq_w + rel.dq_vec.cross(&rel.w_rel)) * 0.5;
            let xd = stack(&ddelta, &dvec);
            let f = -(stiff * x + damp * xd);
            let v = 0.5 * x.dot(&(stiff * x));
            (f.fixed_rows::<3>(0).into(), f.fixed_rows::<3>(3).into(), v)
        } else {
            // Conservative wrench from V = ½[Δ;θ]ᵀK[Δ;θ] (docs/physics.md §4).
            let x = stack(&rel.delta, &rel.theta);
            let g = stiff * x;
            let g_d: Vector3<f64> = g.fixed_rows::<3>(0).into();
            let g_t: Vector3<f64> = g.fixed_rows::<3>(3).into();
            let d = damp * stack(&rel.delta_dot, &rel.w_rel);
            let force = -g_d - d.fixed_rows::<3>(0);
            let torque = rel.delta.cross(&g_d)
                - kin::jr_inv_t_mul(&rel.dq, &rel.theta, &g_t)
                - d.fixed_rows::<3>(3);
            (force, torque, 0.5 * x.dot(&g))
        }
    }

    fn tension(&self, tie: &Tie) -> f64 {
        self.k_stop * tie.stretch_m + self.c_stop * tie.rate_m_s
    }

    fn link(&self, sat: &Sat, y: &[f64], k: usize) -> Link {
        let rel = self.relative(sat, y, k);
        let (f_bk, m_bk, _) = self.spring(&rel, k);
        let mut force_n = rel.rkm * f_bk;
        let f_b0 = rel.drot * f_bk;
        let mut sat_force_b0 = -f_b0;
        let mut sat_torque_b0 = if self.paper {
            -(rel.drot * m_bk)
        } else {
            -(rel.drot * m_bk) - rel.rho.cross(&f_b0)
        };
        if self.taut[k] {
            let tie = self.tie_state(sat, y, k);
            let t = self.tension(&tie);
            force_n -= tie.u * t;
            let on_sat_b0 = sat.rt * (tie.u * t);
            sat_force_b0 += on_sat_b0;
            if !self.paper {
                sat_torque_b0 += self.tie[k].cross(&on_sat_b0);
            }
        }
        Link {
            force_n,
            torque_bk: m_bk,
            sat_force_b0,
            sat_torque_b0,
        }
    }

    fn evaluate(&mut self, t: f64, y: &[f64]) -> Result<(), SimError> {
        let w0 = v3(y, W);
        let sat = Sat::new(y);
        let mut f0 = Vector3::zeros();
        let mut t0 = Vector3::zeros();
        for k in 0..self.n {
            self.links[k] = if self.released[k] {
                let l = self.link(&sat, y, k);
                f0 += l.sat_force_b0;
                t0 += l.sat_torque_b0;
                Some(l)
            } else {
                None
            };
        }
        // Satellite plus locked IPS: one rigid body, unknowns (R0ᵀ v̇0, ω̇0). Its mass
        // matrix changes only at a release, so its factor is kept (`locked_factor`).
        let mut rhs_v = f0;
        let mut rhs_w = t0 - w0.cross(&(self.j0 * w0));
        for k in (0..self.n).filter(|&k| !self.released[k]) {
            let rho = self.stowed[k];
            let b = w0.cross(&w0.cross(&rho));
            rhs_v -= b * self.mk[k];
            rhs_w -= rho.cross(&b) * self.mk[k] + w0.cross(&(self.jk[k] * w0));
        }
        let mut rhs = stack(&rhs_v, &rhs_w);
        if !self.covers.parts.is_empty() {
            let mut unused = Matrix6::zeros();
            self.covers.add_to(&w0, &mut unused, Some(&mut rhs));
        }
        let sol = self
            .locked_factor
            .as_ref()
            .ok_or(SimError::Singular { t_s: t })?
            .solve(&rhs);
        self.a0 = sol.fixed_rows::<3>(0).into();
        self.w0_dot = sol.fixed_rows::<3>(3).into();
        // Disturbance: connection loads on the satellite, lock loads of locked IPS.
        let mut fd = f0;
        let mut md = t0;
        for k in (0..self.n).filter(|&k| !self.released[k]) {
            let rho = self.stowed[k];
            let a_k = self.a0 + self.w0_dot.cross(&rho) + w0.cross(&w0.cross(&rho));
            let f_k = a_k * self.mk[k];
            fd -= f_k;
            md -= self.jk[k] * self.w0_dot + w0.cross(&(self.jk[k] * w0)) + rho.cross(&f_k);
        }
        self.covers
            .loads(&self.a0, &self.w0_dot, &w0, &mut fd, &mut md);
        self.fd = fd;
        self.md = md;
        Ok(())
    }

    /// Switching function of the stop of IPS k: min(k δ, k δ + c δ̇), positive iff taut.
    fn tie_switch(&self, y: &[f64], k: usize) -> f64 {
        let tie = self.tie_state(&Sat::new(y), y, k);
        let kd = self.k_stop * tie.stretch_m;
        kd.min(kd + self.c_stop * tie.rate_m_s)
    }

    /// Factor the mass matrix of the satellite with its locked IPS rigidly attached, for
    /// the unknowns (R0ᵀ v̇0, ω̇0): [m I, −Σ m_k[ρ_k]×; Σ m_k[ρ_k]×, J_c], symmetric
    /// (−[ρ]× = [ρ]×ᵀ) and positive definite.
    pub(crate) fn refresh_locked_factor(&mut self) {
        self.locked_factor = self.rigid_mass_matrix().cholesky();
    }

    /// The 6×6 mass matrix of the satellite with its locked IPS and attached covers, in
    /// (R0ᵀv0, ω0).
    pub(crate) fn rigid_mass_matrix(&self) -> Matrix6<f64> {
        let mut m_lin = self.m0;
        let mut coupling = Matrix3::zeros();
        let mut j_c = self.j0;
        for k in (0..self.n).filter(|&k| !self.released[k]) {
            let rx = kin::skew(&self.stowed[k]);
            m_lin += self.mk[k];
            coupling += rx * self.mk[k];
            j_c += self.jk[k] + rx.transpose() * rx * self.mk[k];
        }
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * m_lin));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-coupling));
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&coupling);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&j_c);
        self.covers.add_to(&Vector3::zeros(), &mut m, None);
        m
    }
}

impl HybridSystem for Expand {
    fn dim(&self) -> usize {
        BODY * (self.n + 1)
    }

    fn deriv(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        if self.evaluate(t, y).is_err() {
            dy.fill(f64::NAN);
            return;
        }
        let q0 = kin::unit(y, Q);
        set_v3(dy, R, &v3(y, V));
        set_quat(dy, Q, &quat_rate(&kin::quat(y, Q), &v3(y, W)));
        set_v3(dy, V, &(q0 * self.a0));
        set_v3(dy, W, &self.w0_dot);
        for k in 0..self.n {
            let b = Expand::base(k);
            match &self.links[k] {
                None => dy[b..b + BODY].fill(0.0),
                Some(l) => {
                    let wk = v3(y, b + W);
                    set_v3(dy, b + R, &v3(y, b + V));
                    set_quat(dy, b + Q, &quat_rate(&kin::quat(y, b + Q), &wk));
                    set_v3(dy, b + V, &(l.force_n / self.mk[k]));
                    let wdot = self.jk_inv[k] * (l.torque_bk - wk.cross(&(self.jk[k] * wk)));
                    set_v3(dy, b + W, &wdot);
                }
            }
        }
    }

    fn n_switches(&self) -> usize {
        self.n
    }

    fn switches(&mut self, _t: f64, y: &[f64], g: &mut [f64]) {
        for (k, gk) in g.iter_mut().enumerate() {
            *gk = if !self.released[k] {
                1.0
            } else {
                let s = self.tie_switch(y, k);
                if self.taut[k] { s } else { -s }
            };
        }
    }

    fn apply_event(&mut self, _t: f64, _y: &mut [f64], i: usize) {
        self.taut[i] = !self.taut[i];
    }

    fn project(&self, y: &mut [f64]) -> f64 {
        let mut drift = kin::normalize_at(y, Q);
        for k in (0..self.n).filter(|&k| self.released[k]) {
            drift = drift.max(kin::normalize_at(y, Expand::base(k) + Q));
        }
        drift
    }

    fn component_body(&self, i: usize) -> String {
        body_name(i / BODY)
    }

    fn settling_s(&self) -> f64 {
        // A tie's pulse: the stop on the lightest IPS rings at ω = √(k/m) (7.1e3 rad/s,
        // critically damped, on the default fixture): 15/ω brings a critically damped
        // transient to (1 + 15)e⁻¹⁵ ≈ 5e-6 of its start (2.1 ms here).
        let m = self.mk.iter().copied().fold(f64::INFINITY, f64::min);
        if self.k_stop > 0.0 && m.is_finite() {
            15.0 / (self.k_stop / m).sqrt()
        } else {
            0.0
        }
    }

    fn jacobian_bodies(&self) -> Vec<(usize, usize)> {
        (0..=self.n).map(|b| (BODY * b, BODY)).collect()
    }

    fn check(&self, t: f64, y: &[f64]) -> Result<(), SimError> {
        for b in 0..=self.n {
            let i = BODY * b;
            if b > 0 && !self.released[b - 1] {
                continue;
            }
            if let Some(j) = (0..BODY).find(|&j| !y[i + j].is_finite()) {
                let what = match j {
                    0..=2 => "position",
                    3..=6 => "attitude",
                    7..=9 => "velocity",
                    _ => "angular velocity",
                };
                return Err(SimError::NonFinite {
                    t_s: t,
                    body: body_name(b),
                    what: what.into(),
                });
            }
            let v = v3(y, i + V).norm();
            let w = v3(y, i + W).norm();
            if v > 1e4 || w > 1e5 {
                return Err(SimError::Diverged {
                    t_s: t,
                    body: body_name(b),
                    what: format!("|v| = {v} m/s, |ω| = {w} rad/s"),
                });
            }
        }
        Ok(())
    }
}

impl Sampler for Expand {
    fn sample(&mut self, t: f64, y: &[f64]) -> Result<Sample, SimError> {
        let mut y = y.to_vec();
        for k in (0..self.n).filter(|&k| !self.released[k]) {
            self.attach(&mut y, k);
        }
        self.evaluate(t, &y)?;
        let mut energy = 0.0;
        for k in 0..self.n {
            let sat = Sat::new(&y);
            let (_, _, v) = self.spring(&self.relative(&sat, &y, k), k);
            energy += v;
            let tie = self.tie_state(&sat, &y, k);
            if tie.stretch_m > 0.0 {
                energy += 0.5 * self.k_stop * tie.stretch_m * tie.stretch_m;
            }
        }
        let bodies = (0..=self.n)
            .map(|b| {
                let i = BODY * b;
                BodyState {
                    r_m: v3(&y, i + R),
                    v_m_s: v3(&y, i + V),
                    q: *UnitQuaternion::new_normalize(kin::quat(&y, i + Q)).as_ref(),
                    w_rad_s: v3(&y, i + W),
                }
            })
            .collect();
        Ok(Sample {
            t_s: t,
            bodies,
            hinges: Vec::new(),
            fd_n: self.fd,
            md_n_m: self.md,
            e_spring_j: energy,
        })
    }
}

impl Deploy for Expand {
    fn initial_state(&self, s: &Scenario) -> Vec<f64> {
        let mut y = vec![0.0; self.dim()];
        let sat = &s.satellite;
        set_v3(&mut y, R, &sat.position_m);
        set_quat(&mut y, Q, sat.attitude().as_ref());
        set_v3(&mut y, V, &sat.velocity_m_s);
        set_v3(&mut y, W, &sat.omega0_rad_s);
        for k in 0..self.n {
            self.attach(&mut y, k);
        }
        y
    }

    fn link_response(&self, k: usize) -> Option<[f64; 6]> {
        // The satellite's unknowns solve M x = Σ_k (connection loads) + terms of no IPS,
        // M constant between releases: each connection's share is M⁻¹ of its loads.
        let l = self.links[k].as_ref()?;
        let x = self
            .locked_factor
            .as_ref()?
            .solve(&stack(&l.sat_force_b0, &l.sat_torque_b0));
        Some([x[0], x[1], x[2], x[3], x[4], x[5]])
    }

    fn release(&mut self, k: usize, y: &mut [f64]) {
        self.attach(y, k);
        self.released[k] = true;
        self.refresh_locked_factor();
        self.taut[k] = self.tie_switch(y, k) > 0.0;
    }
}
