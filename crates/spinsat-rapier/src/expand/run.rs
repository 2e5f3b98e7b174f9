//! The stepping loop of model E at one step size: releases, the fine steps of the stop
//! pulses, event location and the pulse bookkeeping — and the states of the run at any
//! instant, without touching its step sequence.
//!
//! The step sequence of a run depends on its step size alone: the uniform grid n·h (n·h/r_p
//! inside a pulse), cut only at the hard stops — releases, the end of a pulse window, the
//! end of the case — and at the located stop events. Output rows do not cut steps. What a
//! run computes are its states at the step ends (the *knots*); between them a row is the
//! cubic through the four nearest knots of the same smooth *segment* — segments end at the
//! stop events, the releases and where the step size changes, so no interpolant straddles
//! a kink or mixes two step sizes. (Redoing the step from its start for part of its length
//! would not do: with the forces held over the step, a partial step of symplectic Euler
//! overshoots the curvature of the motion by τ²a/2, and on the taut tie, 1e8 N/m, that is a
//! tension error of order (ω_n τ)² times the tie's load.) At a knot a row is the knot itself.
//!
//! So a run can be sampled again after it has finished, at instants chosen from its
//! results (and another run's): it keeps checkpoints of its complete stepping state every
//! few steps, and a sample is a replay from a checkpoint before it (a replayed step is
//! bit-identical).

use std::collections::VecDeque;

use spinsat_scenario::BodyState;

use super::events::{Switch, illinois};
use super::law::{Connection, connection};
use super::sim::{ExpandSim, Saved};
use crate::ReferenceError;
use crate::model::ExpandModel;
use crate::run::{Pulse, RowFlags, StepLoads, StopEvent, check_states};
use crate::schedule::Clock;
use crate::unfold::loads_from_momentum;

/// More stop events than this in one run is chattering, not physics.
const MAX_STOP_EVENTS: usize = 100_000;

/// Checkpoints kept per run at most: past it every other one is dropped and the spacing
/// doubles.
const MAX_CHECKPOINTS: usize = 1 << 16;

/// Steps between checkpoints to start with (a replay walks at most about twice this).
const CHECKPOINT_SPACING: u64 = 16;

/// Knots of the interpolant of a row: a cubic (a quintic measured no better).
const STENCIL: usize = 4;

/// Knots kept behind the current step.
const KEEP_KNOTS: usize = 64;

/// The steps back from the pulse step to the base step after a stop pulse, ending on the
/// base grid: N steps of lengths h·(1 − λ(1 − ψ(i/N))), ψ(u) = ε^((1−u)²) with ε = 1/r_p —
/// growing geometrically from about the pulse step, then levelling off so that the last
/// steps join the base step without a kink; λ ≈ 1 makes them end on the grid.
///
/// Why: symplectic Euler's velocity runs half a step behind its position, so on a taut
/// tie that whirls with the satellite the stretch rate it sees is off by V·Ω·h/2 (V, Ω the
/// IPS's speed and whirl rate) and the stretch by −(c_stop/k_stop) times that — both first
/// order, and removed by the extrapolation as long as they follow the step smoothly.
/// Jumping from the pulse step back to the base step (or ending a ramp with a kink) makes
/// the taut tie ring with its stiff transient (ω_n·h ≈ 0.7 at the coarse step of the
/// default pair, far from the asymptotic regime); a ramp that is slow against the tie's
/// decay time and smooth at its end lets it follow. The ramp has the same profile in time
/// for both runs of a pair (step ∝ h), so the pair stays consistent.
#[derive(Clone, Debug, PartialEq)]
struct Ramp {
    end_s: f64,
    /// End of every step of the ramp, the last one `end_s`.
    ends_s: std::sync::Arc<[f64]>,
}

impl Ramp {
    /// The ramp from `start_s` to the first base-grid point at least `length_s` later;
    /// `None` when there is nothing to ramp.
    fn new(start_s: f64, clock: &Clock, fine: &Clock, length_s: f64) -> Option<Ramp> {
        let h = clock.dt_s;
        let eps = fine.dt_s / h;
        let end_s = ((start_s + length_s) / h).ceil() * h;
        let d = end_s - start_s;
        if eps > 0.5 || d < 3.0 * h {
            return None;
        }
        let psi = |u: f64| eps.powf((1.0 - u) * (1.0 - u));
        // Σ h_i = N h − λ h Σ(1 − ψ) = d; the smallest N with λ ≤ 1.
        let deficit = |n: usize| (0..n).map(|i| 1.0 - psi(i as f64 / n as f64)).sum::<f64>();
        let mut n = (d / h).ceil() as usize;
        while (n as f64) * h - h * deficit(n) < d {
            n += 1;
        }
        let lambda = (n as f64 * h - d) / (h * deficit(n));
        let mut t = start_s;
        let mut ends: Vec<f64> = (0..n)
            .map(|i| {
                t += h * (1.0 - lambda * (1.0 - psi(i as f64 / n as f64)));
                t
            })
            .collect();
        *ends.last_mut()? = end_s;
        Some(Ramp {
            end_s,
            ends_s: ends.into(),
        })
    }

