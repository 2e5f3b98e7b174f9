//! A Richardson pair of model-E runs, extrapolated *on its events*.
//!
//! Both runs are first order in the step, their stop events too: run j (step h_j) locates
//! event e at t_j,e = t_e + c_e h_j + O(h²). So the event instants extrapolate like any other
//! quantity, t*_e = (r t_fine,e − t_coarse,e)/(r − 1). The states are extrapolated *aligned*
//! on the events: each run's time is mapped onto the extrapolated time by a piecewise-linear
//! shift s_j(t*) that is 0 at the run's start (t = 0, or a flight's deployment), at every
//! release (a hard stop, exact in both runs) and at the end, and t_j,e − t*_e at every stop
//! event e; a row at t* combines run j evaluated at t* + s_j(t*):
//!
//!   x*(t*) = (r x_fine(t* + s_fine(t*)) − x_coarse(t* + s_coarse(t*))) / (r − 1).
//!
//! At every node s_coarse = r·s_fine (t_coarse − t* = r(t_fine − t*)), so r·s_fine − s_coarse
//! vanishes at the nodes and, both being linear between them, everywhere. Where the motion
//! is smooth, x_j(t + s_j) = x(t) + h_j e(t) + s_j x′(t) + O(h²), and the shift terms cancel
//! in the combination with the step errors: first-order consistent as the plain
//! extrapolation, and equal to it up to O(s²). Across a pulse the map sends the extrapolated
//! tightening (and slackening) onto each run's own, so a row combines two states of the same
//! regime at the same time since the event — where the plain extrapolation at a fixed t
//! would mix a taut state with a slack one for the microseconds by which the tightenings
//! differ. The map is monotone when both runs have their events in the same order; a pair
//! that does not (or whose events do not match per IPS) is not extrapolated.
//!
//! The coordinates matter where the stop is taut. Each run keeps its IPS on its taut tie
//! (δ = |u| − L_max accurate, u from the tie point to the IPS CoM) but with an O(h) phase
//! error θ along it; a linear combination of two points of the sphere |u| = L_max + δ lies
//! off the sphere by about |u|·θ²·r/(2(r − 1)), and the 1e8 N/m stop turns that into a
//! tension error (`tie::tests` shows one); combining inertial positions of bodies whirling
//! with the satellite at slightly shifted instants shrinks them towards the axis too. So the
//! IPS states are combined relative to the satellite and about their tie points, in
//! coordinates in which the stop law is linear (`expand::tie`): δ* and δ̇* are then the
//! Richardson combinations of the runs' δ and δ̇, and so is the tension k_stop δ + c_stop δ̇.
//! Any smooth coordinates are as consistent to first order; these keep the second-order
//! remainder out of the stiff tie.

use spinsat_scenario::{BodyState, Case, Sample};

use super::law::loads;
use super::run::ExpandRun;
use super::step::Point;
use super::tie::{TieCoords, from_tie, to_tie};
use crate::ReferenceError;
use crate::model::ExpandModel;
use crate::richardson::{Richardson, combine, extrapolate_pulses};
use crate::run::{Pulse, RowFlags, StepLoads, StopEvent};
use crate::schedule::{Clock, insert_times};
use crate::simulate::output_times;

/// The extrapolated event sequence of a pair and the time maps of its two runs.
#[derive(Clone, Debug)]
pub(crate) struct Alignment {
    /// (t*, t_fine, t_coarse) at 0, the releases, every stop event and the end; strictly
    /// increasing in all three.
    nodes: Vec<[f64; 3]>,
    /// The extrapolated stop events, in time order.
    pub events: Vec<StopEvent>,
    /// The extrapolated stop pulses.
    pub pulses: Vec<Pulse>,
    release_s: Vec<f64>,
    ips: usize,
}

