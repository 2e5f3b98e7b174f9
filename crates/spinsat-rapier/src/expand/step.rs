//! One run of model E being stepped: the step sequence (base grid, pulse steps, ramps, hard
//! stops, located events), the pulse bookkeeping, checkpoints of the complete stepping state,
//! and the states at any instant taken on the way (see `expand::run`).

use std::collections::VecDeque;

use spinsat_scenario::BodyState;

use super::events::{Switch, illinois};
use super::knots::{Knot, STENCIL, interpolate, stencil};
use super::law::{Connection, connection};
use super::ramp::Ramp;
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
pub(super) const MAX_CHECKPOINTS: usize = 1 << 16;

/// Steps between checkpoints to start with (a replay walks at most about twice this).
pub(super) const CHECKPOINT_SPACING: u64 = 16;

/// Knots kept behind the current step.
const KEEP_KNOTS: usize = 64;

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
pub(super) struct Checkpoint {
    pub(super) t_s: f64,
    pub(super) ramp: Option<Ramp>,
    pub(super) steps: u64,
    pub(super) flags: RowFlags,
    pub(super) pulse_until_s: Vec<f64>,
    pub(super) open: Vec<bool>,
    pub(super) saved: Saved,
}

/// Checkpoints being taken while a run is made, and its progress.
pub(super) struct Recorder<'p> {
    pub(super) checkpoints: Vec<Checkpoint>,
    pub(super) spacing: u64,
    pub(super) last: Option<u64>,
    pub(super) report_every: u64,
    pub(super) next_report: u64,
    pub(super) progress: &'p dyn Fn(f64),
}

pub(super) struct Stepper<'m, 'p> {
    pub(super) model: &'m ExpandModel,
    pub(super) sim: ExpandSim<'m>,
    pub(super) dt_s: f64,
    pub(super) clock: Clock,
    pub(super) fine_clock: Clock,
    pub(super) pulse_window_s: f64,
    pub(super) end_s: f64,
    pub(super) t_s: f64,
    pub(super) pulse_until_s: Vec<f64>,
    /// Open pulses: index into `pulses` per IPS.
    pub(super) open_pulse: Vec<Option<usize>>,
    pub(super) events: Vec<StopEvent>,
    pub(super) pulses: Vec<Pulse>,
    pub(super) steps: u64,
    pub(super) knots: VecDeque<Knot>,
    /// The ramp back to the base step after the last pulse, while it lasts.
    pub(super) ramp: Option<Ramp>,
    /// Segment of the next step.
    pub(super) seg: u64,
    /// The last interpolated sample used the first knot of a replay, which may not be the
    /// first of its segment: the full run may have had other knots there.
    pub(super) starved: bool,
    pub(super) recorder: Option<Recorder<'p>>,
}

impl<'m, 'p> Stepper<'m, 'p> {
    pub(super) fn new(
        model: &'m ExpandModel,
        dt_s: f64,
        pulse_refinement: usize,
        end_s: f64,
    ) -> Self {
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
            t_s: model.start_s,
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

    pub(super) fn tol(&self) -> f64 {
        self.clock.tol_at(self.t_s)
    }

    pub(super) fn push_knot(&mut self, seg_in: u64, cut: bool) {
        let bodies = self.sim.bodies();
        self.push_knot_with(bodies, seg_in, cut);
    }

    /// Keep the state at the current instant as a knot (the oldest one's storage reused).
    pub(super) fn push_knot_with(&mut self, bodies: Vec<BodyState>, seg_in: u64, cut: bool) {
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
    pub(super) fn prepare(&mut self) {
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

    pub(super) fn releases_due(&self, t_s: f64) -> bool {
        let tol = self.clock.tol_at(t_s);
        (0..self.model.n)
            .any(|k| !self.sim.flags.released[k] && self.model.release_s[k] <= t_s + tol)
    }

    /// Whether the step from `t_s` is a pulse step.
    pub(super) fn in_pulse(&self) -> bool {
        let tol = self.tol();
        (0..self.model.n).any(|k| self.sim.flags.taut[k] && self.t_s < self.pulse_until_s[k] - tol)
    }

    pub(super) fn checkpoint(&self) -> Checkpoint {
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
    pub(super) fn resume(&mut self, ck: &Checkpoint) {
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

    pub(super) fn at_end(&self) -> bool {
        self.t_s >= self.end_s - self.tol()
    }

    /// One step from `t_s` (after [`Stepper::prepare`]), ended early at a located stop event.
    pub(super) fn advance(&mut self) -> Result<(), ReferenceError> {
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
        self.model.deadline.check(self.steps, t_s)?;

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
    pub(super) fn step_loads(&mut self, t_s: f64) -> Result<Option<StepLoads>, ReferenceError> {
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
    pub(super) fn sample_at(&mut self, t_s: f64) -> Result<Point, ReferenceError> {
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