    /// End of the ramp step that starts at `t_s`.
    fn next_end(&self, t_s: f64, tol_s: f64) -> f64 {
        let i = self.ends_s.partition_point(|&e| e <= t_s + tol_s);
        self.ends_s.get(i).copied().unwrap_or(self.end_s)
    }
}

/// What a run computed at one instant: the body states and the run's own regime there
/// (at an event instant: just after the event).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Point {
    pub t_s: f64,
    pub bodies: Vec<BodyState>,
    pub flags: RowFlags,
    /// The satellite's momentum change over the step that contains `t_s` (or starts at it).
    pub step: Option<StepLoads>,
}

/// Everything the step sequence depends on, at a step start (after the releases due there).
#[derive(Clone)]
struct Checkpoint {
    t_s: f64,
    ramp: Option<Ramp>,
    steps: u64,
    flags: RowFlags,
    pulse_until_s: Vec<f64>,
    open: Vec<bool>,
    saved: Saved,
}

/// One finished run of model E at one step size: its located events and pulses, and what
/// it needs to be sampled at any instant afterwards ([`ExpandRun::sample`]).
pub(crate) struct ExpandRun<'m> {
    model: &'m ExpandModel,
    pub dt_s: f64,
    pulse_refinement: usize,
    pub end_s: f64,
    /// Located stop events, in time order.
    pub events: Vec<StopEvent>,
    /// Stop pulses, in order of their tightenings.
    pub pulses: Vec<Pulse>,
    /// rapier steps of the run (event location included; replays not counted).
    pub steps: u64,
    checkpoints: Vec<Checkpoint>,
}

/// The state at a step end.
struct Knot {
    t_s: f64,
    bodies: Vec<BodyState>,
    /// The regime from here on (after an event or a release here).
    flags: RowFlags,
    /// Segment of the step that ends here (`u64::MAX`: not known, the first knot of a replay).
    seg_in: u64,
    /// Segment of the step that starts here.
    seg_out: u64,
    /// The step that ends here was cut short to end on a located stop event.
    cut: bool,
}

/// Checkpoints being taken while a run is made, and its progress.
struct Recorder<'p> {
    checkpoints: Vec<Checkpoint>,
    spacing: u64,
    last: Option<u64>,
    report_every: u64,
    next_report: u64,
    progress: &'p dyn Fn(f64),
}

struct Stepper<'m, 'p> {
    model: &'m ExpandModel,
    sim: ExpandSim<'m>,
    dt_s: f64,
    clock: Clock,
    fine_clock: Clock,
    pulse_window_s: f64,
    end_s: f64,
    t_s: f64,
    pulse_until_s: Vec<f64>,
    /// Open pulses: index into `pulses` per IPS.
    open_pulse: Vec<Option<usize>>,
    events: Vec<StopEvent>,
    pulses: Vec<Pulse>,
    steps: u64,
    knots: VecDeque<Knot>,
    /// The ramp back to the base step after the last pulse, while it lasts.
    ramp: Option<Ramp>,
    /// Segment of the next step.
    seg: u64,
    /// The last interpolated sample used the first knot of a replay, which may not be the
    /// first of its segment: the full run may have had other knots there.
    starved: bool,
    recorder: Option<Recorder<'p>>,
}

impl<'m, 'p> Stepper<'m, 'p> {
    fn new(model: &'m ExpandModel, dt_s: f64, pulse_refinement: usize, end_s: f64) -> Self {
        let clock = Clock::new(dt_s);
        let mut st = Stepper {
            model,
            sim: ExpandSim::new(model, dt_s),
            dt_s,
            clock,
            // Inside a stop pulse the step is dt/pulse_refinement, on the same grid.
            fine_clock: Clock {
                dt_s: dt_s / pulse_refinement as f64,
                tol_s: clock.tol_s / pulse_refinement as f64,
            },
            pulse_window_s: model.stop_pulse_window_s(),
            end_s,
            t_s: 0.0,
            pulse_until_s: vec![f64::NEG_INFINITY; model.n],
            open_pulse: vec![None; model.n],
            events: Vec::new(),
            pulses: Vec::new(),
            steps: 0,
            knots: VecDeque::new(),
            ramp: None,
            seg: 0,
            starved: false,
            recorder: None,
        };
        st.push_knot(u64::MAX, false);
        st
    }

