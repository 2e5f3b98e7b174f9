//! The driver: steps from stop to stop, locates events on the step's interpolant, redoes
//! the step to end on them, and serves the output instants.

use super::radau::{Radau, Trial};
use super::tableau::{
    Interp, Work, dopri_dense, dopri_step, hermite_dense, initial_step, interpolate, rk4_step,
};
use super::{HybridSystem, MAX_EVENTS, Method, Output, Stats};
use crate::{Budget, SimError};

/// One integration: the method, the span and the scheduled hard stops.
///
/// ```
/// use spinsat_newton_euler::ode::{HybridSystem, Integration, Method, Output};
/// use spinsat_newton_euler::SimError;
///
/// // ẏ = −y from y(0) = 1, sampled at t = 1.
/// struct Decay;
/// impl HybridSystem for Decay {
///     fn dim(&self) -> usize { 1 }
///     fn deriv(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) { dy[0] = -y[0]; }
///     fn check(&self, _t: f64, _y: &[f64]) -> Result<(), SimError> { Ok(()) }
/// }
/// struct At1(Option<f64>);
/// impl Output<Decay> for At1 {
///     fn next_time(&self) -> Option<f64> { self.0.is_none().then_some(1.0) }
///     fn record(&mut self, _: &mut Decay, _t: f64, y: &[f64]) -> Result<(), SimError> {
///         self.0 = Some(y[0]);
///         Ok(())
///     }
/// }
/// let run = Integration {
///     method: Method::Rk4 { step_s: 0.01 },
///     t0_s: 0.0,
///     t_end_s: 1.0,
///     stops_s: &[],
///     budget: Default::default(),
/// };
/// let mut y = [1.0];
/// let mut out = At1(None);
/// run.run(&mut Decay, &mut y, &mut |_, _, _| {}, &mut out)?;
/// assert!((out.0.unwrap() - (-1.0f64).exp()).abs() < 1e-9);
/// # Ok::<(), SimError>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Integration<'a> {
    /// Which method integrates.
    pub method: Method,
    /// Start time, s.
    pub t0_s: f64,
    /// End time, s.
    pub t_end_s: f64,
    /// Scheduled hard stops (sorted): no step straddles one, and `at_stop` is called there.
    pub stops_s: &'a [f64],
    /// What the integration may spend.
    pub budget: Budget,
}

impl Integration<'_> {
    /// Integrate `sys` from `t0_s` to `t_end_s` starting at `y`, stopping exactly at each
    /// of `stops_s` (the callback `at_stop` may change the system there) and serving `out`.
    /// `y` holds the final state on return.
    pub fn run<S: HybridSystem, O: Output<S>>(
        &self,
        sys: &mut S,
        y: &mut [f64],
        at_stop: &mut dyn FnMut(&mut S, f64, &mut [f64]),
        out: &mut O,
    ) -> Result<Stats, SimError> {
        let (t0, t_end) = (self.t0_s, self.t_end_s);
        if let Method::Rk4 { step_s } = self.method {
            let needed = ((t_end - t0) / step_s).ceil();
            if needed > self.budget.max_steps as f64 {
                return Err(SimError::Budget {
                    t_s: t0,
                    end_s: t_end,
                    what: format!(
                        "RK4 at {step_s:e} s needs {needed:.3e} steps, more than the budget of {} (max_steps)",
                        self.budget.max_steps
                    ),
                    body: "every body".into(),
                });
            }
        }
        let mut d = Driver::new(sys, out, self.method, t0);
        d.budget = self.budget;
        d.end_s = t_end;

        // Scheduled stops strictly inside (t0, t_end], then t_end.
        let mut targets: Vec<f64> = self
            .stops_s
            .iter()
            .copied()
            .filter(|&s| s > t0 && s < t_end)
            .collect();
        targets.push(t_end);

        // Stops at t0 itself are applied before anything else.
        for &s in self.stops_s.iter().filter(|&&s| s <= t0) {
            at_stop(d.sys, s, y);
            d.out.on_event(s);
        }
        d.stats.max_quaternion_drift = d.sys.project(y);
        d.emit(y, Interp::Hermite, d.t, 0.0, true)?;

        for &target in &targets {
            d.restart(y);
            while d.t < target {
                if d.step_towards(y, target)? {
                    break;
                }
            }
            if target < t_end {
                at_stop(d.sys, target, y);
                d.out.on_event(target);
            }
            d.emit(y, Interp::Hermite, d.t, 0.0, true)?;
        }
        Ok(d.stats)
    }
}

