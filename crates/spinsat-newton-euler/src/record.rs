//! The output side of an integration: the grid of requested instants (base grid, release
//! times, extra rows after every event) and the conversion of a state to a [`Sample`].

use spinsat_scenario::{Case, Sample, Scenario, Trajectory};

use crate::ode::{self, HybridSystem, Output, Stats};
use crate::{Settings, SimError};

/// Rows handed to the sink at a time.
const STREAM_BLOCK: usize = 256;

/// Receives the recorded samples in order, in blocks, while the integration runs.
pub type Sink<'s> = &'s mut dyn FnMut(&[Sample]);

/// A model that can turn its state at `t` into a trajectory sample (body states, loads,
/// spring energy), in its current mode.
pub trait Sampler {
    /// The sample at (t, y).
    fn sample(&mut self, t: f64, y: &[f64]) -> Result<Sample, SimError>;
}

/// A model as [`run_case`] drives it: where it starts, and what releasing an IPS does.
pub trait Deploy: HybridSystem + Sampler {
    /// The state at t = 0, every IPS stowed.
    fn initial_state(&self, s: &Scenario) -> Vec<f64>;
    /// Release IPS k (the state may be adjusted).
    fn release(&mut self, k: usize, y: &mut [f64]);
}

/// Collects samples at the case's output instants.
pub struct Recorder<'a, 's> {
    case: &'a Case,
    sink: Sink<'s>,
    /// Samples already handed to the sink.
    streamed: usize,
    /// Pending instants, sorted, strictly increasing.
    pending: Vec<f64>,
    next: usize,
    /// The samples recorded so far.
    pub trajectory: Trajectory,
}

impl<'a, 's> Recorder<'a, 's> {
    /// Output at the case's base grid and at the `releases`.
    pub fn new(case: &'a Case, releases: &[f64], sink: Sink<'s>) -> Recorder<'a, 's> {
        let mut r = Recorder {
            case,
            sink,
            streamed: 0,
            pending: case.base_output_times_s(),
            next: 0,
            trajectory: Trajectory::default(),
        };
        for &t in releases {
            r.insert(t);
        }
        r
    }

    fn insert(&mut self, t: f64) {
        if t > self.case.end_s * (1.0 + 1e-15) {
            return;
        }
        let eps = 1e-12 * t.abs().max(1.0);
        let pos = self.pending[self.next..].partition_point(|&x| x < t - eps) + self.next;
        if pos < self.pending.len() && (self.pending[pos] - t).abs() <= eps {
            return;
        }
        if pos > 0 && pos <= self.pending.len() && (self.pending[pos - 1] - t).abs() <= eps {
            return;
        }
        self.pending.insert(pos, t);
    }

    /// Hand the samples not yet streamed to the sink.
    fn stream(&mut self) {
        let rows = &self.trajectory.samples[self.streamed..];
        if !rows.is_empty() {
            (self.sink)(rows);
            self.streamed = self.trajectory.samples.len();
        }
    }
}

impl<S: Sampler> Output<S> for Recorder<'_, '_> {
    fn next_time(&self) -> Option<f64> {
        self.pending.get(self.next).copied()
    }

    fn record(&mut self, sys: &mut S, t: f64, y: &[f64]) -> Result<(), SimError> {
        let s = sys.sample(t, y)?;
        self.trajectory.samples.push(s);
        self.next += 1;
        if self.trajectory.samples.len() - self.streamed >= STREAM_BLOCK {
            self.stream();
        }
        Ok(())
    }

    fn on_event(&mut self, t: f64) {
        for te in self.case.event_output_times_s(t) {
            self.insert(te);
        }
    }
}

/// Integrate `sys` over `case` from its initial state, releasing IPS k at `releases[k]`
/// (several IPS released at the same instant are all released at that stop), and record
/// the case's output grid, streaming it to `sink` as it grows.
pub fn run_case<S: Deploy>(
    mut sys: S,
    scenario: &Scenario,
    case: &Case,
    releases: &[f64],
    settings: &Settings,
    sink: Sink<'_>,
) -> Result<(Trajectory, Stats), SimError> {
    let mut y = sys.initial_state(scenario);
    let mut rec = Recorder::new(case, releases, sink);
    let mut release_at = |sys: &mut S, t: f64, y: &mut [f64]| {
        for (k, &tk) in releases.iter().enumerate() {
            if (tk - t).abs() <= 1e-12 * t.abs().max(1.0) {
                sys.release(k, y);
            }
        }
    };
    let span = ode::Integration {
        method: settings.method,
        t0_s: 0.0,
        t_end_s: case.end_s,
        stops_s: releases,
        budget: settings.budget,
    };
    let stats = span.run(&mut sys, &mut y, &mut release_at, &mut rec)?;
    rec.stream();
    Ok((rec.trajectory, stats))
}
