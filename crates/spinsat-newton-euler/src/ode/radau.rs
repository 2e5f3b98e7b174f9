//! Radau IIA of order 5 (three stages), the implicit method for model E's stiff tie: the
//! algorithm of Hairer & Wanner's RADAU5 (Solving ODEs II, IV.8) — simplified Newton
//! iterations on the stage increments, transformed so that one real and one complex
//! linear system of the state's size are solved per iteration, the embedded error
//! estimate filtered through (γ/h − J)⁻¹, Gustafsson's predictive step control, and the
//! collocation polynomial as dense output.
//!
//! Written here, not taken from a crate, because it has to sit in the hybrid driver of
//! this module beside Dormand–Prince: the driver's hard stops at releases, its events
//! located on the step's interpolant and the step redone to end on them, the output grid
//! served from the interpolant, the quaternion projection after every accepted step and
//! the budget are the same for both methods, and only the step itself differs. The ODE
//! crates with implicit methods (diffsol's ESDIRK and BDF, for instance) own their step
//! loop: each of a run's tie events would end their solve and start a new one, with its
//! own root tolerance and without the projection.
//!
//! The Jacobian is formed by forward differences (one derivative evaluation per state
//! component) and is kept while the Newton iterations converge fast; its accuracy
//! affects only how fast they converge, never the solution, which is the collocation
//! solution to the Newton tolerance.

// The stage loops index several parallel arrays at once, as in the tableau.
#![allow(clippy::needless_range_loop)]
// The transformation's constants with every digit RADAU5 publishes; each rounds to the
// same f64 as its shortest form.
#![allow(clippy::excessive_precision)]

use nalgebra::{Complex, DMatrix, DVector, Dyn, LU};

use super::tableau::Work;
use super::{HybridSystem, Stats};

// The Radau IIA nodes and the transformation T⁻¹A⁻¹T = diag(γ, [α −β; β α]) (Hairer's
// RADAU5; checked against the Butcher matrix in the tests below).
const SQ6: f64 = 2.449_489_742_783_178;
const C1: f64 = (4.0 - SQ6) / 10.0;
const C2: f64 = (4.0 + SQ6) / 10.0;
const C1M1: f64 = C1 - 1.0;
const C2M1: f64 = C2 - 1.0;
const C1MC2: f64 = C1 - C2;
const DD1: f64 = -(13.0 + 7.0 * SQ6) / 3.0;
const DD2: f64 = (-13.0 + 7.0 * SQ6) / 3.0;
const DD3: f64 = -1.0 / 3.0;
const GAMMA: f64 = 3.637_834_252_744_496;
const ALPHA: f64 = 2.681_082_873_627_752_3;
const BETA: f64 = 3.050_430_199_247_410_5;
const T11: f64 = 9.123_239_487_089_294_279e-2;
const T12: f64 = -0.141_255_295_020_954_208_43;
const T13: f64 = -3.002_919_410_514_742_449_2e-2;
const T21: f64 = 0.241_717_932_707_107_018_96;
const T22: f64 = 0.204_129_352_293_799_931_99;
const T23: f64 = 0.382_942_112_757_261_937_79;
const T31: f64 = 0.966_048_182_615_092_936_19;
const TI11: f64 = 4.325_579_890_063_155_351;
const TI12: f64 = 0.339_199_251_815_809_869_54;
const TI13: f64 = 0.541_770_539_935_874_871_19;
const TI21: f64 = -4.178_718_591_551_904_727_3;
const TI22: f64 = -0.327_682_820_761_062_387_08;
const TI23: f64 = 0.476_623_554_500_550_451_96;
const TI31: f64 = -0.502_872_634_945_786_875_95;
const TI32: f64 = 2.571_926_949_855_605_429_2;
const TI33: f64 = -0.596_039_204_828_224_924_97;

/// Most Newton iterations per step.
const NIT: usize = 7;
/// Below this convergence rate the Jacobian is kept for the next step.
/// Below this convergence rate the Jacobian is kept for the next step (RADAU5's default
/// is 0.001, for Jacobians that cost little; ours costs 27 evaluations or more).
const THET: f64 = 0.03;
/// The Newton iterations' convergence rate the next step aims at: in inertial or rotating
/// coordinates alike it grows with the step (the tie's direction turns within it), and a
/// step whose iterations do not converge is lost with its Jacobian.
const THETA_AIM: f64 = 0.3;
const SAFE: f64 = 0.9;
/// Step ratio bounds: the next step is between h/5 and 8h.
const FACL: f64 = 5.0;
const FACR: f64 = 0.125;
const UROUND: f64 = f64::EPSILON;

