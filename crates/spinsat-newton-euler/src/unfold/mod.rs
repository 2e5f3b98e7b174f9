//! Model U, spring-hinge unfolding (paper §3.1; docs/physics.md §3).
//!
//! State y = [r0 (N, 3) | q0 (4) | v0 (N, 3) | ω0 (B0, 3) | α_1..α_n | α̇_1..α̇_n]. The packs'
//! states follow from the hinge constraint (paper eq. 5). A locked hinge has α = α0,
//! α̇ = 0 and no degree of freedom; a latched one (docs/physics.md §10) α = 0, α̇ = 0 and
//! none either.

mod latch;

use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};
use spinsat_scenario::{BodyState, HingeState, Sample, Scenario, body_name};

use crate::SimError;
use crate::covers::Covers;
use crate::kin::{self, quat_rate, set_quat, set_v3, stack, v3};
use crate::ode::HybridSystem;
use crate::record::{Deploy, Sampler};

const R0: usize = 0;
const Q0: usize = 3;
const V0: usize = 7;
const W0: usize = 10;
const HINGES: usize = 13;

/// Accelerations and connection loads at one instant, all in B0.
#[derive(Default, Clone)]
struct Accel {
    /// R0ᵀ v̇0.
    a0: Vector3<f64>,
    /// ω̇0.
    w0_dot: Vector3<f64>,
    /// α̈_k.
    alpha_ddot: Vec<f64>,
    /// Disturbance force F_d and torque M_d on the satellite.
    fd: Vector3<f64>,
    md: Vector3<f64>,
}

/// Per-pack geometry at the current hinge angle, in B0.
struct PackGeom {
    /// δR_k = Rx(α_k).
    drot: Rotation3<f64>,
    /// CoM ρ_k = P_k + s_k.
    rho: Vector3<f64>,
    /// x̂ × s_k: the CoM velocity per unit α̇.
    xs: Vector3<f64>,
    /// Central inertia δR_k J_k δR_kᵀ.
    j: Matrix3<f64>,
    /// Pack angular velocity Ω_k = ω0 + x̂ α̇_k.
    omega: Vector3<f64>,
    /// Velocity-product acceleration of the CoM: ω0×(ω0×ρ) + 2α̇ ω0×(x̂×s) + α̇² x̂×(x̂×s).
    bias_lin: Vector3<f64>,
    /// Velocity-product angular acceleration: −α̇ x̂ × ω0.
    bias_ang: Vector3<f64>,
}

pub(crate) struct Unfold {
    paper: bool,
    n: usize,
    m0: f64,
    j0: Matrix3<f64>,
    /// Pack masses, kg.
    mk: Vec<f64>,
    /// Pack central inertia in Bk.
    jk: Vec<Matrix3<f64>>,
    /// Hinge points P_k in B0.
    p: Vec<Vector3<f64>>,
    /// Levers c_k in Bk.
    c: Vec<Vector3<f64>>,
    /// The fixture's pack inertia about the hinge line, the inertia the hinge law is per
    /// unit of.
    ih: f64,
    /// Each pack's own inertia about its hinge line (the paper form's acceleration form).
    ih_k: Vec<f64>,
    /// Per hinge: K and Ξ of paper eq. 8 times the case's factors (the hinge torque is
    /// −I_h (K α + Ξ α̇) with the fixture's I_h: a spring of its own).
    k_spring: Vec<f64>,
    xi_damp: Vec<f64>,
    alpha0: f64,
    released: Vec<bool>,
    /// The case's hinges latch when they first reach α = 0.
    pub(crate) latch: bool,
    /// Hinges that have latched (no degree of freedom, α = 0).
    latched: Vec<bool>,
    /// The flight's covers while they are carried (none for a deployment case).
    pub(crate) covers: Covers,
    /// Index of each released hinge among the α̈ unknowns.
    dof: Vec<Option<usize>>,
    // Scratch, allocated once.
    /// Per released hinge: its column b_k of the mass matrix, d_k and its right-hand
    /// side, kept from the elimination for the back-substitution.
    elim: Vec<(Vector6<f64>, f64, f64)>,
    geom: Vec<PackGeom>,
    acc: Accel,
}

