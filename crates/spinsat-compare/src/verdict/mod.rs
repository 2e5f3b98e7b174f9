//! The verdict: does a trajectory agree with the reference? One table per comparison,
//! each line a measure with its value, its bar and pass or FAIL — the same code path for
//! `spinsat compare`, the gate tests and the report.
//!
//! # What is measured, per model kind
//! * **Model U** (smooth loads): the vector NRMSE of e_ω (the satellite's rate deviation
//!   from free flight — the 10 rad/s spin itself would hide every error), of F_d and of
//!   M_d, and the largest hinge-angle difference max |Δα|.
//! * **Model E** (stiff, switching stop): the vector NRMSE of e_ω; per stop pulse (each
//!   tightening of each tie, detected from the tie stretch recomputed from the body
//!   states) the onset difference, and the relative differences of its impulse ∫T dt and
//!   its peak tension; the pulse count; and the NRMSE of F_d and M_d *outside* the pulse
//!   windows. Inside a pulse the loads jump by c_stop·δ̇ ≈ 1.5e5 N within the located
//!   onset, so a pointwise NRMSE across a pulse measures the onset shift (it grows like the
//!   square root of shift over pulse width), not the agreement: the whole-trace F_d and M_d
//!   NRMSE are shown, not judged.
//!
//! # On which rows
//! Both trajectories are compared on the rows of the *coarser* one (the fewer rows inside
//! the common window), the other interpolated there — linearly for states, and for the
//! loads with the jumps at releases and tightenings held (see [`crate::Loads`]). So a right
//! model passes against a thinned golden (no interpolation of the golden's sparse rows
//! onto the model's dense grid), and a coarse model file is not penalised for the rows it
//! does not have. Pulses are measured on each file's own rows and need at least
//! [`MIN_PULSE_ROWS`] rows inside every pulse.
//!
//! # Bars
//! [`Bars::default_for`] gives the bars of each model kind, with their reasons; any bar
//! can be replaced ([`Bars::set`]). A measure that needs columns a file does not hold (a
//! minimal file: t, the satellite's state, F_d, M_d) is listed as not computed, with why,
//! and does not fail the verdict.

mod bars;
mod flight;
mod pulses;
mod render;

use nalgebra::Vector3;
use serde::Serialize;
use spinsat_scenario::{Case, ModelKind, Scenario, Trajectory};

use crate::deviation::{Deviations, deviations_on};
use crate::error::CompareError;
use crate::events::{AngleSource, Pulse, hinge_angles};
use crate::identity::{Subject, check_identity};
use crate::metrics::{Loads, Table, deviation_table_of, disturbance_table_of, ratio, vector_nrmse};
use crate::resample::validate;
use crate::series::{Series, difference};

use pulses::{nrmse_outside, pulse_lines, pulse_windows, pulses_of};

pub use bars::{Bars, Measure};
use flight::not_a_flight;
pub use flight::{FlightSubject, flight_lines};

/// A pulse must be resolved by at least this many rows of a file, from its onset to its
/// end ([`Pulse::t_stop_s`]).
pub const MIN_PULSE_ROWS: usize = 10;

/// Whether a line passed, failed, is only shown, or could not be computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    /// Within its bar.
    Pass,
    /// Over its bar.
    Fail,
    /// Shown for information, not judged.
    Shown,
    /// Not computed: the files do not hold what it needs (the detail says what).
    NotComputed,
}

/// One line of the verdict table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Line {
    /// The measure.
    pub measure: Measure,
    /// Its value (None when not computed).
    pub value: Option<f64>,
    /// Its bar (None when shown only or not computed).
    pub bar: Option<f64>,
    /// The outcome.
    pub status: Status,
    /// Where the worst case is, or why the measure was not computed.
    pub detail: String,
}

/// The verdict of one comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VerdictTable {
    /// The case.
    pub case: String,
    /// The case's model.
    #[serde(serialize_with = "model_name")]
    pub model: ModelKind,
    /// Name of the trajectory under test.
    pub subject: String,
    /// Name of the reference.
    pub reference: String,
    /// Which rows the comparison used.
    pub grid: String,
    /// The lines, in a fixed order per model kind.
    pub lines: Vec<Line>,
    /// Identity checks the files' columns did not allow, with why.
    pub not_checked: Vec<String>,
}