/// The two runs' events matched per IPS in order, extrapolated, and the maps between the
/// three time axes; `None` when the runs do not have the same events (per IPS: the same
/// number of tightenings and slackenings in the same order, every event moved by less than
/// a quarter of its pulse), or not in the same order.
pub(crate) fn align(
    model: &ExpandModel,
    fine: &ExpandRun,
    coarse: &ExpandRun,
    ratio: f64,
) -> Option<Alignment> {
    let n = model.n;
    let (start_s, end_s) = (model.start_s, fine.end_s);
    let mut nodes: Vec<[f64; 3]> = vec![[start_s; 3], [end_s; 3]];
    nodes.extend(
        model
            .release_s
            .iter()
            .filter(|&&t| t > start_s && t < end_s)
            .map(|&t| [t; 3]),
    );
    let mut events = Vec::new();
    for k in 1..=n {
        let f: Vec<&StopEvent> = fine.events.iter().filter(|e| e.ips == k).collect();
        let c: Vec<&StopEvent> = coarse.events.iter().filter(|e| e.ips == k).collect();
        let fp: Vec<&Pulse> = fine.pulses.iter().filter(|p| p.ips == k).collect();
        if f.len() != c.len() || fp.len() != coarse.pulses.iter().filter(|p| p.ips == k).count() {
            return None;
        }
        let mut pulse = 0;
        let mut length = f64::INFINITY;
        for (a, b) in f.iter().zip(&c) {
            if a.tightening != b.tightening {
                return None;
            }
            if a.tightening {
                length = fp
                    .get(pulse)
                    .map_or(f64::INFINITY, |p| p.t_end_s - p.t_start_s);
                pulse += 1;
            }
            if (a.t_s - b.t_s).abs() >= 0.25 * length {
                return None;
            }
            let t = combine(a.t_s, b.t_s, ratio);
            nodes.push([t, a.t_s, b.t_s]);
            events.push(StopEvent {
                ips: k,
                t_s: t,
                tightening: a.tightening,
                tension_n: combine(a.tension_n, b.tension_n, ratio),
            });
        }
    }
    events.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    nodes.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let tol = Clock::new(fine.dt_s).tol_s.min(1e-12);
    nodes.dedup_by(|b, a| (0..3).all(|i| (a[i] - b[i]).abs() <= tol));
    if nodes
        .windows(2)
        .any(|w| (0..3).any(|i| w[1][i] <= w[0][i] + tol))
    {
        return None;
    }
    Some(Alignment {
        nodes,
        events,
        pulses: extrapolate_pulses(&fine.pulses, &coarse.pulses, ratio),
        release_s: model.release_s.clone(),
        ips: n,
    })
}

/// Which run's time a map gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Run {
    Fine = 1,
    Coarse = 2,
}

impl Alignment {
    /// The instant of `run` that extrapolated instant `t_s` maps to (a node's own instant
    /// exactly at a node).
    pub fn map(&self, t_s: f64, run: Run) -> f64 {
        let j = run as usize;
        let i = self.nodes.partition_point(|n| n[0] <= t_s);
        if i == 0 {
            return self.nodes[0][j];
        }
        let a = self.nodes[i - 1];
        if t_s - a[0] <= 1e-15 * t_s.abs().max(1.0) || i == self.nodes.len() {
            return a[j] + (t_s - a[0]).max(0.0);
        }
        let b = self.nodes[i];
        if b[0] - t_s <= 1e-15 * t_s.abs().max(1.0) {
            return b[j];
        }
        let w = (t_s - a[0]) / (b[0] - a[0]);
        a[j] + (b[j] - a[j]) * w
    }

    /// The regime of the extrapolated event sequence at `t_s` (just after an event at `t_s`).
    pub fn flags(&self, t_s: f64) -> RowFlags {
        let tol = 1e-15 * t_s.abs().max(1.0);
        let mut taut = vec![false; self.ips];
        for e in self.events.iter().take_while(|e| e.t_s <= t_s + tol) {
            taut[e.ips - 1] = e.tightening;
        }
        RowFlags {
            released: self.release_s.iter().map(|&r| r <= t_s + tol).collect(),
            taut,
        }
    }