/// The state of the Radau IIA method between steps.
pub(super) struct Radau {
    /// Tolerances as the method uses them: rtol' = 0.1 rtol^(2/3), atol' = rtol'·atol/rtol
    /// (RADAU5's transformation, which brings the global error near the requested rtol
    /// for an embedded estimate of order 3).
    rtol: f64,
    atol: f64,
    /// Newton tolerance, relative to the error scale.
    fnewt: f64,
    jac: DMatrix<f64>,
    /// A Jacobian exists for the current mode.
    have_jac: bool,
    /// The Jacobian was formed at the current step's start.
    jac_fresh: bool,
    /// The next step must form a new Jacobian.
    want_jac: bool,
    e1: Option<LU<f64, Dyn, Dyn>>,
    e2: Option<LU<Complex<f64>, Dyn, Dyn>>,
    /// The step the factors are for.
    lu_h: f64,
    z: [Vec<f64>; 3],
    f: [Vec<f64>; 3],
    /// Collocation polynomial of the last accepted step, about its end (cont1..cont3;
    /// cont0 is the end state).
    cont: [Vec<f64>; 3],
    scal: Vec<f64>,
    /// The error estimate's scratch: the filtered estimate and its unfiltered part.
    ee: Vec<f64>,
    ee2: Vec<f64>,
    b1: DVector<f64>,
    b2: DVector<Complex<f64>>,
    theta: f64,
    faccon: f64,
    /// No step accepted since the (re)start: zero starting values, no predictive control.
    first: bool,
    /// The last trial was rejected.
    reject: bool,
    /// Last accepted step (for the starting values).
    hold: f64,
    /// Gustafsson's controller: last accepted step and its error.
    hacc: f64,
    erracc: f64,
    naccpt: usize,
    /// Component with the largest scaled error of the last trial.
    pub(super) worst: usize,
    /// The Newton iterations are for a redo (to end on an event), not a trial step.
    redoing: bool,
}

/// The outcome of one trial step.
pub(super) enum Trial {
    /// Accepted: end state in `w.y1`, polynomial in `w.cont`; the next step to try.
    Accepted { h_next: f64 },
    /// Rejected (error too large or Newton not converging): try again with `h`.
    Retry { h: f64 },
}

impl Radau {
    pub(super) fn new(n: usize, rtol: f64, atol: f64) -> Radau {
        let rtol_m = 0.1 * rtol.powf(2.0 / 3.0);
        let atol_m = rtol_m * atol / rtol;
        let v = || vec![0.0; n];
        Radau {
            rtol: rtol_m,
            atol: atol_m,
            // RADAU5's Newton tolerance. A tenth of it took P's drift over a deployment
            // case from 2.5e-12 to round-off, and made model E's minute of flight eight
            // times dearer: at rtol 1e-12 the iterations then aim at round-off.
            fnewt: (10.0 * UROUND / rtol_m).max(0.03f64.min(rtol_m.sqrt())),
            jac: DMatrix::zeros(n, n),
            have_jac: false,
            jac_fresh: false,
            want_jac: true,
            e1: None,
            e2: None,
            lu_h: 0.0,
            z: [v(), v(), v()],
            f: [v(), v(), v()],
            cont: [v(), v(), v()],
            scal: v(),
            ee: v(),
            ee2: v(),
            b1: DVector::zeros(n),
            b2: DVector::zeros(n),
            theta: 0.0,
            faccon: 1.0,
            first: true,
            reject: false,
            hold: 0.0,
            hacc: 0.0,
            erracc: 0.0,
            naccpt: 0,
            worst: 0,
            redoing: false,
        }
    }