/// The state of one integration between steps.
struct Driver<'a, S, O> {
    sys: &'a mut S,
    out: &'a mut O,
    method: Method,
    /// Stages, interpolant and switching-function scratch.
    w: Work,
    /// The implicit method's Jacobian, factors and step history (Radau IIA only).
    radau: Option<Box<Radau>>,
    /// Radau IIA mode: the steps are Dormand–Prince's until this time, the system's
    /// settling time after the last event or stop ([`HybridSystem::settling_s`]).
    explicit_until: f64,
    stats: Stats,
    /// Current time, s.
    t: f64,
    /// f at the end of the last step (FSAL for Dormand–Prince).
    f1: Vec<f64>,
    /// Interpolated state (outputs, root finding).
    yint: Vec<f64>,
    /// Switching functions on the interpolant.
    groot: Vec<f64>,
    /// The adaptive method's next step, s.
    h_adapt: f64,
    /// Events located with (almost) no time between them: a mode that is inconsistent on
    /// both sides of a switch (chattering, Zeno). Bounded, so a bad model fails instead of
    /// looping.
    zero_length_events: usize,
    budget: Budget,
    end_s: f64,
    started: std::time::Instant,
}

impl<'a, S: HybridSystem, O: Output<S>> Driver<'a, S, O> {
    fn new(sys: &'a mut S, out: &'a mut O, method: Method, t0: f64) -> Self {
        let n = sys.dim();
        let m = sys.n_switches();
        Driver {
            sys,
            out,
            method,
            w: Work::new(n, m),
            radau: match method {
                Method::Radau5 { rtol, atol, .. } => Some(Box::new(Radau::new(n, rtol, atol))),
                _ => None,
            },
            explicit_until: f64::NEG_INFINITY,
            stats: Stats::default(),
            t: t0,
            f1: vec![0.0; n],
            yint: vec![0.0; n],
            groot: vec![0.0; m],
            h_adapt: 0.0,
            zero_length_events: 0,
            budget: Budget::default(),
            end_s: f64::INFINITY,
            started: std::time::Instant::now(),
        }
    }

    /// Start (or restart after a stop or an event) from (t, y): f there, and the adaptive
    /// method's starting step.
    fn restart(&mut self, y: &[f64]) {
        self.sys.deriv(self.t, y, &mut self.w.k[0]);
        self.stats.evals += 1;
        if let Some(r) = self.radau.as_mut() {
            r.restart();
            self.explicit_until = self.t + self.sys.settling_s();
        }
        if let Method::Dopri5 { rtol, atol, .. } | Method::Radau5 { rtol, atol, .. } = self.method {
            self.h_adapt = initial_step(
                self.sys,
                &mut self.w,
                self.t,
                y,
                rtol,
                atol,
                &mut self.stats,
            );
        }
    }

    /// One accepted step from t towards `target` (ended early at an event); serves the
    /// outputs inside it. Returns whether `target` is reached.
    fn step_towards(&mut self, y: &mut [f64], target: f64) -> Result<bool, SimError> {
        let t = self.t;
        let (h, kind) = self.attempt(y, target - t)?;
        let (t_new, event) = self.locate_event(y, kind, h)?;

        // --- accept ---------------------------------------------------------------
        let h_taken = t_new - t;
        y.copy_from_slice(&self.w.y1);
        let drift = self.sys.project(y);
        self.stats.max_quaternion_drift = self.stats.max_quaternion_drift.max(drift);
        self.t = if (target - t_new).abs() <= 1e-12 * target.abs().max(1.0) {
            target
        } else {
            t_new
        };
        self.stats.steps += 1;
        self.sys.check(self.t, y)?;
        if let Some(i) = event {
            // Events closer than a nanosecond, many in a row, or more than MAX_EVENTS in
            // all: no physical pulse of these models is that short, and the paper's cases
            // have 15 events.
            if h_taken <= 1e-9 {
                self.zero_length_events += 1;
            } else {
                self.zero_length_events = 0;
            }
            if self.zero_length_events > 16 || self.stats.events >= MAX_EVENTS {
                return Err(SimError::Chattering {
                    t_s: self.t,
                    switch: i,
                });
            }
            self.sys.apply_event(self.t, y, i);
            self.stats.events += 1;
            self.out.on_event(self.t);
        }
        if self.t >= target {
            return Ok(true);
        }
        if event.is_some() {
            self.restart(y);
        } else {
            // FSAL: f at the new point is already known.
            // (The projection moved y by O(1e-16); f at the unprojected point stands.)
            self.w.k[0].copy_from_slice(&self.f1);
        }
        self.emit(y, kind, self.t, 0.0, true)?;
        Ok(false)
    }