    /// Extrapolated tightening instants.
    #[cfg(test)]
    pub fn tightenings(&self) -> Vec<f64> {
        self.events
            .iter()
            .filter(|e| e.tightening)
            .map(|e| e.t_s)
            .collect()
    }
}

/// The rows of a model-E trajectory whose tightenings are at `tightenings_s`: the base grid,
/// the rows after every release and after every tightening (`Case::event_output_times_s`),
/// merged (base instants win over near-equal event instants).
pub(crate) fn rows(case: &Case, release_s: &[f64], tightenings_s: &[f64], dt_s: f64) -> Vec<f64> {
    let mut times = output_times(case, release_s, dt_s);
    let end_s = times.last().copied().unwrap_or(0.0);
    let clock = Clock::new(dt_s);
    for &t in tightenings_s {
        let extra: Vec<f64> = case
            .event_output_times_s(t)
            .into_iter()
            .filter(|&x| x < end_s)
            .collect();
        insert_times(&mut times, &extra, clock.tol_at(t));
    }
    times
}

fn sample_row(model: &ExpandModel, t_s: f64, bodies: Vec<BodyState>, flags: &RowFlags) -> Sample {
    let (fd_n, md_n_m, e_spring_j) = loads(model, &bodies, flags);
    Sample {
        t_s,
        bodies,
        hinges: Vec::new(),
        fd_n,
        md_n_m,
        e_spring_j,
    }
}

/// The aligned extrapolation of a pair at the extrapolated instants `rows` (sorted); loads
/// and e_spring from the extrapolated states in the extrapolated regimes.
pub(crate) fn extrapolate(
    model: &ExpandModel,
    fine: &ExpandRun,
    coarse: &ExpandRun,
    ratio: f64,
    alignment: &Alignment,
    rows: &[f64],
) -> Result<Vec<Sample>, ReferenceError> {
    let tf: Vec<f64> = rows.iter().map(|&t| alignment.map(t, Run::Fine)).collect();
    let tc: Vec<f64> = rows
        .iter()
        .map(|&t| alignment.map(t, Run::Coarse))
        .collect();
    let pf = fine.sample(&tf)?;
    let pc = coarse.sample(&tc)?;
    Ok(rows
        .iter()
        .zip(pf.into_iter().zip(pc))
        .map(|(&t, (f, c))| {
            let sat = f.bodies[0].richardson(&c.bodies[0], ratio);
            let ties: Vec<TieCoords> = to_tie(model, &f.bodies)
                .iter()
                .zip(&to_tie(model, &c.bodies))
                .map(|(a, b)| a.richardson(b, ratio))
                .collect();
            let bodies = from_tie(model, sat, &ties);
            sample_row(model, t, bodies, &alignment.flags(t))
        })
        .collect())
}

/// Points taken at `rows` as samples (loads and e_spring from the states, the run's regimes).
pub(crate) fn points_to_samples(
    model: &ExpandModel,
    rows: &[f64],
    points: Vec<Point>,
) -> Vec<Sample> {
    rows.iter()
        .zip(points)
        .map(|(&t, p)| sample_row(model, t, p.bodies, &p.flags))
        .collect()
}

/// What a model-E run or pair delivers.
pub(crate) struct Delivered {
    pub samples: Vec<Sample>,
    /// Stop events in time order (extrapolated when the samples are).
    pub events: Vec<StopEvent>,
    /// Stop pulses (extrapolated when the samples are).
    pub pulses: Vec<Pulse>,
    /// Whether the samples are an extrapolation.
    pub extrapolated: bool,
    /// A single run: the load rapier integrated over the step at each row (every row but
    /// the last); empty for an extrapolation.
    pub step_loads: Vec<StepLoads>,
}