    fn tol(&self) -> f64 {
        self.clock.tol_at(self.t_s)
    }

    fn push_knot(&mut self, seg_in: u64, cut: bool) {
        let bodies = self.sim.bodies();
        self.push_knot_with(bodies, seg_in, cut);
    }

    /// Keep the state at the current instant as a knot (the oldest one's storage reused).
    fn push_knot_with(&mut self, bodies: Vec<BodyState>, seg_in: u64, cut: bool) {
        let mut knot = if self.knots.len() >= KEEP_KNOTS {
            self.knots.pop_front().expect("knots")
        } else {
            Knot {
                t_s: 0.0,
                bodies: Vec::new(),
                flags: RowFlags::default(),
                seg_in: 0,
                seg_out: 0,
                cut: false,
            }
        };
        knot.t_s = self.t_s;
        knot.bodies = bodies;
        knot.flags.released.clone_from(&self.sim.flags.released);
        knot.flags.taut.clone_from(&self.sim.flags.taut);
        knot.seg_in = seg_in;
        knot.seg_out = self.seg;
        knot.cut = cut;
        self.knots.push_back(knot);
    }

    /// Release every IPS due now (zero relative velocity); the knot here then holds the
    /// state just after.
    fn prepare(&mut self) {
        let mut released = false;
        for k in 0..self.model.n {
            if !self.sim.flags.released[k] && self.model.release_s[k] <= self.t_s + self.tol() {
                self.sim.release(k);
                released = true;
            }
        }
        if released && let Some(knot) = self.knots.back_mut() {
            knot.bodies = self.sim.bodies();
            knot.flags = self.sim.flags.clone();
        }
    }

    fn releases_due(&self, t_s: f64) -> bool {
        let tol = self.clock.tol_at(t_s);
        (0..self.model.n)
            .any(|k| !self.sim.flags.released[k] && self.model.release_s[k] <= t_s + tol)
    }

    /// Whether the step from `t_s` is a pulse step.
    fn in_pulse(&self) -> bool {
        let tol = self.tol();
        (0..self.model.n).any(|k| self.sim.flags.taut[k] && self.t_s < self.pulse_until_s[k] - tol)
    }

    fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            t_s: self.t_s,
            ramp: self.ramp.clone(),
            steps: self.steps,
            flags: self.sim.flags.clone(),
            pulse_until_s: self.pulse_until_s.clone(),
            open: self.open_pulse.iter().map(Option::is_some).collect(),
            saved: self.sim.save(),
        }
    }

    /// Continue a run from a checkpoint (its pulse bookkeeping starts afresh: a replay only
    /// reproduces the states).
    fn resume(&mut self, ck: &Checkpoint) {
        if self.sim.flags.released != ck.flags.released {
            self.sim = ExpandSim::new(self.model, self.dt_s);
            let mut order: Vec<usize> = (0..self.model.n)
                .filter(|&k| ck.flags.released[k])
                .collect();
            order.sort_by(|&a, &b| self.model.release_s[a].total_cmp(&self.model.release_s[b]));
            for k in order {
                self.sim.release(k);
            }
        }
        self.sim.restore(&ck.saved);
        self.sim.flags = ck.flags.clone();
        self.t_s = ck.t_s;
        self.ramp = ck.ramp.clone();
        self.steps = ck.steps;
        self.pulse_until_s = ck.pulse_until_s.clone();
        self.pulses.clear();
        self.events.clear();
        self.open_pulse = ck
            .open
            .iter()
            .enumerate()
            .map(|(k, &open)| {
                open.then(|| {
                    self.pulses.push(Pulse {
                        ips: k + 1,
                        t_start_s: ck.t_s,
                        t_end_s: ck.t_s,
                        impulse_n_s: 0.0,
                        peak_n: 0.0,
                    });
                    self.pulses.len() - 1
                })
            })
            .collect();
        self.knots.clear();
        self.seg = 0;
        self.push_knot(u64::MAX, false);
    }

    fn at_end(&self) -> bool {
        self.t_s >= self.end_s - self.tol()
    }

    /// One step from `t_s` (after [`Stepper::prepare`]), ended early at a located stop event.
    fn advance(&mut self) -> Result<(), ReferenceError> {
        if let Some(rec) = self.recorder.as_mut()
            && rec.last.is_none_or(|s| self.steps >= s + rec.spacing)
        {
            let ck = self.checkpoint();
            let rec = self.recorder.as_mut().expect("recorder");
            rec.checkpoints.push(ck);
            rec.last = Some(self.steps);
            if rec.checkpoints.len() > MAX_CHECKPOINTS {
                rec.checkpoints = std::mem::take(&mut rec.checkpoints)
                    .into_iter()
                    .step_by(2)
                    .collect();
                rec.spacing *= 2;
            }
        }
        let model = self.model;
        let n = model.n;
        let t_s = self.t_s;
        let tol = self.tol();
        let now = self.sim.bodies();
        check_states(t_s, &now)?;
        let conns = self.sim.connections(&now);
        let next_release = (0..n)
            .filter(|&k| !self.sim.flags.released[k])
            .map(|k| model.release_s[k])
            .fold(f64::INFINITY, f64::min);
        let next_window_end = (0..n)
            .filter(|&k| self.open_pulse[k].is_some() && self.pulse_until_s[k] > t_s + tol)
            .map(|k| self.pulse_until_s[k])
            .fold(f64::INFINITY, f64::min);
        let hard = next_release.min(next_window_end).min(self.end_s);
        let in_pulse = self.in_pulse();
        if in_pulse || self.ramp.as_ref().is_some_and(|r| t_s >= r.end_s - tol) {
            self.ramp = None;
        }
        let t_next = if in_pulse {
            self.fine_clock.next_end(t_s, hard)
        } else if let Some(ramp) = &self.ramp {
            let next = ramp.next_end(t_s, tol);
            if hard <= next + tol && hard > t_s + tol {
                hard
            } else {
                next
            }
        } else {
            self.clock.next_end(t_s, hard)
        };
        let h_full = t_next - t_s;

        let switches: Vec<Option<Switch>> = conns
            .iter()
            .enumerate()
            .map(|(k, c)| c.as_ref().map(|c| Switch::of(c, self.sim.flags.taut[k])))
            .collect();
        let saved = self.sim.save();
        let taut_before = self.sim.flags.taut.clone();
        self.sim.apply(&conns, &now);
        self.sim.step(h_full);
        self.steps += 1;

        // Did a tie switch within the step? Locate the earliest switch. (The switching
        // functions and the pulse bookkeeping read only the tie's stretch and its tension if
        // taut, which do not depend on the regime.)
        let after = self.sim.bodies();
        let mut ends: Vec<Option<Connection>> = (0..n)
            .map(|k| switches[k].map(|_| connection(model, k, &after[0], &after[k + 1], true)))
            .collect();
        let hits: Vec<usize> = (0..n)
            .filter(|&k| {
                switches[k]
                    .zip(ends[k].as_ref())
                    .is_some_and(|(s, c)| s.value(c) > 0.0)
            })
            .collect();
        let mut h_taken = h_full;
        let mut event: Option<usize> = None;
        if !hits.is_empty() {
            let mut best = (h_full, hits[0]);
            let tol_s = self.fine_clock.tol_s.min(1e-13);
            for &k in &hits {
                let s = switches[k].unwrap_or(Switch::StretchUp);
                let taut = taut_before[k];
                let mut evaluations = 0u64;
                let f = |sim: &mut ExpandSim, h: f64| -> f64 {
                    evaluations += 1;
                    sim.restore(&saved);
                    sim.apply(&conns, &now);
                    sim.step(h);
                    let b = sim.bodies();
                    let c = connection(model, k, &b[0], &b[k + 1], taut);
                    s.value(&c)
                };
                let f_start = conns[k].as_ref().map_or(0.0, |c| s.value(c)).min(0.0);
                let h_k = illinois(&mut self.sim, f, f_start, h_full, tol_s);
                self.steps += evaluations;
                if h_k < best.0 {
                    best = (h_k, k);
                }
            }
            h_taken = best.0;
            event = Some(best.1);
            self.sim.restore(&saved);
            self.sim.apply(&conns, &now);
            self.sim.step(h_taken);
            self.steps += 1;
        }
        let after = if event.is_some() {
            let after = self.sim.bodies();
            for (k, end) in ends.iter_mut().enumerate() {
                if end.is_some() {
                    *end = Some(connection(model, k, &after[0], &after[k + 1], true));
                }
            }
            after
        } else {
            after
        };
        // Tension impulse (trapezoid) of the open pulses over this step.
        for k in 0..n {
            if let (Some(i), Some(c0), Some(c1)) =
                (self.open_pulse[k], conns[k].as_ref(), ends[k].as_ref())
            {
                let p = &mut self.pulses[i];
                p.impulse_n_s += 0.5 * (c0.tension_n + c1.tension_if_taut_n.max(0.0)) * h_taken;
                p.peak_n = p.peak_n.max(c1.tension_if_taut_n);
            }
        }
        let mut t_new = t_s + h_taken;
        if h_taken == h_full {
            t_new = t_next;
        }
        self.t_s = t_new;
        let tol = self.tol();
        for k in 0..n {
            if let Some(i) = self.open_pulse[k]
                && t_new >= self.pulse_until_s[k] - tol
            {
                self.pulses[i].t_end_s = t_new;
                self.open_pulse[k] = None;
            }
        }
        if let Some(k) = event {
            let taut = !self.sim.flags.taut[k];
            self.sim.flags.taut[k] = taut;
            let c = connection(model, k, &after[0], &after[k + 1], taut);
            self.events.push(StopEvent {
                ips: k + 1,
                t_s: t_new,
                tightening: taut,
                tension_n: c.tension_n,
            });
            if self.events.len() > MAX_STOP_EVENTS {
                return Err(ReferenceError::Diverged {
                    t_s: t_new,
                    body: spinsat_scenario::body_name(k + 1),
                    message: format!(
                        "its stop switched more than {MAX_STOP_EVENTS} times (chattering)"
                    ),
                });
            }
            if taut {
                self.pulse_until_s[k] = t_new + self.pulse_window_s;
                self.open_pulse[k] = Some(self.pulses.len());
                self.pulses.push(Pulse {
                    ips: k + 1,
                    t_start_s: t_new,
                    t_end_s: t_new,
                    impulse_n_s: 0.0,
                    peak_n: c.tension_n,
                });
            } else {
                self.pulse_until_s[k] = f64::NEG_INFINITY;
                if let Some(i) = self.open_pulse[k].take() {
                    self.pulses[i].t_end_s = t_new;
                }
            }
        }
        // A new segment starts here at an event, a release or a change of the step size.
        let seg_in = self.seg;
        let in_pulse_next = self.in_pulse();
        if in_pulse && !in_pulse_next {
            // Forty decay times of the tie's transient (the pulse window is ten).
            let length_s = 4.0 * self.pulse_window_s;
            self.ramp = Ramp::new(t_new, &self.clock, &self.fine_clock, length_s);
        }
        if event.is_some() || self.releases_due(t_new) || in_pulse_next != in_pulse {
            self.seg += 1;
        }
        self.push_knot_with(after, seg_in, event.is_some() && h_taken < h_full);
        if let Some(rec) = self.recorder.as_mut()
            && self.steps >= rec.next_report
        {
            (rec.progress)((t_new / self.end_s).min(1.0));
            rec.next_report = self.steps + rec.report_every;
        }
        Ok(())
    }

    /// The satellite's momentum change over the step that contains `t_s` or starts at it,
    /// taking that step if it is not taken yet; `None` at the end of the run.
    fn step_loads(&mut self, t_s: f64) -> Result<Option<StepLoads>, ReferenceError> {
        let tol = self.clock.tol_at(t_s);
        while self.knots.back().is_some_and(|k| k.t_s <= t_s + tol) {
            self.prepare();
            if self.at_end() {
                return Ok(None);
            }
            self.advance()?;
        }
        let i = self.knots.partition_point(|k| k.t_s <= t_s + tol);
        if i == 0 {
            return Ok(None);
        }
        let (a, b) = (&self.knots[i - 1], &self.knots[i]);
        let h = b.t_s - a.t_s;
        let (fd_n, md_n_m) =
            loads_from_momentum(&self.model.satellite, &a.bodies[0], &b.bodies[0], h);
        Ok(Some(StepLoads {
            t_start_s: a.t_s,
            step_s: h,
            fd_n,
            md_n_m,
        }))
    }

    /// The run's state at `t_s` (≥ the first knot kept): the knot there, else the cubic
    /// through the nearest knots of the segment around `t_s`.
    fn sample_at(&mut self, t_s: f64) -> Result<Point, ReferenceError> {
        self.starved = false;
        let tol = self.clock.tol_at(t_s);
        loop {
            self.prepare();
            if self.t_s >= t_s - tol || self.at_end() {
                break;
            }
            self.advance()?;
        }
        if let Some(i) = self.knots.iter().rposition(|k| (k.t_s - t_s).abs() <= tol) {
            let k = &self.knots[i];
            let (bodies, flags) = (k.bodies.clone(), k.flags.clone());
            let at = k.t_s;
            return Ok(Point {
                t_s,
                bodies,
                flags,
                step: self.step_loads(at)?,
            });
        }
        let i = self.knots.partition_point(|k| k.t_s < t_s);
        if i == self.knots.len() {
            // Past the end of the run.
            let k = &self.knots[i - 1];
            return Ok(Point {
                t_s,
                bodies: k.bodies.clone(),
                flags: k.flags.clone(),
                step: None,
            });
        }
        if i == 0 {
            return Err(ReferenceError::Rapier {
                message: format!(
                    "model E: no state kept before t = {t_s} s (knots from {:?} s, now {} s)",
                    self.knots.front().map(|k| k.t_s),
                    self.t_s
                ),
            });
        }
        let seg = self.knots[i].seg_in;
        let flags = self.knots[i - 1].flags.clone();

        // Enough knots after t in its segment.
        loop {
            let ahead = self
                .knots
                .iter()
                .rev()
                .take_while(|k| k.t_s > t_s)
                .filter(|k| k.seg_in == seg)
                .count();
            let open = self.knots.back().is_some_and(|k| k.seg_out == seg);
            if ahead >= STENCIL / 2 || !open || self.at_end() {
                break;
            }
            self.prepare();
            self.advance()?;
        }
        let members: Vec<&Knot> = self
            .knots
            .iter()
            .filter(|k| k.seg_in == seg || k.seg_out == seg)
            .collect();
        let nodes = stencil(members, t_s, seg, 1e-6 * self.fine_clock.dt_s);
        // The first knot of a replay, whose segment may have begun before it.
        let starved = nodes.first().is_some_and(|k| k.seg_in == u64::MAX);
        let bodies = interpolate(&nodes, t_s);
        self.starved = starved;
        Ok(Point {
            t_s,
            bodies,
            flags,
            step: self.step_loads(t_s)?,
        })
    }
}