    /// Try steps from (t, y) until one is accepted; its end state is in `w.y1`, its
    /// interpolant in `w.cont`. Returns the step and the interpolant's kind.
    fn attempt(&mut self, y: &[f64], remaining: f64) -> Result<(f64, Interp), SimError> {
        self.spend()?;
        let (t, w) = (self.t, &mut self.w);
        match self.method {
            Method::Rk4 { step_s } => {
                let mut h = step_s.min(remaining);
                if remaining - h < 1e-9 * step_s {
                    h = remaining;
                }
                rk4_step(self.sys, w, t, y, h);
                self.sys.deriv(t + h, &w.y1, &mut self.f1);
                self.stats.evals += 4;
                hermite_dense(w, y, h, &self.f1);
                Ok((h, Interp::Hermite))
            }
            Method::Dopri5 {
                rtol,
                atol,
                max_step_s,
            } => self.attempt_dopri(y, remaining, rtol, atol, max_step_s),
            Method::Radau5 {
                rtol,
                atol,
                max_step_s,
            } if self.t < self.explicit_until => {
                self.attempt_dopri(y, remaining, rtol, atol, max_step_s)
            }
            Method::Radau5 { max_step_s, .. } => {
                let mut h = self.h_adapt.min(max_step_s).min(remaining);
                if remaining - h < 1e-9 * h {
                    h = remaining;
                }
                let h_min = self.budget.min_step_rel * t.abs().max(1.0);
                let radau = self.radau.as_mut().expect("Radau state for Radau5");
                loop {
                    if !(h >= h_min || h == remaining) {
                        self.sys.check(t, y)?;
                        return Err(SimError::StepTooSmall {
                            t_s: t,
                            h_s: h,
                            min_s: h_min,
                            body: self.sys.component_body(radau.worst),
                        });
                    }
                    match radau.trial(self.sys, w, t, y, h, &mut self.stats) {
                        Trial::Accepted { h_next } => {
                            self.h_adapt = h_next;
                            break;
                        }
                        Trial::Retry { h: h_retry } => {
                            h = h_retry.min(remaining);
                            self.stats.rejected += 1;
                            if (self.stats.steps + self.stats.rejected) as u64
                                >= self.budget.max_steps
                            {
                                return Err(self.over_budget("max_steps"));
                            }
                        }
                    }
                }
                self.sys.deriv(t + h, &w.y1, &mut self.f1);
                self.stats.evals += 1;
                Ok((h, Interp::Radau))
            }
        }
    }

    /// One accepted Dormand–Prince step from (t, y) (see [`Driver::attempt`]).
    fn attempt_dopri(
        &mut self,
        y: &[f64],
        remaining: f64,
        rtol: f64,
        atol: f64,
        max_step_s: f64,
    ) -> Result<(f64, Interp), SimError> {
        let (t, w) = (self.t, &mut self.w);
        let mut h = self.h_adapt.min(max_step_s).min(remaining);
        if remaining - h < 1e-9 * h {
            h = remaining;
        }
        let h_min = self.budget.min_step_rel * t.abs().max(1.0);
        if !(h >= h_min || h == remaining) {
            // The step the method asks for has collapsed (an infinite or absurdly
            // large derivative): no progress is possible.
            return Err(SimError::StepTooSmall {
                t_s: t,
                h_s: h,
                min_s: h_min,
                body: self.sys.component_body(w.worst),
            });
        }
        loop {
            let err = dopri_step(self.sys, w, t, y, h, rtol, atol);
            self.stats.evals += 6;
            let fac = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            if err <= 1.0 {
                self.h_adapt = h * fac;
                break;
            }
            if !err.is_finite() {
                h *= 0.1;
            } else {
                h *= fac.min(1.0);
            }
            self.stats.rejected += 1;
            if h < h_min {
                self.sys.check(t, &w.y1)?;
                return Err(SimError::StepTooSmall {
                    t_s: t,
                    h_s: h,
                    min_s: h_min,
                    body: self.sys.component_body(w.worst),
                });
            }
            if (self.stats.steps + self.stats.rejected) as u64 >= self.budget.max_steps {
                return Err(self.over_budget("max_steps"));
            }
        }
        dopri_dense(w, y, h);
        self.f1.copy_from_slice(&w.k[6]);
        Ok((h, Interp::Dopri))
    }

