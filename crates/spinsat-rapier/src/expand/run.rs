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

use super::step::{CHECKPOINT_SPACING, Checkpoint, Point, Recorder, Stepper};
use crate::ReferenceError;
use crate::model::ExpandModel;
use crate::run::{Pulse, StopEvent};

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