    /// The system changed (an event or a stop): forget the Jacobian, the factors and the
    /// step history.
    pub(super) fn restart(&mut self) {
        self.have_jac = false;
        self.jac_fresh = false;
        self.want_jac = true;
        self.e1 = None;
        self.e2 = None;
        self.first = true;
        self.reject = false;
        self.faccon = 1.0;
        self.theta = 0.0;
        self.naccpt = 0;
    }

    /// J = ∂f/∂y at (t, y), f(t, y) = `w.k[0]`: from the system if it forms it
    /// ([`HybridSystem::jacobian`]), else by forward differences, a column at a time.
    fn jacobian<S: HybridSystem>(
        &mut self,
        sys: &mut S,
        w: &mut Work,
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) {
        if let Some(evals) = sys.jacobian(t, y, &w.k[0], &mut self.jac) {
            stats.evals += evals;
        } else {
            let n = y.len();
            w.ytmp.copy_from_slice(y);
            for j in 0..n {
                let d = fd_step(y[j]);
                w.ytmp[j] = y[j] + d;
                sys.deriv(t, &w.ytmp, &mut w.k[1]);
                w.ytmp[j] = y[j];
                for i in 0..n {
                    self.jac[(i, j)] = (w.k[1][i] - w.k[0][i]) / d;
                }
            }
            stats.evals += n;
        }
        stats.jacobians += 1;
        self.have_jac = true;
        self.jac_fresh = true;
        self.want_jac = false;
        self.e1 = None;
    }

