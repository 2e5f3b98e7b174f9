//! The stepping loop of model E at one step size: releases, rows, the fine steps of the stop
//! pulses, event location and the pulse bookkeeping.

use spinsat_scenario::{BodyState, Case, Sample};

use super::events::{Switch, illinois};
use super::law::{connection, loads};
use super::sim::ExpandSim;
use crate::ReferenceError;
use crate::model::ExpandModel;
use crate::run::{Pulse, RunOutput, StopEvent, check_states};
use crate::schedule::{Clock, insert_times};

/// More stop events than this in one run is chattering, not physics.
const MAX_STOP_EVENTS: usize = 100_000;

/// Run model E at one step size. `outputs` are the base and release rows; when
/// `event_rows` is set every located tightening adds `case.event_output_times_s(t)` rows.
pub(crate) fn run(
    model: &ExpandModel,
    case: &Case,
    outputs: &[f64],
    event_rows: bool,
    dt_s: f64,
    pulse_refinement: usize,
    progress: &dyn Fn(f64),
) -> Result<RunOutput, ReferenceError> {
    let clock = Clock::new(dt_s);
    // Inside a stop pulse the step is dt/pulse_refinement, on the same grid.
    let fine_clock = Clock {
        dt_s: dt_s / pulse_refinement as f64,
        tol_s: clock.tol_s / pulse_refinement as f64,
    };
    let pulse_window_s = model.stop_pulse_window_s();
    let mut pulse_until_s = vec![f64::NEG_INFINITY; model.n];
    let mut outputs = outputs.to_vec();
    let end_s = *outputs.last().ok_or_else(|| ReferenceError::Rapier {
        message: "no output instants".into(),
    })?;
    let mut sim = ExpandSim::new(model, dt_s);
    let mut out = RunOutput::default();
    let mut t_s = 0.0;
    let mut next_out = 0;
    let report_every = ((end_s / dt_s) as u64 / 200).max(1);
    // Open pulses: index into out.impulses_n_s per IPS.
    let mut open_pulse: Vec<Option<usize>> = vec![None; model.n];
    loop {
        for k in 0..model.n {
            if !sim.flags.released[k] && model.release_s[k] <= t_s + clock.tol_at(t_s) {
                sim.release(k);
            }
        }
        let now = sim.bodies();
        check_states(t_s, &now)?;
        let conns = sim.connections(&now);
        if next_out < outputs.len() && outputs[next_out] <= t_s + clock.tol_at(t_s) {
            let (fd_n, md_n_m, e_spring_j) = loads(model, &now, &sim.flags);
            out.samples.push(Sample {
                t_s: outputs[next_out],
                bodies: now.clone(),
                hinges: Vec::new(),
                fd_n,
                md_n_m,
                e_spring_j,
            });
            out.flags.push(sim.flags.clone());
            next_out += 1;
            if next_out >= outputs.len() {
                break;
            }
        }
        let next_release = (0..model.n)
            .filter(|&k| !sim.flags.released[k])
            .map(|k| model.release_s[k])
            .fold(f64::INFINITY, f64::min);
        let next_output = outputs.get(next_out).copied().unwrap_or(f64::INFINITY);
        let next_window_end = (0..model.n)
            .filter(|&k| open_pulse[k].is_some() && pulse_until_s[k] > t_s + clock.tol_at(t_s))
            .map(|k| pulse_until_s[k])
            .fold(f64::INFINITY, f64::min);
        let in_pulse =
            (0..model.n).any(|k| sim.flags.taut[k] && t_s < pulse_until_s[k] - clock.tol_at(t_s));
        let t_next = if in_pulse {
            fine_clock.next_end(t_s, next_release.min(next_output).min(next_window_end))
        } else {
            clock.next_end(t_s, next_release.min(next_output).min(next_window_end))
        };
        let h_full = t_next - t_s;

        let switches: Vec<Option<Switch>> = conns
            .iter()
            .enumerate()
            .map(|(k, c)| c.as_ref().map(|c| Switch::of(c, sim.flags.taut[k])))
            .collect();
        let saved = sim.save();
        sim.apply(&conns, &now);
        sim.step(h_full);
        out.steps += 1;

        // Did a tie switch within the step? Locate the earliest switch.
        let after = sim.bodies();
        let crossed = |sim: &ExpandSim, bodies: &[BodyState]| -> Vec<usize> {
            (0..model.n)
                .filter(|&k| {
                    switches[k].is_some_and(|s| {
                        let c = connection(model, k, &bodies[0], &bodies[k + 1], sim.flags.taut[k]);
                        s.value(&c) > 0.0
                    })
                })
                .collect()
        };
        let hits = crossed(&sim, &after);
        let mut h_taken = h_full;
        let mut event: Option<usize> = None;
        if !hits.is_empty() {
            let mut best = (h_full, hits[0]);
            for &k in &hits {
                let s = switches[k].unwrap_or(Switch::StretchUp);
                let f = |sim: &mut ExpandSim, h: f64| -> f64 {
                    sim.restore(&saved);
                    sim.apply(&conns, &now);
                    sim.step(h);
                    let b = sim.bodies();
                    let c = connection(model, k, &b[0], &b[k + 1], sim.flags.taut[k]);
                    s.value(&c)
                };
                let f_start = conns[k].as_ref().map_or(0.0, |c| s.value(c)).min(0.0);
                let h_k = illinois(&mut sim, f, f_start, h_full, fine_clock.tol_s.min(1e-13));
                if h_k < best.0 {
                    best = (h_k, k);
                }
            }
            h_taken = best.0;
            event = Some(best.1);
            sim.restore(&saved);
            sim.apply(&conns, &now);
            sim.step(h_taken);
        }
        let after = sim.bodies();
        // Tension impulse (trapezoid) of the open pulses over this step.
        for k in 0..model.n {
            if let (Some(i), Some(c0)) = (open_pulse[k], conns[k].as_ref()) {
                let c1 = connection(model, k, &after[0], &after[k + 1], true);
                let p = &mut out.pulses[i];
                p.impulse_n_s += 0.5 * (c0.tension_n + c1.tension_if_taut_n.max(0.0)) * h_taken;
                p.peak_n = p.peak_n.max(c1.tension_if_taut_n);
            }
        }
        t_s += h_taken;
        if h_taken == h_full {
            t_s = t_next;
        }
        for k in 0..model.n {
            if let Some(i) = open_pulse[k]
                && t_s >= pulse_until_s[k] - clock.tol_at(t_s)
            {
                out.pulses[i].t_end_s = t_s;
                open_pulse[k] = None;
            }
        }
        if let Some(k) = event {
            let taut = !sim.flags.taut[k];
            sim.flags.taut[k] = taut;
            let c = connection(model, k, &after[0], &after[k + 1], taut);
            out.events.push(StopEvent {
                ips: k + 1,
                t_s,
                tightening: taut,
                tension_n: c.tension_n,
            });
            if out.events.len() > MAX_STOP_EVENTS {
                return Err(ReferenceError::Diverged {
                    t_s,
                    body: spinsat_scenario::body_name(k + 1),
                    message: format!(
                        "its stop switched more than {MAX_STOP_EVENTS} times (chattering)"
                    ),
                });
            }
            if taut {
                pulse_until_s[k] = t_s + pulse_window_s;
                open_pulse[k] = Some(out.pulses.len());
                out.pulses.push(Pulse {
                    ips: k + 1,
                    t_start_s: t_s,
                    t_end_s: t_s,
                    impulse_n_s: 0.0,
                    peak_n: c.tension_n,
                });
                if event_rows {
                    let rows: Vec<f64> = case
                        .event_output_times_s(t_s)
                        .into_iter()
                        .filter(|&x| x < end_s)
                        .collect();
                    insert_times(&mut outputs, &rows, clock.tol_at(t_s));
                }
            } else {
                pulse_until_s[k] = f64::NEG_INFINITY;
                if let Some(i) = open_pulse[k].take() {
                    out.pulses[i].t_end_s = t_s;
                }
            }
        }
        if out.steps % report_every == 0 {
            progress((t_s / end_s).min(1.0));
        }
    }
    for (k, open) in open_pulse.iter().enumerate() {
        if let Some(i) = *open {
            out.pulses[i].t_end_s = t_s.min(pulse_until_s[k]);
        }
    }
    progress(1.0);
    Ok(out)
}
