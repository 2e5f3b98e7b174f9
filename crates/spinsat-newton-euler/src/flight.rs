//! A whole flight (docs/physics.md §11) around model U or E: the model's state followed by
//! 13 numbers per cover. A cover rides with the satellite (its slots unused) until it
//! separates — an internal impulse sized by its declared relative speed — and is a free
//! rigid body after, which nothing acts on.

use nalgebra::{Matrix3, Matrix6, UnitQuaternion, Vector3, Vector6};
use spinsat_scenario::{BodyState, Sample, Scenario, cover_name};

use crate::SimError;
use crate::covers::Covers;
use crate::expand::Expand;
use crate::kin::{self, quat_rate, set_quat, set_v3, stack, v3};
use crate::ode::HybridSystem;
use crate::record::{Deploy, Sampler};
use crate::unfold::Unfold;

// The satellite's slots, the same in both models.
const R0: usize = 0;
const Q0: usize = 3;
const V0: usize = 7;
const W0: usize = 10;
const BODY: usize = 13;

/// A model that carries covers.
pub(crate) trait Carrier: Deploy {
    fn covers(&self) -> &Covers;
    fn covers_mut(&mut self) -> &mut Covers;
    /// The 6×6 mass matrix of the satellite with everything it carries rigidly, in
    /// (R0ᵀv0, ω0), at state y (every IPS is stowed while covers separate).
    fn rigid_mass(&mut self, y: &[f64]) -> Matrix6<f64>;
    /// The carried mass changed (a cover left).
    fn carried_changed(&mut self) {}
}

impl Carrier for Unfold {
    fn covers(&self) -> &Covers {
        &self.covers
    }
    fn covers_mut(&mut self) -> &mut Covers {
        &mut self.covers
    }
    fn rigid_mass(&mut self, y: &[f64]) -> Matrix6<f64> {
        self.rigid_mass_matrix(y)
    }
}

impl Carrier for Expand {
    fn covers(&self) -> &Covers {
        &self.covers
    }
    fn covers_mut(&mut self) -> &mut Covers {
        &mut self.covers
    }
    fn rigid_mass(&mut self, _y: &[f64]) -> Matrix6<f64> {
        self.rigid_mass_matrix()
    }
    fn carried_changed(&mut self) {
        self.refresh_locked_factor();
    }
}

/// One cover separation, as the model applied it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Separation {
    /// Which cover (0-based).
    pub cover: usize,
    /// Instant, s.
    pub t_s: f64,
    /// The impulse J = μ ΔV along e_k, N·s.
    pub impulse_n_s: f64,
    /// The effective mass μ, kg.
    pub effective_mass_kg: f64,
}

pub(crate) struct Flight<S> {
    pub inner: S,
    n_in: usize,
    /// Cover inertia (in its own frame, B0 at separation) and its inverse.
    j: Vec<(Matrix3<f64>, Matrix3<f64>)>,
    /// The covers' states of every recorded row, in order.
    pub rows: Vec<Vec<BodyState>>,
    pub separations: Vec<Separation>,
}

impl<S: Carrier> Flight<S> {
    pub fn new(mut inner: S, covers: Covers) -> Flight<S> {
        let n_in = inner.dim();
        let j = covers
            .parts
            .iter()
            .map(|p| (p.j, p.j.try_inverse().unwrap_or_else(Matrix3::zeros)))
            .collect();
        *inner.covers_mut() = covers;
        inner.carried_changed();
        Flight {
            inner,
            n_in,
            j,
            rows: Vec::new(),
            separations: Vec::new(),
        }
    }

    fn m(&self) -> usize {
        self.inner.covers().parts.len()
    }

    fn slot(&self, c: usize) -> usize {
        self.n_in + BODY * c
    }

    /// The state of cover c: rigid with B0 while attached, its own slots after.
    fn cover_state(&self, y: &[f64], c: usize) -> BodyState {
        let p = &self.inner.covers().parts[c];
        if p.attached {
            let q0 = kin::unit(y, Q0);
            let w0 = v3(y, W0);
            BodyState {
                r_m: v3(y, R0) + q0 * p.rho,
                v_m_s: v3(y, V0) + q0 * w0.cross(&p.rho),
                q: *q0.as_ref(),
                w_rad_s: w0,
            }
        } else {
            let b = self.slot(c);
            BodyState {
                r_m: v3(y, b),
                v_m_s: v3(y, b + 7),
                q: *UnitQuaternion::new_normalize(kin::quat(y, b + 3)).as_ref(),
                w_rad_s: v3(y, b + 10),
            }
        }
    }
}

impl<S: Carrier> HybridSystem for Flight<S> {
    fn dim(&self) -> usize {
        self.n_in + BODY * self.m()
    }