fn model_name<S: serde::Serializer>(m: &ModelKind, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(m.as_str())
}

impl VerdictTable {
    /// No judged line over its bar.
    pub fn passed(&self) -> bool {
        self.lines.iter().all(|l| l.status != Status::Fail)
    }

    /// The lines over their bars.
    pub fn failures(&self) -> impl Iterator<Item = &Line> {
        self.lines.iter().filter(|l| l.status == Status::Fail)
    }

    /// The line of `measure`, if the table has one.
    pub fn line(&self, measure: Measure) -> Option<&Line> {
        self.lines.iter().find(|l| l.measure == measure)
    }

    /// The value of `measure`, if computed.
    pub fn value(&self, measure: Measure) -> Option<f64> {
        self.line(measure).and_then(|l| l.value)
    }
}

pub(super) fn line(measure: Measure, value: f64, bars: &Bars, detail: String) -> Line {
    let bar = bars.get(measure);
    let status = match bar {
        Some(b) if value <= b => Status::Pass,
        Some(_) => Status::Fail,
        None => Status::Shown,
    };
    Line {
        measure,
        value: Some(value),
        bar,
        status,
        detail,
    }
}

pub(super) fn missing(measure: Measure, why: String) -> Line {
    Line {
        measure,
        value: None,
        bar: None,
        status: Status::NotComputed,
        detail: why,
    }
}

/// Judge `subject` against `reference` in `case` (see the module docs). `free_flight` is
/// the case's free-flight run (every IPS locked), the baseline of e_ω. Both trajectories
/// must belong to the case ([`check_identity`]); a measure whose inputs are too coarse is
/// [`CompareError::CannotJudge`].
pub fn judge(
    scenario: &Scenario,
    case: &Case,
    subject: &Subject<'_>,
    reference: &Subject<'_>,
    free_flight: &Trajectory,
    bars: &Bars,
) -> Result<VerdictTable, CompareError> {
    Comparison::new(scenario, case, subject, reference, free_flight)?.verdict(bars)
}

/// Judge flight `subject` against flight `reference` ([`judge`] on their trajectories, then
/// the flight's own lines, [`flight_lines`], θ and the spin rate outside the stop pulses'
/// windows of model E, [`Comparison::pulse_windows`]). `free_flight` is the flight case's
/// free-flight run. A case without a flight plan is refused.
pub fn judge_flight(
    scenario: &Scenario,
    case: &Case,
    subject: &FlightSubject<'_>,
    reference: &FlightSubject<'_>,
    free_flight: &Trajectory,
    bars: &Bars,
) -> Result<VerdictTable, CompareError> {
    if case.flight.is_none() {
        return Err(not_a_flight(case));
    }
    let cmp = Comparison::new(
        scenario,
        case,
        &Subject::with_columns(subject.name, &subject.flight.trajectory, subject.columns),
        &Subject::with_columns(
            reference.name,
            &reference.flight.trajectory,
            reference.columns,
        ),
        free_flight,
    )?;
    let mut v = cmp.verdict(bars)?;
    v.lines.extend(flight_lines(
        scenario,
        case,
        subject,
        reference,
        &cmp.pulse_windows(),
        bars,
    )?);
    Ok(v)
}

/// Two trajectories of one case brought onto the rows they are compared on (see the
/// module docs): the verdict and the Table-2-style tables come from it.
pub struct Comparison<'a> {
    scenario: &'a Scenario,
    case: &'a Case,
    subject: Subject<'a>,
    reference: Subject<'a>,
    grid_note: String,
    not_checked: Vec<String>,
    /// Model E: the pulses of each file (None: it holds no IPS states).
    pulses: [Option<Vec<Pulse>>; 2],
    /// Model E: a file resolves a pulse too coarsely to be judged.
    too_coarse: Option<CompareError>,
    dev: [Deviations; 2],
    fd: [Series<Vector3<f64>>; 2],
    md: [Series<Vector3<f64>>; 2],
    /// Each file's loads on its own rows (the whole-trace NRMSE of model E is taken on
    /// the union of both, where each jump stays where its file has it).
    loads: [Loads; 2],
    grid: Vec<f64>,
}