impl Unfold {
    pub(crate) fn new(s: &Scenario, paper: bool) -> Unfold {
        let n = s.ips.count;
        Unfold {
            paper,
            n,
            m0: s.satellite.mass_kg,
            j0: s.satellite.inertia_kg_m2,
            mk: (0..n).map(|k| s.ips.mass_of(k)).collect(),
            jk: (0..n)
                .map(|k| s.unfold_pack_mass_properties(k).inertia_kg_m2)
                .collect(),
            p: (0..n).map(|k| s.unfold_hinge_point_m(k)).collect(),
            c: (0..n).map(|k| s.unfold_lever_m(k)).collect(),
            ih: s.unfold_hinge_inertia_kg_m2(),
            ih_k: (0..n).map(|k| s.unfold_hinge_inertia_of(k)).collect(),
            k_spring: (0..n)
                .map(|k| s.unfold.stiffness_per_s2 * s.ips.spring_scale_of(k))
                .collect(),
            xi_damp: (0..n)
                .map(|k| s.unfold.damping_per_s * s.ips.damper_scale_of(k))
                .collect(),
            alpha0: s.unfold.stowed_angle_rad,
            released: vec![false; n],
            latch: false,
            latched: vec![false; n],
            covers: Covers::default(),
            dof: vec![None; n],
            elim: Vec::with_capacity(n),
            geom: Vec::with_capacity(n),
            acc: Accel {
                alpha_ddot: vec![0.0; n],
                ..Accel::default()
            },
        }
    }

    /// Whether hinge k is a degree of freedom: released and not latched.
    fn free(&self, k: usize) -> bool {
        self.released[k] && !self.latched[k]
    }

    /// Number the free hinges among the α̈ unknowns, in IPS order.
    fn renumber(&mut self) {
        let mut next = 0;
        for k in 0..self.n {
            self.dof[k] = self.free(k).then(|| {
                next += 1;
                next - 1
            });
        }
    }

    fn geometry(&mut self, y: &[f64]) {
        let w0 = v3(y, W0);
        self.geom.clear();
        for k in 0..self.n {
            let alpha = y[HINGES + k];
            let ad = y[HINGES + self.n + k];
            // Rx(α) written out: from_axis_angle's general Rodrigues form for a fixed axis
            // was a tenth of the derivative evaluation (callgrind).
            let (sa, ca) = alpha.sin_cos();
            let drot = Rotation3::from_matrix_unchecked(Matrix3::new(
                1.0, 0.0, 0.0, //
                0.0, ca, -sa, //
                0.0, sa, ca,
            ));
            let s = drot * self.c[k];
            let rho = self.p[k] + s;
            let xs = Vector3::x().cross(&s);
            let j = drot.matrix() * self.jk[k] * drot.matrix().transpose();
            let omega = w0 + Vector3::x() * ad;
            let bias_lin = w0.cross(&w0.cross(&rho))
                + w0.cross(&xs) * (2.0 * ad)
                + Vector3::x().cross(&xs) * (ad * ad);
            let bias_ang = -Vector3::x().cross(&w0) * ad;
            self.geom.push(PackGeom {
                drot,
                rho,
                xs,
                j,
                omega,
                bias_lin,
                bias_ang,
            });
        }
    }