/// The knots a row at `t_s` is interpolated from, out of the knots of its segment `seg`
/// (in time order): the [`STENCIL`] nearest, as centred as the segment allows.
fn stencil(mut members: Vec<&Knot>, t_s: f64, seg: u64, tiny_s: f64) -> Vec<&Knot> {
    // A step cut short to end on an event is a partial step: where a tie is taut (stiff,
    // with symplectic Euler's staggered velocity) its end is off the run's smooth
    // trajectory by the partial step's O(τ²a), a tension error of order (ω_n τ)²·T. Rows
    // before such an event come from the regular steps.
    if let Some(last) = members.last()
        && last.cut
        && last.seg_in == seg
        && last.t_s > t_s
        && members.len() > 2
    {
        members.pop();
    }
    let pos = members.partition_point(|k| k.t_s < t_s);
    let lo = pos
        .saturating_sub(STENCIL / 2)
        .min(members.len().saturating_sub(STENCIL));
    let mut nodes: Vec<&Knot> = Vec::with_capacity(STENCIL);
    for k in &members[lo..(lo + STENCIL).min(members.len())] {
        // A step shortened to next to nothing (a hard stop or an event within a hair of a
        // grid point) gives two knots at almost one instant: keep one.
        if let Some(prev) = nodes.last()
            && k.t_s - prev.t_s <= tiny_s
        {
            continue;
        }
        nodes.push(k);
    }
    nodes
}