impl<'a> Comparison<'a> {
    /// Check both trajectories' identity, choose the rows, and resample.
    pub fn new(
        scenario: &'a Scenario,
        case: &'a Case,
        subject: &Subject<'a>,
        reference: &Subject<'a>,
        free_flight: &Trajectory,
    ) -> Result<Comparison<'a>, CompareError> {
        let mut not_checked = Vec::new();
        for s in [subject, reference] {
            for (what, why) in check_identity(scenario, case, s)?.not_checked {
                not_checked.push(format!("{what} of {}: {why}", s.name));
            }
        }
        validate(free_flight, "free flight")?;
        let span = |t: &Trajectory| (t.samples[0].t_s, t.samples[t.samples.len() - 1].t_s);
        let spans = [span(subject.traj), span(reference.traj), span(free_flight)];
        let t0 = spans.iter().map(|s| s.0).fold(f64::NEG_INFINITY, f64::max);
        let t1 = spans.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
        let rows_in = |t: &Trajectory| -> Vec<f64> {
            t.samples
                .iter()
                .map(|s| s.t_s)
                .filter(|&x| x >= t0 && x <= t1)
                .collect()
        };
        let (rs, rr) = (rows_in(subject.traj), rows_in(reference.traj));
        let (grid, on) = if rs.len() < rr.len() {
            (rs, subject.name)
        } else {
            (rr, reference.name)
        };
        if grid.len() < 2 {
            return Err(CompareError::CannotJudge {
                measure: "anything".into(),
                reason: format!("{on} has {} row(s) in [{t0}, {t1}] s", grid.len()),
            });
        }
        let grid_note = format!(
            "the rows of {on} ({} rows in [{}, {}] s)",
            grid.len(),
            crate::fmt_trim(t0, 6),
            crate::fmt_trim(t1, 6)
        );
        let dev = [
            deviations_on(subject.traj, free_flight, &grid)?,
            deviations_on(reference.traj, free_flight, &grid)?,
        ];
        // Pulses (model E) from each file's own rows.
        let (mut pulses, mut too_coarse) = ([None, None], None);
        if case.model == ModelKind::Expand {
            for (slot, s) in pulses.iter_mut().zip([subject, reference]) {
                match pulses_of(scenario, case, s) {
                    Ok(p) => *slot = p,
                    Err(e) => too_coarse = Some(e),
                }
            }
        }
        // Each file's loads jump at the releases and at its own tightenings (a file without
        // IPS states at the other file's).
        let releases: Vec<f64> = case
            .release_times_s(scenario.ips.count)
            .into_iter()
            .filter(|t| t.is_finite())
            .collect();
        let breaks = |own: Option<&Vec<Pulse>>| -> Vec<f64> {
            let mut b = releases.clone();
            b.extend(
                own.into_iter()
                    .flatten()
                    .filter(|p| p.jump)
                    .map(|p| p.t_onset_s),
            );
            b.sort_by(f64::total_cmp);
            b.dedup();
            b
        };
        let (own_s, own_r) = (
            pulses[0].as_ref().or(pulses[1].as_ref()),
            pulses[1].as_ref().or(pulses[0].as_ref()),
        );
        // The other file's onsets snapped to this file's own rows (within half an event
        // step), where its jump is.
        let h_snap = 0.5 * case.event_step_s.unwrap_or(case.output_step_s);
        let snapped = |own: Option<&Vec<Pulse>>, traj: &Trajectory| -> Option<Vec<Pulse>> {
            let t = traj.times_s();
            own.map(|ps| {
                ps.iter()
                    .filter_map(|p| {
                        let i = t.partition_point(|&x| x < p.t_onset_s - h_snap);
                        t.get(i)
                            .filter(|&&x| (x - p.t_onset_s).abs() <= h_snap)
                            .map(|&x| Pulse { t_onset_s: x, ..*p })
                    })
                    .collect()
            })
        };
        let own_s = if pulses[0].is_some() {
            own_s.cloned()
        } else {
            snapped(own_s, subject.traj)
        };
        let own_r = if pulses[1].is_some() {
            own_r.cloned()
        } else {
            snapped(own_r, reference.traj)
        };
        let (own_s, own_r) = (own_s.as_ref(), own_r.as_ref());
        let loads = |s: &Subject<'_>, own: Option<&Vec<Pulse>>| -> Result<Loads, CompareError> {
            Loads::from_trajectory_named(s.traj, &breaks(own), s.name)
        };
        let (ls, lr) = (loads(subject, own_s)?, loads(reference, own_r)?);
        Ok(Comparison {
            scenario,
            case,
            subject: *subject,
            reference: *reference,
            grid_note,
            not_checked,
            pulses,
            too_coarse,
            dev,
            fd: [ls.fd_b0_n.resample(&grid)?, lr.fd_b0_n.resample(&grid)?],
            md: [ls.md_b0_n_m.resample(&grid)?, lr.md_b0_n_m.resample(&grid)?],
            loads: [ls, lr],
            grid,
        })
    }

    /// Table-2-style comparison of F_d and M_d on the comparison's rows.
    pub fn disturbance_table(&self) -> Result<Table, CompareError> {
        disturbance_table_of([&self.fd[0], &self.md[0]], [&self.fd[1], &self.md[1]])
    }

    /// Table-2-style comparison of the deviations from free flight on the comparison's
    /// rows.
    pub fn deviation_table(&self) -> Result<Table, CompareError> {
        deviation_table_of(&self.dev[0], &self.dev[1])
    }

    /// The rows compared on, s.
    pub fn grid_s(&self) -> &[f64] {
        &self.grid
    }

    /// Model E: the longest stop time constant of the case's IPS (the heaviest one's) and
    /// the event step, s.
    fn pulse_scales(&self) -> (f64, f64) {
        let s = self.scenario.for_case(self.case);
        let m_max = (0..s.ips.count)
            .map(|k| s.ips.mass_of(k))
            .fold(0.0, f64::max);
        let tau = (m_max / s.expand.stop_stiffness_n_per_m).sqrt();
        let h_e = self.case.event_step_s.unwrap_or(self.case.output_step_s);
        (tau, h_e)
    }

    /// Model E: the time windows of both files' stop pulses, merged (where the loads jump
    /// and the satellite's rate turns within a millisecond, so that a difference there
    /// measures the onset shift); empty for model U, or when neither file holds IPS states.
    pub fn pulse_windows(&self) -> Vec<(f64, f64)> {
        if self.case.model != ModelKind::Expand || self.pulses.iter().all(Option::is_none) {
            return Vec::new();
        }
        let (tau, h_e) = self.pulse_scales();
        pulse_windows(
            self.pulses[0].as_deref().unwrap_or(&[]),
            self.pulses[1].as_deref().unwrap_or(&[]),
            tau,
            h_e,
        )
    }

    /// The verdict table against `bars`.
    pub fn verdict(&self, bars: &Bars) -> Result<VerdictTable, CompareError> {
        let (subject, reference) = (&self.subject, &self.reference);
        let [fd_s, fd_r] = &self.fd;
        let [md_s, md_r] = &self.md;
        let mut lines = vec![line(
            Measure::EOmega,
            nrmse_or_inf(&self.dev[0].e_w_rad_s, &self.dev[1].e_w_rad_s)?,
            bars,
            String::new(),
        )];
        match self.case.model {
            ModelKind::Unfold => {
                lines.push(line(
                    Measure::Fd,
                    nrmse_or_inf(fd_s, fd_r)?,
                    bars,
                    String::new(),
                ));
                lines.push(line(
                    Measure::Md,
                    nrmse_or_inf(md_s, md_r)?,
                    bars,
                    String::new(),
                ));
                lines.push(hinge_line(subject, reference, &self.grid, bars)?);
            }
            ModelKind::Expand => {
                let (tau, h_e) = self.pulse_scales();
                if let Some(e) = &self.too_coarse {
                    return Err(e.clone());
                }
                let no_states = |i: usize| {
                    format!(
                        "{} holds no IPS states, from which the stop ties are recomputed",
                        [subject.name, reference.name][i]
                    )
                };
                match &self.pulses {
                    [Some(ps), Some(pr)] => lines.extend(pulse_lines(ps, pr, bars)),
                    [a, _] => {
                        let why = no_states(if a.is_none() { 0 } else { 1 });
                        for m in [
                            Measure::PulseCount,
                            Measure::PulseOnset,
                            Measure::PulseImpulse,
                            Measure::PulsePeak,
                        ] {
                            lines.push(missing(m, why.clone()));
                        }
                    }
                }
                // The loads outside the pulse windows of whichever files have them.
                let (ps, pr) = (
                    self.pulses[0].as_deref().unwrap_or(&[]),
                    self.pulses[1].as_deref().unwrap_or(&[]),
                );
                if self.pulses.iter().any(Option::is_some) {
                    let windows = pulse_windows(ps, pr, tau, h_e);
                    for (m, s, r) in [
                        (Measure::FdOutsidePulses, fd_s, fd_r),
                        (Measure::MdOutsidePulses, md_s, md_r),
                    ] {
                        let (x, covered) = nrmse_outside(s, r, &windows)?;
                        lines.push(line(
                            m,
                            x,
                            bars,
                            format!(
                                "{} pulse windows left out ({} s in all)",
                                windows.len(),
                                crate::fmt_sig(covered, 3)
                            ),
                        ));
                    }
                } else {
                    for m in [Measure::FdOutsidePulses, Measure::MdOutsidePulses] {
                        lines.push(missing(
                            m,
                            "neither file holds IPS states: the pulse windows are not known".into(),
                        ));
                    }
                }
                // On the union of both files' rows, each jump where its file has it.
                let shown =
                    "across the pulses, on both files' rows: measures the onset shift, not judged";
                let [ls, lr] = &self.loads;
                lines.push(line(
                    Measure::Fd,
                    nrmse_or_inf(&ls.fd_b0_n, &lr.fd_b0_n)?,
                    &Bars::none(),
                    shown.into(),
                ));
                lines.push(line(
                    Measure::Md,
                    nrmse_or_inf(&ls.md_b0_n_m, &lr.md_b0_n_m)?,
                    &Bars::none(),
                    shown.into(),
                ));
            }
        }
        Ok(VerdictTable {
            case: self.case.name.clone(),
            model: self.case.model,
            subject: subject.name.to_string(),
            reference: reference.name.to_string(),
            grid: self.grid_note.clone(),
            lines,
            not_checked: self.not_checked.clone(),
        })
    }
}