    /// Solve for the accelerations at y (geometry must be current) and recover the loads.
    fn accelerations(&mut self, t: f64, y: &[f64]) -> Result<(), SimError> {
        let w0 = v3(y, W0);
        let n = self.n;
        if self.paper {
            self.paper_accelerations(y, &w0);
        } else {
            // Kane / natural orthogonal complement: unknowns x = (A0, ω̇0) of the base and
            // α̈_k of every released hinge. The generalized mass matrix is an arrowhead,
            //     [ M_bb  b_1 … b_h ]
            //     [ b_kᵀ  d_k (diag) ],
            // because a hinge couples only to the base, never to another hinge. So each
            // hinge is eliminated (Schur complement, M_bb − Σ b_k b_kᵀ / d_k) and a fixed
            // 6×6 Cholesky solves the base: allocation-free, unrolled by nalgebra, and
            // a third of the instructions of the dense (6+h)² factorization it replaced
            // (callgrind, model U).
            let mut mbb = Matrix6::zeros();
            let mut rb = Vector6::zeros();
            self.elim.clear();
            for i in 0..3 {
                mbb[(i, i)] = self.m0;
            }
            mbb.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.j0);
            rb.fixed_rows_mut::<3>(3)
                .copy_from(&(-w0.cross(&(self.j0 * w0))));
            self.covers.add_to(&w0, &mut mbb, Some(&mut rb));
            for (k, g) in self.geom.iter().enumerate() {
                let m = self.mk[k];
                let rx = kin::skew(&g.rho);
                // Linear partials: v: I, ω: −[ρ]×, α̇: x̂×s. Angular: ω: I, α̇: x̂ (in B0).
                let mvw = -rx * m; // coefficient of ω̇0 in m a_k
                for i in 0..3 {
                    mbb[(i, i)] += m;
                }
                let mut upper = mbb.fixed_view_mut::<3, 3>(0, 3);
                upper += mvw;
                let mut lower = mbb.fixed_view_mut::<3, 3>(3, 0);
                lower += mvw.transpose();
                let mut ang = mbb.fixed_view_mut::<3, 3>(3, 3);
                // [ρ]×ᵀ[ρ]× = |ρ|² I − ρρᵀ.
                ang += (Matrix3::identity() * g.rho.norm_squared() - g.rho * g.rho.transpose()) * m
                    + g.j;
                let f_lin = -g.bias_lin * m;
                let tau_bias = -(g.j * g.bias_ang + g.omega.cross(&(g.j * g.omega)));
                let f_ang = g.rho.cross(&f_lin) + tau_bias;
                rb += stack(&f_lin, &f_ang);
                if self.dof[k].is_some() {
                    let lin = g.xs * m;
                    let ang = g.rho.cross(&g.xs) * m + g.j * Vector3::x();
                    let d = m * g.xs.norm_squared() + g.j[(0, 0)];
                    let r = g.xs.dot(&f_lin) + Vector3::x().dot(&tau_bias)
                        - self.ih
                            * (self.k_spring[k] * y[HINGES + k]
                                + self.xi_damp[k] * y[HINGES + n + k]);
                    let b = stack(&lin, &ang);
                    mbb -= b * b.transpose() / d;
                    rb -= b * (r / d);
                    self.elim.push((b, d, r));
                }
            }
            let xb = mbb
                .cholesky()
                .ok_or(SimError::Singular { t_s: t })?
                .solve(&rb);
            self.acc.a0 = xb.fixed_rows::<3>(0).into();
            self.acc.w0_dot = xb.fixed_rows::<3>(3).into();
            let mut elim = self.elim.iter();
            for k in 0..n {
                self.acc.alpha_ddot[k] = match self.dof[k].and_then(|_| elim.next()) {
                    Some((b, d, r)) => (r - b.dot(&xb)) / d,
                    None => 0.0,
                };
            }
        }
        // Connection loads, recovered from the pack side (docs/physics.md §3).
        let mut fd = Vector3::zeros();
        let mut md = Vector3::zeros();
        for (k, g) in self.geom.iter().enumerate() {
            let ad2 = self.acc.alpha_ddot[k];
            let a_k = self.acc.a0 + self.acc.w0_dot.cross(&g.rho) + g.xs * ad2 + g.bias_lin;
            let f_k = a_k * self.mk[k];
            let wdot_k = self.acc.w0_dot + Vector3::x() * ad2 + g.bias_ang;
            let tau_cm = g.j * wdot_k + g.omega.cross(&(g.j * g.omega));
            fd -= f_k;
            if self.paper {
                // Paper eq. 2: Σ M_udk,0 = −Σ δR_k (J_k ω̇_k + ω_k × J_k ω_k), no moment arms.
                md -= tau_cm;
            } else {
                md -= tau_cm + g.rho.cross(&f_k);
            }
        }
        self.covers
            .loads(&self.acc.a0, &self.acc.w0_dot, &w0, &mut fd, &mut md);
        self.acc.fd = fd;
        self.acc.md = md;
        Ok(())
    }

    /// Paper eq. 9 as published (docs/physics.md §3, "paper").
    fn paper_accelerations(&mut self, y: &[f64], w0: &Vector3<f64>) {
        let n = self.n;
        for k in 0..n {
            self.acc.alpha_ddot[k] = if self.free(k) {
                // The hinge torque over this pack's own hinge inertia (1 for the fixture's).
                let ratio = self.ih / self.ih_k[k];
                (-self.k_spring[k] * y[HINGES + k] - self.xi_damp[k] * y[HINGES + n + k]) * ratio
            } else {
                0.0
            };
        }
        let mut jua = self.j0;
        let mut rhs = -w0.cross(&(self.j0 * w0));
        for (k, g) in self.geom.iter().enumerate() {
            jua += g.j;
            let wdot_rel = g.bias_ang + Vector3::x() * self.acc.alpha_ddot[k];
            rhs -= g.j * wdot_rel + g.omega.cross(&(g.j * g.omega));
        }
        let w0_dot = jua.try_inverse().unwrap_or_else(Matrix3::zeros) * rhs;
        // m_ua A0 = −Σ m_k (ω̇0 × ρ_k + α̈ x̂ × s_k + bias): linear momentum conserved.
        let mua = self.m0 + self.mk.iter().sum::<f64>();
        let mut sum = Vector3::zeros();
        for (k, g) in self.geom.iter().enumerate() {
            sum += (w0_dot.cross(&g.rho) + g.xs * self.acc.alpha_ddot[k] + g.bias_lin) * self.mk[k];
        }
        self.acc.a0 = -sum / mua;
        self.acc.w0_dot = w0_dot;
    }
}