/// The rows of another trajectory to deliver a run or pair on: its instants, and its stop
/// events. A row at one of its tightenings holds the value just after it; there the run or
/// pair gives its own value just after its matching tightening (the same IPS, in order) —
/// at the same instant, two onsets a few nanoseconds apart would compare a taut tie with a
/// slack one. Every other row is taken at its instant.
#[derive(Clone, Copy, Debug)]
pub(crate) struct GivenRows<'a> {
    pub times_s: &'a [f64],
    pub events: &'a [StopEvent],
}

/// The instants to evaluate at for `given`, with `own` tightenings (see [`GivenRows`]).
fn evaluation_times(given: &GivenRows, own: &[StopEvent]) -> Vec<f64> {
    let mut t = given.times_s.to_vec();
    let tightenings = |e: &[StopEvent], k: usize| -> Vec<f64> {
        e.iter()
            .filter(|e| e.tightening && e.ips == k)
            .map(|e| e.t_s)
            .collect()
    };
    let n = given
        .events
        .iter()
        .chain(own)
        .map(|e| e.ips)
        .max()
        .unwrap_or(0);
    for k in 1..=n {
        for (a, b) in tightenings(given.events, k)
            .iter()
            .zip(&tightenings(own, k))
        {
            if let Some(i) = given.times_s.iter().position(|&x| x == *a) {
                t[i] = *b;
            }
        }
    }
    t
}

/// `f` of the instants `times` taken in increasing order, returned in the order of `times`.
fn in_order<T>(
    times: &[f64],
    f: impl FnOnce(&[f64]) -> Result<Vec<T>, ReferenceError>,
) -> Result<Vec<T>, ReferenceError> {
    let mut order: Vec<usize> = (0..times.len()).collect();
    order.sort_by(|&a, &b| times[a].total_cmp(&times[b]));
    let sorted: Vec<f64> = order.iter().map(|&i| times[i]).collect();
    let mut out: Vec<Option<T>> = (0..times.len()).map(|_| None).collect();
    for (i, x) in order.into_iter().zip(f(&sorted)?) {
        out[i] = Some(x);
    }
    Ok(out.into_iter().flatten().collect())
}