/// Vector NRMSE; a reference that is identically zero gives 0 against a zero model and ∞
/// otherwise (so a vanishing scale never hides a defect).
fn nrmse_or_inf(
    model: &Series<Vector3<f64>>,
    reference: &Series<Vector3<f64>>,
) -> Result<f64, CompareError> {
    match vector_nrmse(model, reference) {
        Ok(x) => Ok(x),
        Err(CompareError::ZeroReference { .. }) => {
            Ok(ratio(difference(model, reference)?.rms()?, 0.0))
        }
        Err(e) => Err(e),
    }
}

fn hinge_line(
    subject: &Subject<'_>,
    reference: &Subject<'_>,
    grid: &[f64],
    bars: &Bars,
) -> Result<Line, CompareError> {
    let angles = |s: &Subject<'_>| -> Result<Option<Vec<Series<f64>>>, CompareError> {
        let source = if s.columns.hinges > 0 {
            AngleSource::HingeColumns
        } else if s.has_ips_states() {
            AngleSource::BodyStates
        } else {
            return Ok(None);
        };
        let a = hinge_angles(s.traj, source)?;
        Ok(Some(
            a.iter()
                .map(|x| x.resample(grid))
                .collect::<Result<_, _>>()?,
        ))
    };
    let (Some(a), Some(b)) = (angles(subject)?, angles(reference)?) else {
        let who = if angles(subject)?.is_none() {
            subject.name
        } else {
            reference.name
        };
        return Ok(missing(
            Measure::HingeAngle,
            format!("{who} holds neither IPS states nor hinge columns"),
        ));
    };
    let mut worst = (0.0f64, 0, 0.0);
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        for ((t, u), v) in x.t_s().iter().zip(x.values()).zip(y.values()) {
            let d = (u - v).abs();
            if d > worst.0 {
                worst = (d, k + 1, *t);
            }
        }
    }
    Ok(line(
        Measure::HingeAngle,
        worst.0,
        bars,
        if worst.0 > 0.0 {
            format!("ips{} at t = {} s", worst.1, crate::fmt_trim(worst.2, 6))
        } else {
            String::new()
        },
    ))
}