/// Lagrange interpolation of every component of the body states at `t_s`; quaternions
/// renormalized.
fn interpolate(nodes: &[&Knot], t_s: f64) -> Vec<BodyState> {
    let w: Vec<f64> = (0..nodes.len())
        .map(|i| {
            (0..nodes.len())
                .filter(|&j| j != i)
                .map(|j| (t_s - nodes[j].t_s) / (nodes[i].t_s - nodes[j].t_s))
                .product()
        })
        .collect();
    (0..nodes[0].bodies.len())
        .map(|b| {
            let mut s = BodyState {
                r_m: Default::default(),
                v_m_s: Default::default(),
                q: nalgebra::Quaternion::new(0.0, 0.0, 0.0, 0.0),
                w_rad_s: Default::default(),
            };
            for (node, wi) in nodes.iter().zip(&w) {
                let x = &node.bodies[b];
                s.r_m += x.r_m * *wi;
                s.v_m_s += x.v_m_s * *wi;
                s.q.coords += x.q.coords * *wi;
                s.w_rad_s += x.w_rad_s * *wi;
            }
            s.q = s.q / s.q.norm();
            s
        })
        .collect()
}

/// Run model E at step `dt_s` (stop pulses at `dt_s / pulse_refinement`) to `end_s`; the
/// states at `samples` (sorted) are taken on the way. The run can be sampled again later.
pub(crate) fn run<'m>(
    model: &'m ExpandModel,
    dt_s: f64,
    pulse_refinement: usize,
    end_s: f64,
    samples: &[f64],
    progress: &dyn Fn(f64),
) -> Result<(ExpandRun<'m>, Vec<Point>), ReferenceError> {
    let mut st = Stepper::new(model, dt_s, pulse_refinement, end_s);
    let report_every = ((end_s / dt_s) as u64 / 200).max(1);
    st.recorder = Some(Recorder {
        checkpoints: Vec::new(),
        spacing: CHECKPOINT_SPACING,
        last: None,
        report_every,
        next_report: report_every,
        progress,
    });
    let mut points = Vec::with_capacity(samples.len());
    for &t in samples {
        points.push(st.sample_at(t)?);
    }
    loop {
        st.prepare();
        if st.at_end() {
            break;
        }
        st.advance()?;
    }
    for (k, open) in st.open_pulse.iter().enumerate() {
        if let Some(i) = *open {
            st.pulses[i].t_end_s = st.t_s.min(st.pulse_until_s[k]);
        }
    }
    progress(1.0);
    let checkpoints = st
        .recorder
        .take()
        .map(|r| r.checkpoints)
        .unwrap_or_default();
    Ok((
        ExpandRun {
            model,
            dt_s,
            pulse_refinement,
            end_s,
            events: st.events,
            pulses: st.pulses,
            steps: st.steps,
            checkpoints,
        },
        points,
    ))
}

