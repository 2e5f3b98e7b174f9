//! The pulse lines of model E: the stop pulses of both files, matched per IPS, their
//! onsets, impulses and peaks, and the loads outside the pulse windows.

use nalgebra::Vector3;
use spinsat_scenario::{Case, Scenario};

use super::{Bars, Line, MIN_PULSE_ROWS, Measure, line, missing};
use crate::error::CompareError;
use crate::events::{PULSE_DECAY_TIMES, Pulse, tie_histories};
use crate::identity::Subject;
use crate::metrics::ratio;
use crate::series::{Series, difference, on_common_grid};

/// The stop pulses of one file from its own rows: None when it holds no IPS states (the
/// ties are recomputed from them), an error when it resolves a pulse by fewer than
/// [`MIN_PULSE_ROWS`] rows.
pub(super) fn pulses_of(
    scenario: &Scenario,
    case: &Case,
    s: &Subject<'_>,
) -> Result<Option<Vec<Pulse>>, CompareError> {
    if !s.has_ips_states() {
        return Ok(None);
    }
    let mut all: Vec<Pulse> = tie_histories(scenario, case, s.traj)?
        .into_iter()
        .flat_map(|h| h.pulses)
        .collect();
    all.sort_by(|a, b| a.ips.cmp(&b.ips).then(a.index.cmp(&b.index)));
    let t = s.traj.times_s();
    for p in &all {
        let end = p.t_stop_s;
        let rows = t.iter().filter(|&&x| x >= p.t_onset_s && x <= end).count();
        if rows < MIN_PULSE_ROWS {
            return Err(CompareError::CannotJudge {
                measure: "the stop pulses".into(),
                reason: format!(
                    "{} resolves pulse {} of ips{} ([{}, {}] s) by {rows} row(s); at least {MIN_PULSE_ROWS} are needed (write extra rows after each tightening, docs/format.md)",
                    s.name,
                    p.index,
                    p.ips,
                    crate::fmt_trim(p.t_onset_s, 7),
                    crate::fmt_trim(end, 7)
                ),
            });
        }
    }
    Ok(Some(all))
}

pub(super) fn pulse_lines(subject: &[Pulse], reference: &[Pulse], bars: &Bars) -> Vec<Line> {
    let count = |v: &[Pulse], k: usize| v.iter().filter(|p| p.ips == k).count();
    let n_ips = subject
        .iter()
        .chain(reference)
        .map(|p| p.ips)
        .max()
        .unwrap_or(0);
    let mut diff = 0usize;
    let mut per = Vec::new();
    for k in 1..=n_ips {
        let (a, b) = (count(subject, k), count(reference, k));
        diff += a.abs_diff(b);
        if a != b {
            per.push(format!("ips{k}: {a} against {b}"));
        }
    }
    let mut lines = vec![line(
        Measure::PulseCount,
        diff as f64,
        bars,
        if per.is_empty() {
            format!("{} pulses in each", reference.len())
        } else {
            format!(
                "{} against {} ({})",
                subject.len(),
                reference.len(),
                per.join(", ")
            )
        },
    )];
    let pairs: Vec<(&Pulse, &Pulse)> = reference
        .iter()
        .filter_map(|r| {
            subject
                .iter()
                .find(|s| s.ips == r.ips && s.index == r.index)
                .map(|s| (s, r))
        })
        .collect();
    let worst = |f: &dyn Fn(&Pulse, &Pulse) -> f64| -> (f64, String) {
        let mut best = (0.0, String::new());
        for (s, r) in &pairs {
            let x = f(s, r);
            if x > best.0 || best.1.is_empty() {
                best = (
                    x,
                    format!(
                        "worst: pulse {} of ips{} (onset {} s)",
                        r.index,
                        r.ips,
                        crate::fmt_trim(r.t_onset_s, 7)
                    ),
                );
            }
        }
        best
    };
    for (m, f) in [
        (
            Measure::PulseOnset,
            (&|s: &Pulse, r: &Pulse| (s.t_onset_s - r.t_onset_s).abs())
                as &dyn Fn(&Pulse, &Pulse) -> f64,
        ),
        (Measure::PulseImpulse, &|s: &Pulse, r: &Pulse| {
            ratio((s.impulse_n_s - r.impulse_n_s).abs(), r.impulse_n_s.abs())
        }),
        (Measure::PulsePeak, &|s: &Pulse, r: &Pulse| {
            ratio((s.peak_n - r.peak_n).abs(), r.peak_n.abs())
        }),
    ] {
        if pairs.is_empty() {
            lines.push(missing(m, "no pulse in common".into()));
        } else {
            let (x, d) = worst(f);
            lines.push(line(m, x, bars, d));
        }
    }
    lines
}

/// The time windows of the pulses of both files, merged: from the earlier onset less two
/// event steps to the later of its end and [`PULSE_DECAY_TIMES`] stop time constants after
/// its onset (the tension transient of a bounce outlives the bounce), plus two event
/// steps.
pub(super) fn pulse_windows(
    subject: &[Pulse],
    reference: &[Pulse],
    tau_s: f64,
    h_s: f64,
) -> Vec<(f64, f64)> {
    let mut w: Vec<(f64, f64)> = subject
        .iter()
        .chain(reference)
        .map(|p| {
            (
                p.t_onset_s - 2.0 * h_s,
                p.t_stop_s.max(p.t_onset_s + PULSE_DECAY_TIMES * tau_s) + 2.0 * h_s,
            )
        })
        .collect();
    w.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut merged: Vec<(f64, f64)> = Vec::new();
    for (a, b) in w {
        match merged.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => merged.push((a, b)),
        }
    }
    merged
}

/// NRMSE of `model` against `reference` over their span minus `windows` (on the rows
/// between the windows), and the time left out.
pub(super) fn nrmse_outside(
    model: &Series<Vector3<f64>>,
    reference: &Series<Vector3<f64>>,
    windows: &[(f64, f64)],
) -> Result<(f64, f64), CompareError> {
    let (m, r) = on_common_grid(model, reference)?;
    let d = difference(&m, &r)?;
    let (t0, t1) = (r.start_s(), r.end_s());
    let mut gaps = Vec::new();
    let mut at = t0;
    for &(a, b) in windows {
        let (a, b) = (a.max(t0), b.min(t1));
        if b <= a {
            continue;
        }
        if a > at {
            gaps.push((at, a));
        }
        at = at.max(b);
    }
    if t1 > at {
        gaps.push((at, t1));
    }
    // Only the rows inside each gap: a value interpolated at a window's edge would carry
    // the difference inside the pulse out of it (across a base step of the coarser file).
    let (mut num, mut den, mut spanned) = (0.0, 0.0, 0.0);
    for (a, b) in gaps {
        if let (Some(dg), Some(rg)) = (d.samples_within(a, b), r.samples_within(a, b)) {
            num += dg.integral_norm_sq();
            den += rg.integral_norm_sq();
            spanned += rg.duration_s();
        }
    }
    Ok((ratio(num.sqrt(), den.sqrt()), (t1 - t0) - spanned))
}