    /// Count a step against the budget: the step count, and every 1024 steps the clock.
    fn spend(&self) -> Result<(), SimError> {
        let steps = (self.stats.steps + self.stats.rejected) as u64;
        if steps >= self.budget.max_steps {
            return Err(self.over_budget("max_steps"));
        }
        if steps.is_multiple_of(1024)
            && let Some(limit) = self.budget.timeout
            && self.started.elapsed() > limit
        {
            return Err(self.over_budget("timeout"));
        }
        Ok(())
    }

    fn over_budget(&self, which: &str) -> SimError {
        SimError::Budget {
            t_s: self.t,
            end_s: self.end_s,
            what: format!(
                "the integration spent its budget ({which}): {} steps ({} rejected) in {:.1} s, the last of {:.3e} s",
                self.stats.steps + self.stats.rejected,
                self.stats.rejected,
                self.started.elapsed().as_secs_f64(),
                self.h_adapt
            ),
            body: self.sys.component_body(self.w.worst),
        }
    }

    /// After an accepted step of length `h` from (t, y): if a switching function turned
    /// negative, find the earliest crossing on the interpolant and redo the step to end
    /// there. Serves the outputs inside the (possibly shortened) step. Returns the step's
    /// end and the event, if any.
    fn locate_event(
        &mut self,
        y: &[f64],
        kind: Interp,
        h: f64,
    ) -> Result<(f64, Option<usize>), SimError> {
        let t = self.t;
        let t_new = t + h;
        let m = self.groot.len();
        if m == 0 {
            self.emit(y, kind, t_new, h, false)?;
            return Ok((t_new, None));
        }
        self.sys.switches(t_new, &self.w.y1, &mut self.w.g1);
        if !self.w.g1.iter().any(|&g| g < 0.0) {
            self.emit(y, kind, t_new, h, false)?;
            return Ok((t_new, None));
        }
        self.sys.switches(t, y, &mut self.w.g0);
        // Earliest root among the crossed functions, on the interpolant.
        let mut best = (f64::INFINITY, usize::MAX);
        for i in 0..m {
            if self.w.g1[i] >= 0.0 {
                continue;
            }
            let tr = self.locate_root(kind, h, i);
            if tr < best.0 {
                best = (tr, i);
            }
        }
        let (t_ev, i_ev) = (best.0.min(t_new), best.1);
        if t_ev < t_new {
            // Redo the step so that it ends exactly at the event.
            let mut t_ev = t_ev;
            match (self.method, kind) {
                (Method::Rk4 { .. }, _) => {
                    let h_ev = t_ev - t;
                    rk4_step(self.sys, &mut self.w, t, y, h_ev);
                    self.sys.deriv(t_ev, &self.w.y1, &mut self.f1);
                    self.stats.evals += 4;
                    hermite_dense(&mut self.w, y, h_ev, &self.f1);
                }
                (
                    Method::Dopri5 { rtol, atol, .. } | Method::Radau5 { rtol, atol, .. },
                    Interp::Dopri,
                ) => {
                    let h_ev = t_ev - t;
                    let _ = dopri_step(self.sys, &mut self.w, t, y, h_ev, rtol, atol);
                    self.stats.evals += 6;
                    dopri_dense(&mut self.w, y, h_ev);
                }
                (_, _) => t_ev = self.radau_event(y, h, i_ev, t_ev)?,
            }
            let h_ev = t_ev - t;
            self.emit(y, kind, t_ev, h_ev, false)?;
            Ok((t_ev, Some(i_ev)))
        } else {
            self.emit(y, kind, t_new, h, false)?;
            Ok((t_new, Some(i_ev)))
        }
    }

    /// Radau IIA: the event of switching function `i` in the accepted step [t, t + h],
    /// located on the states of steps redone to end at each trial instant (regula falsi,
    /// Illinois), starting from `guess`, the root on the step's collocation polynomial.
    /// That polynomial is of order 3 only, and on a long implicit step its root can be
    /// 1e-4 s off; the step's end states are of order 5. Ends with the redone step ending
    /// at the returned instant, on the negative side, as the interpolant's root is.
    fn radau_event(&mut self, y: &[f64], h: f64, i: usize, guess: f64) -> Result<f64, SimError> {
        let t = self.t;
        let mut br = Bracket::new(t, self.w.g0[i], t + h, self.w.g1[i]);
        let (mut c, mut at) = (guess, f64::NAN);
        for _ in 0..40 {
            let gc = self.redo_to(y, c, i)?;
            at = c;
            br.update(c, gc);
            if br.b - br.a <= 1e-13 * br.b.abs().max(1.0) {
                break;
            }
            c = br.next();
        }
        if at != br.b {
            self.redo_to(y, br.b, i)?;
        }
        Ok(br.b)
    }

