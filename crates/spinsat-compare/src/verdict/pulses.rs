//! The pulse lines of model E: the stop pulses of both files, paired per IPS by onset, their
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

/// The pulses of both files paired by time, per IPS: a subject pulse and a reference pulse
/// of the same IPS are a pair when each is the other's nearest by onset. A pulse one file
/// resolves and the other does not (a grazing re-tightening after a bounce) is then left
/// unpaired, and every other pulse still meets its own twin — paired by their numbers, one
/// extra pulse early in a train would pair every later pulse with its neighbour. A pulse
/// late by less than half the spacing of its train stays paired and fails on its onset.
pub(super) fn matched<'p>(
    subject: &'p [Pulse],
    reference: &'p [Pulse],
) -> Vec<(&'p Pulse, &'p Pulse)> {
    let nearest = |p: &Pulse, among: &'p [Pulse]| -> Option<&'p Pulse> {
        among.iter().filter(|q| q.ips == p.ips).min_by(|a, b| {
            (a.t_onset_s - p.t_onset_s)
                .abs()
                .total_cmp(&(b.t_onset_s - p.t_onset_s).abs())
        })
    };
    reference
        .iter()
        .filter_map(|r| {
            let s = nearest(r, subject)?;
            let back = nearest(s, reference)?;
            std::ptr::eq(back, r).then_some((s, r))
        })
        .collect()
}

