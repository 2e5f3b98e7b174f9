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
    /// Cover c of a flight separates (docs/physics.md §11); a model without covers has
    /// none.
    fn separate(&mut self, _c: usize, _t: f64, _y: &mut [f64]) {}
    /// The satellite's acceleration (R0ᵀv̇0, ω̇0) due to IPS k's connection alone, at the
    /// last derivative evaluation; None where the model has no such split (model U) or
    /// the IPS is stowed.
    fn link_response(&self, _k: usize) -> Option<[f64; 6]> {
        None
    }
}

/// The requested output instants: the case's base grid i·h (generated as it is served, so
/// a long horizon costs no memory), plus extra instants (releases, rows after events) kept
/// sorted. An extra instant within round-off of one already there is the same instant (the
/// base grid's wins).
struct Grid {
    step_s: f64,
    /// Last index of the base grid.
    n: usize,
    /// The end of the horizon as an extra base row, when it is off the grid.
    end_row_s: Option<f64>,
    end_s: f64,
    /// Next base index to serve.
    i: usize,
    /// Extra instants, sorted, strictly increasing.
    extra: Vec<f64>,
    /// Next extra instant to serve.
    j: usize,
}

impl Grid {
    fn new(case: &Case) -> Grid {
        // The same instants as `Case::base_output_times_s`.
        let n = (case.end_s / case.output_step_s * (1.0 + 1e-12)).floor() as usize;
        let last = n as f64 * case.output_step_s;
        Grid {
            step_s: case.output_step_s,
            n,
            end_row_s: (case.end_s - last > 1e-9 * case.output_step_s).then_some(case.end_s),
            end_s: case.end_s,
            i: 0,
            extra: Vec::new(),
            j: 0,
        }
    }

    fn base(&self, i: usize) -> Option<f64> {
        if i <= self.n {
            Some(i as f64 * self.step_s)
        } else if i == self.n + 1 {
            self.end_row_s
        } else {
            None
        }
    }

    fn next(&self) -> Option<f64> {
        match (self.base(self.i), self.extra.get(self.j).copied()) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// The next instant has been served.
    fn advance(&mut self) {
        match (self.base(self.i), self.extra.get(self.j).copied()) {
            (Some(a), Some(b)) if b < a => self.j += 1,
            (Some(_), _) => self.i += 1,
            (None, Some(_)) => self.j += 1,
            (None, None) => {}
        }
    }

    fn insert(&mut self, t: f64) {
        if t > self.end_s * (1.0 + 1e-15) {
            return;
        }
        let eps = 1e-12 * t.abs().max(1.0);
        let k = (t / self.step_s).floor().max(0.0) as usize;
        let near_base = [k.saturating_sub(1), k, k + 1, k + 2, self.n + 1]
            .iter()
            .filter_map(|&i| self.base(i))
            .any(|b| (b - t).abs() <= eps);
        if near_base {
            return;
        }
        let pos = self.extra.partition_point(|&x| x < t - eps);
        let near_extra = (pos < self.extra.len() && (self.extra[pos] - t).abs() <= eps)
            || (pos > 0 && (self.extra[pos - 1] - t).abs() <= eps);
        if !near_extra {
            self.extra.insert(pos, t);
        }
    }
}

/// Collects samples at the case's output instants and streams them to the sink.
pub struct Recorder<'a, 's> {
    case: &'a Case,
    sink: Sink<'s>,
    grid: Grid,
    /// Samples recorded and not yet handed to the sink.
    block: Vec<Sample>,
    /// Whether every sample is also kept (in `trajectory`).
    keep: bool,
    /// Samples recorded so far.
    pub rows: usize,
    /// The samples, when kept.
    pub trajectory: Trajectory,
}

impl<'a, 's> Recorder<'a, 's> {
    /// Output at the case's base grid and at the `releases`; every sample is kept as well
    /// as streamed when `keep` is set.
    pub fn new(case: &'a Case, releases: &[f64], keep: bool, sink: Sink<'s>) -> Recorder<'a, 's> {
        let mut r = Recorder {
            case,
            sink,
            grid: Grid::new(case),
            block: Vec::with_capacity(STREAM_BLOCK),
            keep,
            rows: 0,
            trajectory: Trajectory::default(),
        };
        for &t in releases {
            r.grid.insert(t);
        }
        r
    }

    /// Hand the samples not yet streamed to the sink.
    fn stream(&mut self) {
        if !self.block.is_empty() {
            (self.sink)(&self.block);
            if self.keep {
                self.trajectory.samples.append(&mut self.block);
            } else {
                self.block.clear();
            }
        }
    }
}

impl<S: Sampler> Output<S> for Recorder<'_, '_> {
    fn next_time(&self) -> Option<f64> {
        self.grid.next()
    }

    fn record(&mut self, sys: &mut S, t: f64, y: &[f64]) -> Result<(), SimError> {
        let s = sys.sample(t, y)?;
        self.block.push(s);
        self.rows += 1;
        self.grid.advance();
        if self.block.len() >= STREAM_BLOCK {
            self.stream();
        }
        Ok(())
    }

    fn on_event(&mut self, t: f64) {
        for te in self.case.event_output_times_s(t) {
            self.grid.insert(te);
        }
    }
}

/// Integrate `sys` over `case` from its initial state, separating cover c at
/// `separations[c]` and releasing IPS k at `releases[k]` (several IPS released at the same
/// instant are all released at that stop), and record
/// the case's output grid, streaming it to `sink` as it grows; the samples are also
/// returned when `keep` is set (else the trajectory is empty and memory stays bounded
/// whatever the horizon). Returns the trajectory, the number of rows and the work.
#[allow(clippy::too_many_arguments)]
pub fn run_case<S: Deploy>(
    sys: &mut S,
    scenario: &Scenario,
    case: &Case,
    releases: &[f64],
    separations: &[f64],
    settings: &Settings,
    keep: bool,
    sink: Sink<'_>,
) -> Result<(Trajectory, usize, Stats), SimError> {
    let mut y = sys.initial_state(scenario);
    let events: Vec<f64> = releases.iter().chain(separations).copied().collect();
    let mut rec = Recorder::new(case, &events, keep, sink);
    let same = |a: f64, t: f64| (a - t).abs() <= 1e-12 * t.abs().max(1.0);
    let mut release_at = |sys: &mut S, t: f64, y: &mut [f64]| {
        for (c, &tc) in separations.iter().enumerate() {
            if same(tc, t) {
                sys.separate(c, t, y);
            }
        }
        for (k, &tk) in releases.iter().enumerate() {
            if same(tk, t) {
                sys.release(k, y);
            }
        }
    };
    // The integrator stops at each separation and release instant once, in time order (a
    // delayed IPS may be released after a later one; a stuck one never is).
    let mut stops: Vec<f64> = events.iter().copied().filter(|t| t.is_finite()).collect();
    stops.sort_by(f64::total_cmp);
    stops.dedup();
    let span = ode::Integration {
        method: settings.method,
        t0_s: 0.0,
        t_end_s: case.end_s,
        stops_s: &stops,
        budget: settings.budget,
    };
    let stats = span.run(sys, &mut y, &mut release_at, &mut rec)?;
    rec.stream();
    Ok((rec.trajectory, rec.rows, stats))
}