    /// Factor γ/h − J and (α + iβ)/h − J for the step `h`.
    fn decompose(&mut self, h: f64, stats: &mut Stats) {
        let n = self.jac.nrows();
        let mut e1 = -&self.jac;
        let mut e2 =
            DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| Complex::new(-self.jac[(i, j)], 0.0));
        for i in 0..n {
            e1[(i, i)] += GAMMA / h;
            e2[(i, i)] += Complex::new(ALPHA / h, BETA / h);
        }
        self.e1 = Some(e1.lu());
        self.e2 = Some(e2.lu());
        self.lu_h = h;
        stats.factorizations += 1;
    }

    /// Solve (γ/h − J) x = b in place.
    fn solve_real(&mut self, b: &mut [f64]) {
        self.b1.as_mut_slice().copy_from_slice(b);
        let ok = self
            .e1
            .as_ref()
            .is_some_and(|lu| lu.solve_mut(&mut self.b1));
        if ok {
            b.copy_from_slice(self.b1.as_slice());
        } else {
            b.fill(f64::NAN);
        }
    }

    /// One trial step of length `h` from (t, y), f(t, y) = `w.k[0]`.
    pub(super) fn trial<S: HybridSystem>(
        &mut self,
        sys: &mut S,
        w: &mut Work,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Trial {
        let n = y.len();
        if !self.have_jac || self.want_jac {
            self.jacobian(sys, w, t, y, stats);
        }
        if self.e1.is_none() || self.lu_h != h {
            self.decompose(h, stats);
        }
        for i in 0..n {
            self.scal[i] = self.atol + self.rtol * y[i].abs();
        }
        self.starting_values(h, None);
        self.redoing = false;
        let newt = match self.newton(sys, w, t, y, h, stats) {
            Ok(newt) => newt,
            Err(fac) => return self.retry(h * fac),
        };
        let err = self.error(sys, w, t, y, stats);

        let fac = SAFE.min(SAFE * (1.0 + 2.0 * NIT as f64) / (newt + 2 * NIT) as f64);
        let mut quot = FACR.max(FACL.min(err.powf(0.25) / fac));
        let mut hnew = h / quot;
        if err >= 1.0 {
            self.reject = true;
            let h_next = if self.first { 0.1 * h } else { hnew };
            return self.retry(h_next);
        }
        // Accepted.
        if self.naccpt >= 1 {
            let facgus = (self.hacc / h) * (err * err / self.erracc).powf(0.25) / SAFE;
            quot = quot.max(FACR.max(FACL.min(facgus)));
            hnew = h / quot;
        }
        self.hacc = h;
        self.erracc = err.max(1e-2);
        self.naccpt += 1;
        self.first = false;
        self.hold = h;
        self.end_of_step(w, y);
        for k in 0..3 {
            self.cont[k].copy_from_slice(&w.cont[k + 1]);
        }
        if self.reject {
            hnew = hnew.min(h);
        }
        self.reject = false;
        self.want_jac = self.theta > THET;
        self.jac_fresh = false;
        if self.theta > 0.5 * THETA_AIM {
            // The rate grows about as the step squared.
            hnew = hnew.min(h * (THETA_AIM / self.theta).sqrt().max(0.5));
        }
        let qt = hnew / h;
        if self.theta <= THET && (1.0..=1.2).contains(&qt) {
            // Same step, same factors.
            hnew = h;
        }
        Trial::Accepted { h_next: hnew }
    }

    /// Redo the step from (t, y) with the shorter `h` (to end on an event), starting from
    /// the polynomial of the step just accepted (over [t, t + h_last]). The error is not tested (a
    /// shorter step than an accepted one). Returns false if Newton fails.
    pub(super) fn redo<S: HybridSystem>(
        &mut self,
        sys: &mut S,
        w: &mut Work,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> bool {
        // The step being shortened is the one just accepted.
        let h_last = self.hold;
        // From the accepted step's polynomial, then (when the iterations diverge from
        // there: seen after a tie's tightening inside the step) from zero, then from zero
        // with a Jacobian formed at (t, y).
        for attempt in 0..3 {
            match attempt {
                0 => self.starting_values(h, Some(h_last)),
                1 => {
                    for s in 0..3 {
                        self.z[s].fill(0.0);
                        self.f[s].fill(0.0);
                    }
                }
                _ => {
                    if !self.jac_fresh {
                        self.jacobian(sys, w, t, y, stats);
                    }
                    for s in 0..3 {
                        self.z[s].fill(0.0);
                        self.f[s].fill(0.0);
                    }
                }
            }
            if self.e1.is_none() || self.lu_h != h {
                self.decompose(h, stats);
            }
            self.redoing = true;
            if self.newton(sys, w, t, y, h, stats).is_ok() {
                self.end_of_step(w, y);
                return true;
            }
        }
        false
    }

    /// The converged step's end state (`w.y1`) and collocation polynomial about its end
    /// (`w.cont[0..4]`, RADAU5's continuous output) from the stage increments.
    fn end_of_step(&self, w: &mut Work, y: &[f64]) {
        for i in 0..y.len() {
            let (z1, z2, z3) = (self.z[0][i], self.z[1][i], self.z[2][i]);
            w.y1[i] = y[i] + z3;
            let c1 = (z2 - z3) / C2M1;
            let ak = (z1 - z2) / C1MC2;
            let acont3 = (ak - z1 / C1) / C2;
            let c2 = (ak - c1) / C1M1;
            w.cont[0][i] = w.y1[i];
            w.cont[1][i] = c1;
            w.cont[2][i] = c2;
            w.cont[3][i] = c2 - acont3;
        }
    }

    fn retry(&mut self, h: f64) -> Trial {
        self.reject = true;
        if !self.jac_fresh {
            self.want_jac = true;
        }
        Trial::Retry { h }
    }

    /// Starting values of the stage increments Z and their transform F = T⁻¹Z: zero after
    /// a restart, else the last accepted step's polynomial extrapolated. With `redo =
    /// Some(h_last)`, the polynomial is the one in `w.cont`… held in `self.cont` too, over
    /// the step of length h_last that is being shortened (so about its end, t + h_last).
    fn starting_values(&mut self, h: f64, redo: Option<f64>) {
        let n = self.scal.len();
        let (about_end, hold) = match redo {
            Some(h_last) => (true, h_last),
            None => (false, self.hold),
        };
        if self.first && !about_end {
            for s in 0..3 {
                self.z[s].fill(0.0);
                self.f[s].fill(0.0);
            }
            return;
        }
        // Collocation polynomial u(s) − u(0) about a step end: s = (τ − t_end)/hold.
        // For the next step the stage τ = t_end + c h: s = c h / hold. For a redo of the
        // step [t, t + h_last] the stage τ = t + c h: s = (c h − h_last)/h_last, and the
        // increment is from y(t) = u(−1).
        for i in 0..n {
            let (a1, a2, a3) = (self.cont[0][i], self.cont[1][i], self.cont[2][i]);
            let p = |s: f64| s * (a1 + (s - C2M1) * (a2 + (s - C1M1) * a3));
            let base = if about_end { p(-1.0) } else { 0.0 };
            let mut zs = [0.0; 3];
            for (k, c) in [C1, C2, 1.0].into_iter().enumerate() {
                let s = if about_end {
                    (c * h - hold) / hold
                } else {
                    c * h / hold
                };
                zs[k] = p(s) - base;
            }
            self.z[0][i] = zs[0];
            self.z[1][i] = zs[1];
            self.z[2][i] = zs[2];
            self.f[0][i] = TI11 * zs[0] + TI12 * zs[1] + TI13 * zs[2];
            self.f[1][i] = TI21 * zs[0] + TI22 * zs[1] + TI23 * zs[2];
            self.f[2][i] = TI31 * zs[0] + TI32 * zs[1] + TI33 * zs[2];
        }
    }

    /// Simplified Newton iterations for the stage increments. Ok(iterations) when they
    /// converged; Err(factor) to shorten the step by when they do not.
    fn newton<S: HybridSystem>(
        &mut self,
        sys: &mut S,
        w: &mut Work,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<usize, f64> {
        let n = y.len();
        // A trial step gives up early on slow iterations (a shorter step converges
        // faster); a redo has its step fixed by the event, and may iterate longer.
        let patient = self.redoing;
        let nit = if patient { 4 * NIT } else { NIT };
        let (fac1, alphn, betan) = (GAMMA / h, ALPHA / h, BETA / h);
        self.faccon = self.faccon.max(UROUND).powf(0.8);
        self.theta = THET;
        let (mut dynold, mut thqold) = (0.0f64, 0.0f64);
        let mut newt = 0;
        loop {
            if newt >= nit {
                return Err(0.5);
            }
            for (s, c) in [C1, C2, 1.0].into_iter().enumerate() {
                for i in 0..n {
                    w.ytmp[i] = y[i] + self.z[s][i];
                }
                sys.deriv(t + c * h, &w.ytmp, &mut w.k[1 + s]);
            }
            stats.evals += 3;
            let mut dyno = 0.0;
            for i in 0..n {
                let (a1, a2, a3) = (w.k[1][i], w.k[2][i], w.k[3][i]);
                let r1 = TI11 * a1 + TI12 * a2 + TI13 * a3 - fac1 * self.f[0][i];
                let r2 =
                    TI21 * a1 + TI22 * a2 + TI23 * a3 - alphn * self.f[1][i] + betan * self.f[2][i];
                let r3 =
                    TI31 * a1 + TI32 * a2 + TI33 * a3 - betan * self.f[1][i] - alphn * self.f[2][i];
                self.b1[i] = r1;
                self.b2[i] = Complex::new(r2, r3);
            }
            let ok1 = self
                .e1
                .as_ref()
                .is_some_and(|lu| lu.solve_mut(&mut self.b1));
            let ok2 = self
                .e2
                .as_ref()
                .is_some_and(|lu| lu.solve_mut(&mut self.b2));
            if !(ok1 && ok2) {
                return Err(0.5);
            }
            newt += 1;
            for i in 0..n {
                let (d1, d2, d3) = (self.b1[i], self.b2[i].re, self.b2[i].im);
                let sc = self.scal[i];
                dyno += (d1 / sc).powi(2) + (d2 / sc).powi(2) + (d3 / sc).powi(2);
            }
            let dyno = (dyno / (3 * n) as f64).sqrt();
            if !dyno.is_finite() {
                return Err(0.5);
            }
            if newt > 1 && newt < nit {
                let thq = dyno / dynold;
                self.theta = if newt == 2 {
                    thq
                } else {
                    (thq * thqold).sqrt()
                };
                thqold = thq;
                if self.theta < 0.99 {
                    self.faccon = self.theta / (1.0 - self.theta);
                    let dyth =
                        self.faccon * dyno * self.theta.powi((NIT - 1 - newt) as i32) / self.fnewt;
                    if dyth >= 1.0 && !patient {
                        let qnewt = dyth.clamp(1e-4, 20.0);
                        return Err(0.8 * qnewt.powf(-1.0 / (4.0 + (NIT - 1 - newt) as f64)));
                    }
                } else {
                    return Err(0.5);
                }
            }
            dynold = dyno.max(UROUND);
            for i in 0..n {
                let f1 = self.f[0][i] + self.b1[i];
                let f2 = self.f[1][i] + self.b2[i].re;
                let f3 = self.f[2][i] + self.b2[i].im;
                self.f[0][i] = f1;
                self.f[1][i] = f2;
                self.f[2][i] = f3;
                self.z[0][i] = T11 * f1 + T12 * f2 + T13 * f3;
                self.z[1][i] = T21 * f1 + T22 * f2 + T23 * f3;
                self.z[2][i] = T31 * f1 + f2;
            }
            if self.faccon * dyno <= self.fnewt {
                return Ok(newt);
            }
        }
    }

    /// The embedded error estimate, filtered by (γ/h − J)⁻¹ (and once more through f when
    /// it is large on a first or rejected step, as RADAU5 does): the scaled RMS.
    fn error<S: HybridSystem>(
        &mut self,
        sys: &mut S,
        w: &mut Work,
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> f64 {
        let n = y.len();
        let h = self.lu_h;
        let (hee1, hee2, hee3) = (DD1 / h, DD2 / h, DD3 / h);
        let mut cont = std::mem::take(&mut self.ee);
        let mut f2 = std::mem::take(&mut self.ee2);
        for i in 0..n {
            f2[i] = hee1 * self.z[0][i] + hee2 * self.z[1][i] + hee3 * self.z[2][i];
            cont[i] = f2[i] + w.k[0][i];
        }
        self.solve_real(&mut cont);
        let mut err = self.scaled_rms(&cont);
        if err >= 1.0 && (self.first || self.reject) {
            for i in 0..n {
                w.ytmp[i] = y[i] + cont[i];
            }
            sys.deriv(t, &w.ytmp, &mut w.k[1]);
            stats.evals += 1;
            for i in 0..n {
                cont[i] = w.k[1][i] + f2[i];
            }
            self.solve_real(&mut cont);
            err = self.scaled_rms(&cont);
        }
        self.ee = cont;
        self.ee2 = f2;
        err.max(1e-10)
    }

    fn scaled_rms(&mut self, e: &[f64]) -> f64 {
        let mut sum = 0.0;
        let mut worst = (0.0, 0);
        for (i, v) in e.iter().enumerate() {
            let r = (v / self.scal[i]).powi(2);
            sum += r;
            if r.is_nan() || r > worst.0 {
                worst = (r, i);
            }
        }
        self.worst = worst.1;
        let err = (sum / e.len() as f64).sqrt();
        if err.is_nan() { f64::INFINITY } else { err }
    }
}

/// The forward-difference step for a component of value `v` (RADAU5's).
pub(crate) fn fd_step(v: f64) -> f64 {
    (UROUND * 1e-5f64.max(v.abs())).sqrt()
}

/// The collocation polynomial of the last step over [t0, t0 + h] at `t` (degree 3,
/// through y0 and the three stages).
pub(super) fn interpolate(w: &Work, t0: f64, h: f64, t: f64, out: &mut [f64]) {
    let s = ((t - t0) / h).clamp(0.0, 1.0) - 1.0;
    let c = &w.cont;
    for i in 0..out.len() {
        out[i] = c[0][i] + s * (c[1][i] + (s - C2M1) * (c[2][i] + (s - C1M1) * c[3][i]));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SimError;
    use crate::ode::{Integration, Method, Output};
    use nalgebra::Matrix3;

    /// Prothero–Robinson, y' = λ(y − cos t) − sin t with λ = −1e6 (y = cos t from y(0) = 1):
    /// stiff, with an event where y falls through 1/2, at t = π/3.
    struct Stiff {
        event_s: Vec<f64>,
        y_at_event: f64,
    }
    impl HybridSystem for Stiff {
        fn dim(&self) -> usize {
            1
        }
        fn deriv(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = -1e6 * (y[0] - t.cos()) - t.sin();
        }
        fn n_switches(&self) -> usize {
            1
        }
        fn switches(&mut self, _t: f64, y: &[f64], g: &mut [f64]) {
            g[0] = if self.event_s.is_empty() {
                y[0] - 0.5
            } else {
                1.0
            };
        }
        fn apply_event(&mut self, t: f64, y: &mut [f64], _i: usize) {
            self.event_s.push(t);
            self.y_at_event = y[0];
        }
        fn check(&self, _t: f64, _y: &[f64]) -> Result<(), SimError> {
            Ok(())
        }
    }
    struct At2(Option<f64>);
    impl Output<Stiff> for At2 {
        fn next_time(&self) -> Option<f64> {
            self.0.is_none().then_some(2.0)
        }
        fn record(&mut self, _: &mut Stiff, _t: f64, y: &[f64]) -> Result<(), SimError> {
            self.0 = Some(y[0]);
            Ok(())
        }
    }

    /// On a stiff problem (λ = −1e6, so Dormand–Prince would need h ≤ 3.3e-6 s: 6e5 steps
    /// over the 2 s) Radau IIA takes a few dozen steps and reaches cos 2, and the event is
    /// where its solution crosses 1/2 to 1e-12 (≈ 1e-12 s: the slope is sin π/3) — the
    /// crossing found on the step's order-3 polynomial alone was 1.9e-4 s off. The solution
    /// itself is good to ~1e-9 here: Radau IIA's stage order 3 limits it on this problem
    /// (order reduction, Hairer & Wanner IV.15), which no error estimate sees.
    #[test]
    fn stiff_problem_in_few_steps_with_its_event_located() {
        let run = Integration {
            method: Method::Radau5 {
                rtol: 1e-10,
                atol: 1e-11,
                max_step_s: 1.0,
            },
            t0_s: 0.0,
            t_end_s: 2.0,
            stops_s: &[],
            budget: Default::default(),
        };
        let mut sys = Stiff {
            event_s: vec![],
            y_at_event: f64::NAN,
        };
        let mut y = [1.0];
        let mut out = At2(None);
        let st = run
            .run(&mut sys, &mut y, &mut |_, _, _| {}, &mut out)
            .unwrap();
        let end = out.0.unwrap();
        assert!(
            (end - 2f64.cos()).abs() < 1e-8,
            "{end} against {}",
            2f64.cos()
        );
        assert_eq!(sys.event_s.len(), 1);
        assert!(
            (sys.y_at_event - 0.5).abs() < 1e-12,
            "y = {} there",
            sys.y_at_event
        );
        let err = (sys.event_s[0] - std::f64::consts::FRAC_PI_3).abs();
        assert!(err < 1e-8, "event {:e} s off", err);
        assert!(st.steps < 200, "{st:?}");
        assert!(st.jacobians >= 1 && st.factorizations >= 1, "{st:?}");
    }

    /// The constants transform the Radau IIA Butcher matrix as the method assumes:
    /// T·T⁻¹ = I and T⁻¹A⁻¹T = diag(γ, [α −β; β α]), with the nodes' A from Hairer &
    /// Wanner (Table IV.5.6).
    #[test]
    fn transformation_diagonalises_the_butcher_matrix() {
        let s6 = 6f64.sqrt();
        let a = Matrix3::new(
            (88.0 - 7.0 * s6) / 360.0,
            (296.0 - 169.0 * s6) / 1800.0,
            (-2.0 + 3.0 * s6) / 225.0,
            (296.0 + 169.0 * s6) / 1800.0,
            (88.0 + 7.0 * s6) / 360.0,
            (-2.0 - 3.0 * s6) / 225.0,
            (16.0 - s6) / 36.0,
            (16.0 + s6) / 36.0,
            1.0 / 9.0,
        );
        // Row sums are the nodes.
        for (r, c) in [C1, C2, 1.0].into_iter().enumerate() {
            assert!((a.row(r).sum() - c).abs() < 1e-15);
        }
        let t = Matrix3::new(T11, T12, T13, T21, T22, T23, T31, 1.0, 0.0);
        let ti = Matrix3::new(TI11, TI12, TI13, TI21, TI22, TI23, TI31, TI32, TI33);
        assert!((t * ti - Matrix3::identity()).abs().max() < 1e-14);
        let d = ti * a.try_inverse().unwrap() * t;
        let want = Matrix3::new(GAMMA, 0.0, 0.0, 0.0, ALPHA, -BETA, 0.0, BETA, ALPHA);
        assert!((d - want).abs().max() < 1e-12, "{d}");
    }
}