    fn deriv(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.n_in;
        self.inner.deriv(t, &y[..n], &mut dy[..n]);
        for c in 0..self.m() {
            let b = self.slot(c);
            if self.inner.covers().parts[c].attached {
                dy[b..b + BODY].fill(0.0);
                continue;
            }
            let w = v3(y, b + 10);
            let (j, j_inv) = &self.j[c];
            set_v3(dy, b, &v3(y, b + 7));
            set_quat(dy, b + 3, &quat_rate(&kin::quat(y, b + 3), &w));
            set_v3(dy, b + 7, &Vector3::zeros());
            set_v3(dy, b + 10, &(j_inv * -w.cross(&(j * w))));
        }
    }

    fn n_switches(&self) -> usize {
        self.inner.n_switches()
    }

    fn switches(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        self.inner.switches(t, &y[..self.n_in], g);
    }

    fn apply_event(&mut self, t: f64, y: &mut [f64], i: usize) {
        let n = self.n_in;
        self.inner.apply_event(t, &mut y[..n], i);
    }

    fn project(&self, y: &mut [f64]) -> f64 {
        let n = self.n_in;
        let mut drift = self.inner.project(&mut y[..n]);
        for c in 0..self.m() {
            if !self.inner.covers().parts[c].attached {
                drift = drift.max(kin::normalize_at(y, self.slot(c) + 3));
            }
        }
        drift
    }

    fn check(&self, t: f64, y: &[f64]) -> Result<(), SimError> {
        self.inner.check(t, &y[..self.n_in])?;
        for c in 0..self.m() {
            let b = self.slot(c);
            if y[b..b + BODY].iter().any(|x| !x.is_finite()) {
                return Err(SimError::NonFinite {
                    t_s: t,
                    body: cover_name(c),
                    what: "state".into(),
                });
            }
        }
        Ok(())
    }

    fn jacobian_bodies(&self) -> Vec<(usize, usize)> {
        let mut bodies = self.inner.jacobian_bodies();
        if !bodies.is_empty() {
            bodies.extend((0..self.m()).map(|c| (self.slot(c), BODY)));
        }
        bodies
    }

    fn settling_s(&self) -> f64 {
        self.inner.settling_s()
    }

    fn component_body(&self, i: usize) -> String {
        if i < self.n_in {
            self.inner.component_body(i)
        } else {
            cover_name((i - self.n_in) / BODY)
        }
    }
}

impl<S: Carrier> Sampler for Flight<S> {
    fn sample(&mut self, t: f64, y: &[f64]) -> Result<Sample, SimError> {
        let s = self.inner.sample(t, &y[..self.n_in])?;
        let row = (0..self.m()).map(|c| self.cover_state(y, c)).collect();
        self.rows.push(row);
        Ok(s)
    }
}

impl<S: Carrier> Deploy for Flight<S> {
    fn initial_state(&self, s: &Scenario) -> Vec<f64> {
        let mut y = self.inner.initial_state(s);
        y.resize(self.dim(), 0.0);
        y
    }

    fn link_response(&self, k: usize) -> Option<[f64; 6]> {
        self.inner.link_response(k)
    }

    fn release(&mut self, k: usize, y: &mut [f64]) {
        let n = self.n_in;
        self.inner.release(k, &mut y[..n]);
    }

    /// Cover c leaves with the impulse J = μ ΔV along e_k at its CoM (docs/physics.md §11):
    /// the rest (everything still carried) takes −J at the same point.
    fn separate(&mut self, c: usize, t: f64, y: &mut [f64]) {
        if !self.inner.covers().parts[c].attached {
            return;
        }
        let before = self.cover_state(y, c);
        let p = self.inner.covers().parts[c].clone();
        self.inner.covers_mut().parts[c].attached = false;
        self.inner.carried_changed();
        let m_rest = self.inner.rigid_mass(&y[..self.n_in]);
        let Some(chol) = m_rest.cholesky() else {
            return;
        };
        let g = stack(&p.n, &p.rho.cross(&p.n));
        let inv_mass = 1.0 / p.m + g.dot(&chol.solve(&g));
        let mu = 1.0 / inv_mass;
        let impulse = mu * p.dv;
        let du: Vector6<f64> = chol.solve(&(-g * impulse));
        let q0 = kin::unit(y, Q0);
        set_v3(
            y,
            V0,
            &(v3(y, V0) + q0 * du.fixed_rows::<3>(0).into_owned()),
        );
        set_v3(y, W0, &(v3(y, W0) + du.fixed_rows::<3>(3).into_owned()));
        let b = self.slot(c);
        set_v3(y, b, &before.r_m);
        set_quat(y, b + 3, &before.q);
        set_v3(y, b + 7, &(before.v_m_s + q0 * p.n * (impulse / p.m)));
        set_v3(y, b + 10, &before.w_rad_s);
        self.separations.push(Separation {
            cover: c,
            t_s: t,
            impulse_n_s: impulse,
            effective_mass_kg: mu,
        });
    }
}