/// The model-E reference from a run and, for a Richardson pair, the run `ratio` times
/// coarser: the aligned extrapolation when the two runs' events match, else the run alone
/// (rows at its own events). Rows at `given` when given, else the case's rows at the
/// delivered tightenings.
pub(crate) fn deliver(
    model: &ExpandModel,
    case: &Case,
    run: &ExpandRun,
    coarse: Option<(&ExpandRun, f64)>,
    given: Option<GivenRows>,
) -> Result<Delivered, ReferenceError> {
    let own_rows = |events: &[StopEvent]| {
        let tightenings: Vec<f64> = events
            .iter()
            .filter(|e| e.tightening)
            .map(|e| e.t_s)
            .collect();
        let mut rows = rows(case, &model.release_s, &tightenings, run.dt_s);
        // A run that starts later (a flight's deployment) has the rows from its start.
        let tol = Clock::new(run.dt_s).tol_at(model.start_s);
        rows.retain(|&t| t >= model.start_s - tol);
        rows
    };
    // (evaluation instants, the rows' instants)
    let times = |events: &[StopEvent]| match &given {
        Some(g) => (evaluation_times(g, events), g.times_s.to_vec()),
        None => {
            let t = own_rows(events);
            (t.clone(), t)
        }
    };
    let retime = |mut samples: Vec<Sample>, rows: &[f64]| {
        for (s, &t) in samples.iter_mut().zip(rows) {
            s.t_s = t;
        }
        samples
    };
    if let Some((coarse, ratio)) = coarse
        && let Some(al) = align(model, run, coarse, ratio)
    {
        let (at, rows_s) = times(&al.events);
        let samples = in_order(&at, |t| extrapolate(model, run, coarse, ratio, &al, t))?;
        return Ok(Delivered {
            samples: retime(samples, &rows_s),
            events: al.events,
            pulses: al.pulses,
            extrapolated: true,
            step_loads: Vec::new(),
        });
    }
    let (at, rows_s) = times(&run.events);
    let points = in_order(&at, |t| run.sample(t))?;
    let step_loads = points.iter().filter_map(|p| p.step).collect();
    Ok(Delivered {
        samples: points_to_samples(model, &rows_s, points),
        events: run.events.clone(),
        pulses: run.pulses.clone(),
        extrapolated: false,
        step_loads,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expand::run;
    use spinsat_scenario::Scenario;

    fn model() -> (Case, ExpandModel) {
        let scenario = Scenario::paper();
        let mut case = scenario.case("expand-te0.01").unwrap().clone();
        case.end_s = 0.114;
        let m = ExpandModel::new(&scenario, &case);
        (case, m)
    }

    #[test]
    fn the_time_maps_align_every_event_and_stay_consistent() {
        let (_, m) = model();
        let (fine, _) = run(&m, 1e-5, 100, 0.114, &[], &|_| {}).unwrap();
        let (coarse, _) = run(&m, 1e-4, 100, 0.114, &[], &|_| {}).unwrap();
        let al = align(&m, &fine, &coarse, 10.0).expect("the pair matches");
        assert!(al.tightenings().len() >= 3, "{:?}", al.events);
        // Every extrapolated event maps onto each run's own event, exactly.
        for (k, e) in (1..=m.n).flat_map(|k| {
            let f: Vec<_> = fine.events.iter().filter(move |e| e.ips == k).collect();
            let c: Vec<_> = coarse.events.iter().filter(move |e| e.ips == k).collect();
            f.into_iter().zip(c).map(move |x| (k, x))
        }) {
            let t = combine(e.0.t_s, e.1.t_s, 10.0);
            assert_eq!(al.map(t, Run::Fine), e.0.t_s, "IPS {k}");
            assert_eq!(al.map(t, Run::Coarse), e.1.t_s, "IPS {k}");
            // Just after it the regime is the event's, just before the one before.
            let taut = |t: f64| al.flags(t).taut[k - 1];
            assert!(taut(t) == e.0.tightening && taut(t - 1e-9) != e.0.tightening);
        }
        // Between nodes: monotone, and r·s_fine − s_coarse = 0 (the shifts cancel).
        let mut last = (-1.0, -1.0);
        for i in 0..=11_400 {
            let t = i as f64 * 1e-5;
            let (f, c) = (al.map(t, Run::Fine), al.map(t, Run::Coarse));
            assert!(f > last.0 && c > last.1, "monotone at {t}");
            last = (f, c);
            assert!((10.0 * (f - t) - (c - t)).abs() < 1e-14, "at {t}: {f} {c}");
            for &r in &m.release_s {
                if (t - r).abs() < 1e-12 {
                    assert!(f == t && c == t, "releases are exact in both runs");
                }
            }
        }
    }

    #[test]
    fn rows_at_the_given_tightenings_take_each_ones_own() {
        let ev = |ips: usize, t_s: f64, tightening: bool| StopEvent {
            ips,
            t_s,
            tightening,
            tension_n: 1.0,
        };
        let times = [0.0, 0.1, 0.10000001, 0.2, 0.3, 0.31, 0.4];
        let given = [
            ev(1, 0.1, true),
            ev(1, 0.2, false),
            ev(2, 0.3, true),
            ev(1, 0.4, true),
        ];
        let own = [
            ev(2, 0.3000002, true),
            ev(1, 0.0999999, true),
            ev(1, 0.2000003, false),
        ];
        let g = GivenRows {
            times_s: &times,
            events: &given,
        };
        // Tightenings matched per IPS in order (IPS 1's second has no match here); a
        // slackening's row, like every other row, is taken at its instant.
        assert_eq!(
            evaluation_times(&g, &own),
            vec![0.0, 0.0999999, 0.10000001, 0.2, 0.3000002, 0.31, 0.4]
        );
    }
}