impl ExpandRun<'_> {
    /// The run's states at `times` (sorted), replayed from its checkpoints: at a step end
    /// the state the run computed there, bit for bit; between step ends the cubic through
    /// the nearest step ends of the same segment.
    pub fn sample(&self, times: &[f64]) -> Result<Vec<Point>, ReferenceError> {
        if self.checkpoints.is_empty() {
            return Err(ReferenceError::Rapier {
                message: "model E: a run without checkpoints cannot be sampled".into(),
            });
        }
        let mut st = Stepper::new(self.model, self.dt_s, self.pulse_refinement, self.end_s);
        let mut started = false;
        let mut out = Vec::with_capacity(times.len());
        for &t in times {
            // Resume from the last checkpoint at or before t when the replay is behind it
            // (or past t); from the one before if that leaves too few knots before t.
            let last = self
                .checkpoints
                .partition_point(|c| c.t_s <= t)
                .saturating_sub(1);
            let behind = st.knots.front().is_none_or(|k| t < k.t_s);
            if !started || behind || self.checkpoints[last].t_s > st.t_s {
                st.resume(&self.checkpoints[last]);
                started = true;
            }
            let mut from = last;
            let mut point = st.sample_at(t)?;
            while st.starved && from > 0 {
                from -= 1;
                st.resume(&self.checkpoints[from]);
                point = st.sample_at(t)?;
            }
            out.push(point);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use spinsat_scenario::Scenario;

    fn model(end_s: f64) -> (ExpandModel, f64) {
        let scenario = Scenario::paper();
        let case = scenario.case("expand-te0.01").unwrap().clone();
        (ExpandModel::new(&scenario, &case), end_s)
    }

    #[test]
    fn replayed_samples_are_what_the_run_computed() {
        // Samples taken while the run is made and samples replayed from its checkpoints
        // afterwards: bit for bit the same, through releases, slack flight, the first stop
        // pulse and the taut whirl after it.
        let (m, end_s) = model(0.16);
        let times: Vec<f64> = (0..4000)
            .map(|i| i as f64 * 0.16 / 4000.0 + 1.234e-6)
            .collect();
        let (run, during) = run(&m, 1e-4, 100, end_s, &times, &|_| {}).unwrap();
        assert!(run.events.len() >= 4, "{} events", run.events.len());
        let replayed = run.sample(&times).unwrap();
        for (a, b) in during.iter().zip(&replayed) {
            assert_eq!(a, b, "at {} s", a.t_s);
        }
    }
}

#[cfg(test)]
mod interpolation_tests {
    use super::*;
    use spinsat_scenario::Scenario;

    /// Worst errors of the rows interpolated as the sampler does at a knot, from the other
    /// knots of its segment — a row two steps away from its nearest knots, against what the
    /// run computed there: (position, m; velocity, relative; tension of a taut tie,
    /// relative), in the slack flight, the pulses, the ramps and the taut whirl.
    fn leave_one_out(dt_s: f64, end_s: f64) -> (f64, f64, f64) {
        let scenario = Scenario::paper();
        let case = scenario.case("expand-te0.01").unwrap().clone();
        let m = ExpandModel::new(&scenario, &case);
        let mut st = Stepper::new(&m, dt_s, 1000, end_s);
        let (mut dr, mut dv, mut dt) = (0.0f64, 0.0f64, 0.0f64);
        loop {
            st.prepare();
            if st.at_end() {
                break;
            }
            st.advance().unwrap();
            let n = st.knots.len();
            if n < 5 {
                continue;
            }
            // The knot two steps back, once two more of its segment follow it.
            let mid = &st.knots[n - 3];
            let seg = mid.seg_in;
            if mid.seg_out != seg || st.knots[n - 1].seg_in != seg {
                continue;
            }
            let members: Vec<&Knot> = st
                .knots
                .iter()
                .enumerate()
                .filter(|&(i, k)| i != n - 3 && (k.seg_in == seg || k.seg_out == seg))
                .map(|(_, k)| k)
                .collect();
            let nodes = stencil(members, mid.t_s, seg, 1e-9 * dt_s);
            if nodes.len() < STENCIL {
                continue;
            }
            let got = interpolate(&nodes, mid.t_s);
            for (k, (a, b)) in got.iter().zip(&mid.bodies).enumerate() {
                dr = dr.max((a.r_m - b.r_m).norm());
                dv = dv.max((a.v_m_s - b.v_m_s).norm() / b.v_m_s.norm().max(1.0));
                if k > 0 && mid.flags.taut[k - 1] {
                    let t = |x: &[BodyState]| {
                        connection(&m, k - 1, &x[0], &x[k], true).tension_if_taut_n
                    };
                    let (ta, tb) = (t(&got), t(&mid.bodies));
                    dt = dt.max((ta - tb).abs() / tb.abs().max(1.0));
                }
            }
        }
        (dr, dv, dt)
    }

    #[test]
    fn interpolated_rows_are_what_the_run_computed() {
        // Bars: a leave-one-out row is two steps from its nearest knots, so its error is
        // about 7 times a row's between two knots (the cubic's error ∝ Π|t − t_i|). The fine
        // run of the default pair: positions to 1e-13 of their metre, velocities to 1e-9;
        // the tie's tension, k_stop = 1e8 N/m times the stretch, to 1e-7. The coarse run
        // (weight 1/9 in the extrapolation) to 1e-4 of the tension, where its stiff tie
        // (ω_n·h ≈ 0.7) is least smooth — the end of a ramp.
        for (dt_s, bars) in [(1e-5, [1e-11, 1e-8, 1e-7]), (1e-4, [1e-9, 1e-6, 1e-4])] {
            let (dr, dv, dt) = leave_one_out(dt_s, 0.15);
            println!("dt {dt_s:e}: position {dr:.2e} m, velocity {dv:.2e}, tension {dt:.2e}");
            assert!(
                dr < bars[0] && dv < bars[1] && dt < bars[2],
                "{dt_s:e}: {dr:e} {dv:e} {dt:e}"
            );
        }
    }
}

#[cfg(test)]
mod ramp_tests {
    use super::*;

    #[test]
    fn ramps_join_the_base_grid_smoothly_with_one_profile() {
        let (h, r_p) = (1e-4, 1000.0);
        let profile = |h: f64, start: f64| {
            let ramp = Ramp::new(start, &Clock::new(h), &Clock::new(h / r_p), 5.6e-3).unwrap();
            let mut t = vec![start];
            t.extend(ramp.ends_s.iter().copied());
            (ramp, t)
        };
        let (ramp, t) = profile(h, 0.1371234);
        let steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        // On the grid, at least the asked length later, from about the pulse step to h.
        assert_eq!(ramp.end_s, (ramp.end_s / h).round() * h);
        assert!(ramp.end_s >= 0.1371234 + 5.6e-3 && ramp.end_s < 0.1371234 + 5.6e-3 + h);
        assert!(
            steps[0] > 0.5 * h / r_p && steps[0] < 10.0 * h / r_p,
            "{}",
            steps[0]
        );
        assert!((steps[steps.len() - 1] / h - 1.0).abs() < 1e-3);
        // Growing — geometrically at first (r_p^(2/N) a step, N ≈ 100 here), where the steps
        // are tiny — and levelling off: no kink at the end.
        for w in steps.windows(2) {
            assert!(w[1] >= w[0] && w[1] < 1.2 * w[0], "{w:?}");
        }
        // The last growth ≈ 3·ln(r_p)/N², against 1.6 % of a geometric ramp stopping there.
        let k = steps.len();
        assert!(
            steps[k - 1] / steps[k - 2] - 1.0 < 3e-3,
            "{}",
            steps[k - 1] / steps[k - 2]
        );
        // The same profile in time for a step ten times smaller (step ∝ h at equal times).
        let (_, t10) = profile(h / 10.0, 0.1371234);
        for (i, &x) in t.iter().enumerate().skip(1).step_by(7) {
            let j = t10.partition_point(|&y| y < x).min(t10.len() - 1);
            let h10 = t10[j] - t10[j - 1];
            let ratio = steps[i - 1].max(steps[i.min(k - 1)]) / h10;
            assert!((5.0..20.0).contains(&ratio), "at {x}: {ratio}");
        }
    }
}