    /// Redo the Radau step from (t, y) to end at `tau`; switching function `i` there.
    fn redo_to(&mut self, y: &[f64], tau: f64, i: usize) -> Result<f64, SimError> {
        let t = self.t;
        let radau = self.radau.as_mut().expect("Radau state for Radau5");
        if !radau.redo(self.sys, &mut self.w, t, y, tau - t, &mut self.stats) {
            return Err(SimError::EventStep {
                t_s: t,
                h_s: tau - t,
                body: self.sys.component_body(radau.worst),
            });
        }
        self.sys.switches(tau, &self.w.y1, &mut self.groot);
        Ok(self.groot[i])
    }

    /// Serve every output instant ≤ t1: those strictly inside the last step (from t over
    /// `h`) from its interpolant, those at t1 (within round-off) from the current state
    /// `y_end` (after any event at t1) when `at_end` is set.
    fn emit(
        &mut self,
        y_end: &[f64],
        kind: Interp,
        t1: f64,
        h: f64,
        at_end: bool,
    ) -> Result<(), SimError> {
        let t0 = self.t;
        let eps = 1e-12 * t1.abs().max(1.0);
        while let Some(tn) = self.out.next_time() {
            if tn < t1 - eps && h > 0.0 {
                interpolate(&self.w, kind, t0, h, tn, &mut self.yint);
                self.out.record(self.sys, tn, &self.yint)?;
            } else if at_end && tn <= t1 + eps {
                self.out.record(self.sys, tn, y_end)?;
            } else {
                break;
            }
        }
        Ok(())
    }

    /// Illinois regula falsi for the first zero of switching function `i` on the step's
    /// interpolant over [t, t + h]; returns the event time.
    fn locate_root(&mut self, kind: Interp, h: f64, i: usize) -> f64 {
        let t0 = self.t;
        let (w, yint, g, sys) = (&self.w, &mut self.yint, &mut self.groot, &mut *self.sys);
        let mut eval = |t: f64| {
            interpolate(w, kind, t0, h, t, yint);
            sys.switches(t, yint, g);
            g[i]
        };
        let mut br = Bracket::new(t0, w.g0[i], t0 + h, w.g1[i]);
        for _ in 0..200 {
            if (br.b - br.a) <= 1e-15 * br.b.abs().max(1.0) {
                break;
            }
            let c = br.next();
            br.update(c, eval(c));
        }
        br.b
    }
}

/// A sign change of a switching function bracketed in [a, b] (g(a) ≥ 0 > g(b)), narrowed
/// by the Illinois variant of regula falsi: the kept end's value is halved when the same
/// end is kept twice, so the bracket closes from both sides.
struct Bracket {
    a: f64,
    ga: f64,
    b: f64,
    gb: f64,
    /// Which end the last point replaced: −1 b, 1 a, 0 none yet.
    side: i8,
}

impl Bracket {
    fn new(a: f64, ga: f64, b: f64, gb: f64) -> Bracket {
        // A function sitting on zero at the start (the previous event) is searched from
        // just after it.
        let ga = if ga.max(0.0) == 0.0 {
            f64::MIN_POSITIVE
        } else {
            ga
        };
        Bracket {
            a,
            ga,
            b,
            gb,
            side: 0,
        }
    }

    /// The next point: the secant's root, or the midpoint if it falls outside.
    fn next(&self) -> f64 {
        let c = (self.a * self.gb - self.b * self.ga) / (self.gb - self.ga);
        if c.is_finite() && c > self.a && c < self.b {
            c
        } else {
            0.5 * (self.a + self.b)
        }
    }

    fn update(&mut self, c: f64, gc: f64) {
        if gc < 0.0 {
            self.b = c;
            self.gb = gc;
            if self.side == -1 {
                self.ga *= 0.5;
            }
            self.side = -1;
        } else {
            self.a = c;
            self.ga = gc;
            if self.side == 1 {
                self.gb *= 0.5;
            }
            self.side = 1;
        }
    }
}