impl HybridSystem for Unfold {
    fn dim(&self) -> usize {
        HINGES + 2 * self.n
    }

    fn n_switches(&self) -> usize {
        if self.latch { self.n } else { 0 }
    }

    /// A free hinge's g_k = α_k·sgn(α0): it latches when g turns negative.
    fn switches(&mut self, _t: f64, y: &[f64], g: &mut [f64]) {
        let sign = if self.alpha0 < 0.0 { -1.0 } else { 1.0 };
        for (k, gk) in g.iter_mut().enumerate() {
            *gk = if self.free(k) {
                y[HINGES + k] * sign
            } else {
                1.0
            };
        }
    }

    fn apply_event(&mut self, t: f64, y: &mut [f64], k: usize) {
        self.latch_hinge(t, y, k);
    }

    fn deriv(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        self.geometry(y);
        if self.accelerations(t, y).is_err() {
            dy.fill(f64::NAN);
            return;
        }
        let q0 = kin::unit(y, Q0);
        let w0 = v3(y, W0);
        set_v3(dy, R0, &v3(y, V0));
        set_quat(dy, Q0, &quat_rate(&kin::quat(y, Q0), &w0));
        set_v3(dy, V0, &(q0 * self.acc.a0));
        set_v3(dy, W0, &self.acc.w0_dot);
        for k in 0..self.n {
            dy[HINGES + k] = if self.free(k) {
                y[HINGES + self.n + k]
            } else {
                0.0
            };
            dy[HINGES + self.n + k] = self.acc.alpha_ddot[k];
        }
    }

    fn project(&self, y: &mut [f64]) -> f64 {
        kin::normalize_at(y, Q0)
    }

    fn check(&self, t: f64, y: &[f64]) -> Result<(), SimError> {
        check_finite(t, y, self.n)
    }

