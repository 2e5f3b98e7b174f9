//! The output side of an integration: the grid of requested instants (base grid, release
//! times, extra rows after every event) and the conversion of a state to a [`Sample`].

use spinsat_scenario::{Case, Sample, Trajectory};

use crate::ode::{self, HybridSystem, Output, Stats};
use crate::{Settings, SimError};

/// A model that can turn its state at `t` into a trajectory sample (body states, loads,
/// spring energy), in its current mode.
pub trait Sampler {
    /// The sample at (t, y).
    fn sample(&mut self, t: f64, y: &[f64]) -> Result<Sample, SimError>;
}

/// Collects samples at the case's output instants.
pub struct Recorder<'a> {
    case: &'a Case,
    /// Pending instants, sorted, strictly increasing.
    pending: Vec<f64>,
    next: usize,
    /// The samples recorded so far.
    pub trajectory: Trajectory,
}

impl<'a> Recorder<'a> {
    /// Output at the case's base grid and at the `releases`.
    pub fn new(case: &'a Case, releases: &[f64]) -> Recorder<'a> {
        let mut r = Recorder {
            case,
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
}

impl<S: Sampler> Output<S> for Recorder<'_> {
    fn next_time(&self) -> Option<f64> {
        self.pending.get(self.next).copied()
    }

    fn record(&mut self, sys: &mut S, t: f64, y: &[f64]) -> Result<(), SimError> {
        let s = sys.sample(t, y)?;
        self.trajectory.samples.push(s);
        self.next += 1;
        Ok(())
    }

    fn on_event(&mut self, t: f64) {
        for te in self.case.event_output_times_s(t) {
            self.insert(te);
        }
    }
}

/// Integrate `sys` from `y` over `case`, releasing IPS k at `releases[k]` through
/// `release(sys, k, y)` (several IPS released at the same instant are all released at
/// that stop), and record the case's output grid.
pub fn run_case<S: HybridSystem + Sampler>(
    sys: &mut S,
    y: &mut [f64],
    case: &Case,
    releases: &[f64],
    settings: &Settings,
    release: impl Fn(&mut S, usize, &mut [f64]),
) -> Result<(Trajectory, Stats), SimError> {
    let mut rec = Recorder::new(case, releases);
    let mut release_at = |sys: &mut S, t: f64, y: &mut [f64]| {
        for (k, &tk) in releases.iter().enumerate() {
            if (tk - t).abs() <= 1e-12 * t.abs().max(1.0) {
                release(sys, k, y);
            }
        }
    };
    let stats = ode::integrate(
        sys,
        settings.method,
        0.0,
        case.end_s,
        y,
        releases,
        &mut release_at,
        &mut rec,
    )?;
    Ok((rec.trajectory, stats))
}