pub(super) fn pulse_lines(subject: &[Pulse], reference: &[Pulse], bars: &Bars) -> Vec<Line> {
    let pairs = matched(subject, reference);
    let in_pairs = |p: &Pulse| {
        pairs
            .iter()
            .any(|(s, r)| std::ptr::eq(*s, p) || std::ptr::eq(*r, p))
    };
    let alone: Vec<String> = [(subject, "subject"), (reference, "reference")]
        .into_iter()
        .flat_map(|(v, who)| {
            v.iter().filter(|p| !in_pairs(p)).map(move |p| {
                format!(
                    "ips{} pulse {} at {} s in the {who} only",
                    p.ips,
                    p.index,
                    crate::fmt_trim(p.t_onset_s, 7)
                )
            })
        })
        .collect();
    const LISTED: usize = 6;
    let mut lines = vec![line(
        Measure::PulseCount,
        alone.len() as f64,
        bars,
        if alone.is_empty() {
            format!("{} pulses in each, paired by onset", reference.len())
        } else {
            format!(
                "{} against {} pulses, {} paired by onset; {}{}",
                subject.len(),
                reference.len(),
                pairs.len(),
                alone[..alone.len().min(LISTED)].join(", "),
                if alone.len() > LISTED {
                    format!(" and {} more", alone.len() - LISTED)
                } else {
                    String::new()
                }
            )
        },
    )];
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

#[cfg(test)]
mod tests {
    //! The pulse lines on pulse lists made by hand, where the right pairing is known by
    //! construction: the subject's pulses are the reference's shifted by a known onset
    //! error, with one grazing re-tightening the reference does not resolve.

    use super::*;
    use crate::verdict::Status;

    fn pulse(ips: usize, index: usize, t_onset_s: f64, impulse_n_s: f64) -> Pulse {
        Pulse {
            ips,
            index,
            t_onset_s,
            t_end_s: Some(t_onset_s + 3e-4),
            t_stop_s: t_onset_s + 3e-4,
            jump: true,
            onset_rate_m_s: 1.0,
            peak_n: 1e4 * impulse_n_s,
            t_peak_s: t_onset_s + 1e-4,
            impulse_n_s,
            reported_fd_peak_n: 1e4 * impulse_n_s,
        }
    }

    /// Each file's pulses renumbered per IPS in time order, as `tie_histories` numbers them.
    fn numbered(mut v: Vec<Pulse>) -> Vec<Pulse> {
        v.sort_by(|a, b| a.ips.cmp(&b.ips).then(a.t_onset_s.total_cmp(&b.t_onset_s)));
        let mut k = (0, 0);
        for p in &mut v {
            k = if p.ips == k.0 {
                (k.0, k.1 + 1)
            } else {
                (p.ips, 1)
            };
            p.index = k.1;
        }
        v
    }

    /// Three tightenings of ips1 and two of ips2 in the reference.
    fn reference() -> Vec<Pulse> {
        numbered(vec![
            pulse(1, 0, 1.500, 2.0),
            pulse(1, 0, 1.520, 1.0),
            pulse(1, 0, 1.535, 0.5),
            pulse(2, 0, 1.560, 2.0),
            pulse(2, 0, 1.580, 1.0),
        ])
    }

    /// The reference's pulses `dt_s` later, with the same impulses, and one more small
    /// pulse of ips1 at 1.505 s (a grazing re-tightening after the first bounce).
    fn subject(dt_s: f64) -> Vec<Pulse> {
        let mut v: Vec<Pulse> = reference()
            .into_iter()
            .map(|p| pulse(p.ips, 0, p.t_onset_s + dt_s, p.impulse_n_s))
            .collect();
        v.push(pulse(1, 0, 1.505, 1e-3));
        numbered(v)
    }

    fn status(lines: &[Line], m: Measure) -> (Status, Option<f64>, String) {
        let l = lines.iter().find(|l| l.measure == m).unwrap();
        (l.status, l.value, l.detail.clone())
    }

    /// With one unmatched pulse allowed, the right model (onsets 1e-8 s off) passes: the
    /// pulses are paired by time, so the extra pulse is the one unmatched and every other
    /// pulse meets its own twin. Paired by their numbers, ips1's 2nd pulse (1.505 s) would
    /// meet the reference's 2nd (1.520 s): an onset difference of 15 ms and impulses 1000×
    /// apart.
    #[test]
    fn closed_form_pulses_matched_by_time() {
        let mut bars = Bars::default_for(spinsat_scenario::ModelKind::Expand);
        bars.set(Measure::PulseCount, 1.0).unwrap();
        let lines = pulse_lines(&subject(1e-8), &reference(), &bars);
        let (s, v, d) = status(&lines, Measure::PulseOnset);
        assert_eq!(s, Status::Pass, "{v:?} {d}");
        assert!((v.unwrap() - 1e-8).abs() <= 1e-12, "{v:?}");
        let (s, v, d) = status(&lines, Measure::PulseCount);
        assert_eq!((s, v), (Status::Pass, Some(1.0)), "{d}");
        assert!(d.contains("ips1") && d.contains("1.505"), "{d}");
        for m in [Measure::PulseImpulse, Measure::PulsePeak] {
            let (s, v, d) = status(&lines, m);
            assert_eq!((s, v), (Status::Pass, Some(0.0)), "{m:?}: {d}");
        }
        // The default bars allow no unmatched pulse: the count fails, the rest pass.
        let lines = pulse_lines(
            &subject(1e-8),
            &reference(),
            &Bars::default_for(spinsat_scenario::ModelKind::Expand),
        );
        assert_eq!(status(&lines, Measure::PulseCount).0, Status::Fail);
        assert_eq!(status(&lines, Measure::PulseOnset).0, Status::Pass);
    }

    /// A wrong model whose pulses come 2e-4 s late (more than the 1e-7 s bar, less than
    /// half the spacing of the pulses) still has each pulse paired with its twin, and
    /// fails on the onset, naming the pulse.
    #[test]
    fn closed_form_late_pulses_fail_on_onset() {
        let mut bars = Bars::default_for(spinsat_scenario::ModelKind::Expand);
        bars.set(Measure::PulseCount, 1.0).unwrap();
        let lines = pulse_lines(&subject(2e-4), &reference(), &bars);
        let (s, v, d) = status(&lines, Measure::PulseOnset);
        assert_eq!(s, Status::Fail, "{d}");
        assert!((v.unwrap() - 2e-4).abs() <= 1e-12, "{v:?}");
        assert!(d.contains("pulse"), "{d}");
        assert_eq!(status(&lines, Measure::PulseCount).1, Some(1.0));
    }

    /// A pulse the subject misses in the middle of a train leaves every later pulse
    /// paired with its own twin, the missing one named.
    #[test]
    fn closed_form_missing_pulse_named() {
        let mut s: Vec<Pulse> = reference();
        s.retain(|p| !(p.ips == 1 && p.index == 2));
        let s = numbered(s);
        let lines = pulse_lines(
            &s,
            &reference(),
            &Bars::default_for(spinsat_scenario::ModelKind::Expand),
        );
        let (st, v, d) = status(&lines, Measure::PulseCount);
        assert_eq!((st, v), (Status::Fail, Some(1.0)), "{d}");
        assert!(d.contains("1.52"), "{d}");
        assert_eq!(status(&lines, Measure::PulseOnset).1, Some(0.0));
        assert_eq!(status(&lines, Measure::PulseImpulse).1, Some(0.0));
    }

    /// A file that misses one of the reference's pulses and has one the reference has not
    /// — ips1's 1.520 s pulse gone, one at 1.545 s instead, so that each IPS has as many
    /// pulses as in the reference — fails on the unpaired pulses, naming both; the pulses
    /// both have stay paired with their twins (onsets and impulses equal). Counting pulses
    /// per IPS would see three against three and pass, and pairing them by their numbers
    /// would compare the reference's 1.520 s pulse with the file's 1.535 s one.
    #[test]
    fn closed_form_one_pulse_removed_and_one_added_fails_naming_both() {
        let mut s: Vec<Pulse> = reference();
        s.retain(|p| !(p.ips == 1 && p.index == 2));
        s.push(pulse(1, 0, 1.545, 0.25));
        let s = numbered(s);
        let count = |v: &[Pulse]| v.iter().filter(|p| p.ips == 1).count();
        assert_eq!(count(&s), count(&reference()));
        let lines = pulse_lines(
            &s,
            &reference(),
            &Bars::default_for(spinsat_scenario::ModelKind::Expand),
        );
        let (st, v, d) = status(&lines, Measure::PulseCount);
        assert_eq!((st, v), (Status::Fail, Some(2.0)), "{d}");
        assert!(
            d.contains("ips1 pulse 2 at 1.52 s in the reference only")
                && d.contains("ips1 pulse 3 at 1.545 s in the subject only"),
            "{d}"
        );
        for m in [
            Measure::PulseOnset,
            Measure::PulseImpulse,
            Measure::PulsePeak,
        ] {
            let (st, v, d) = status(&lines, m);
            assert_eq!((st, v), (Status::Pass, Some(0.0)), "{m:?}: {d}");
        }
    }
}