    fn component_body(&self, i: usize) -> String {
        if i < HINGES {
            "sat".into()
        } else {
            format!("the hinge of ips{}", (i - HINGES) / 2 + 1)
        }
    }
}

fn check_finite(t: f64, y: &[f64], n: usize) -> Result<(), SimError> {
    let names = ["position", "attitude", "velocity", "angular velocity"];
    let ranges = [(R0, 3), (Q0, 4), (V0, 3), (W0, 3)];
    for (name, (i, len)) in names.iter().zip(ranges) {
        if y[i..i + len].iter().any(|x| !x.is_finite()) {
            return Err(SimError::NonFinite {
                t_s: t,
                body: "sat".into(),
                what: (*name).into(),
            });
        }
    }
    for k in 0..n {
        for (what, i) in [("hinge angle", HINGES + k), ("hinge rate", HINGES + n + k)] {
            if !y[i].is_finite() {
                return Err(SimError::NonFinite {
                    t_s: t,
                    body: body_name(k + 1),
                    what: what.into(),
                });
            }
        }
        let rate = y[HINGES + n + k];
        if rate.abs() > 1e4 {
            return Err(SimError::Diverged {
                t_s: t,
                body: body_name(k + 1),
                what: format!("hinge rate {rate} rad/s"),
            });
        }
    }
    let w = v3(y, W0).norm();
    if w > 1e5 {
        return Err(SimError::Diverged {
            t_s: t,
            body: "sat".into(),
            what: format!("|ω0| = {w} rad/s"),
        });
    }
    Ok(())
}

impl Sampler for Unfold {
    fn sample(&mut self, t: f64, y: &[f64]) -> Result<Sample, SimError> {
        self.geometry(y);
        self.accelerations(t, y)?;
        let q0u = kin::unit(y, Q0);
        let r0 = v3(y, R0);
        let v0 = v3(y, V0);
        let w0 = v3(y, W0);
        let mut bodies = vec![BodyState {
            r_m: r0,
            v_m_s: v0,
            q: *q0u.as_ref(),
            w_rad_s: w0,
        }];
        let mut hinges = Vec::with_capacity(self.n);
        let mut energy = 0.0;
        for (k, g) in self.geom.iter().enumerate() {
            let alpha = y[HINGES + k];
            let ad = y[HINGES + self.n + k];
            let dq = Scenario::unfold_relative_attitude(alpha);
            let qk = q0u * dq;
            let vel_b0 = w0.cross(&g.rho) + g.xs * ad;
            bodies.push(BodyState {
                r_m: r0 + q0u * g.rho,
                v_m_s: v0 + q0u * vel_b0,
                q: *qk.as_ref(),
                w_rad_s: g.drot.inverse() * g.omega,
            });
            hinges.push(HingeState {
                alpha_rad: alpha,
                alpha_dot_rad_s: ad,
            });
            energy += 0.5 * self.ih * self.k_spring[k] * alpha * alpha;
        }
        Ok(Sample {
            t_s: t,
            bodies,
            hinges,
            fd_n: self.acc.fd,
            md_n_m: self.acc.md,
            e_spring_j: energy,
        })
    }
}

impl Deploy for Unfold {
    fn initial_state(&self, s: &Scenario) -> Vec<f64> {
        let mut y = vec![0.0; self.dim()];
        let sat = &s.satellite;
        set_v3(&mut y, R0, &sat.position_m);
        set_quat(&mut y, Q0, sat.attitude().as_ref());
        set_v3(&mut y, V0, &sat.velocity_m_s);
        set_v3(&mut y, W0, &sat.omega0_rad_s);
        for k in 0..self.n {
            y[HINGES + k] = self.alpha0;
        }
        y
    }

    /// Free hinge k: it becomes a degree of freedom (numbered in IPS order).
    fn release(&mut self, k: usize, _y: &mut [f64]) {
        self.released[k] = true;
        self.renumber();
    }
}
