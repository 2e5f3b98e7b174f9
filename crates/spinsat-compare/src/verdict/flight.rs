//! The lines a whole flight adds to its verdict (docs/physics.md §11, §12): the nutation θ
//! and the spin rate of the composite on board through every stage, and each cover's CoM
//! velocity and angular rate once it has left.
//!
//! * **θ**: max |θ_s − θ_r| over the rows, rad, θ = ∠(spin principal axis, H) of the
//!   composite still on board, recomputed from each file's body states and the fixture
//!   ([`crate::asymmetry`]).
//! * **spin rate**: max |ω_s − ω_r| / max |ω_r| of the satellite's ω0·x̂.
//!
//!   Both over the rows outside the windows given (model E: its stop pulses' windows,
//!   where the satellite's rate turns within a fraction of a millisecond and a pointwise
//!   difference measures the onset shift, as the loads' NRMSE across the pulses does; the
//!   pulses are judged by their own lines).
//! * **cover velocity**: per cover, max ‖v_c,s − v_c,r‖ over the rows from one output step
//!   after its separation (the row at the instant holds the state after the impulse, and a
//!   coarser file's row before it would be interpolated across the jump), over the cover's
//!   separation speed ΔV_c; the worst cover is named.
//! * **cover rate**: per cover, max ‖ω_c,s − ω_c,r‖ over the same rows, over max ‖ω_c,r‖.
//!
//! Both files are compared on the rows of the coarser one, the other interpolated linearly.

use nalgebra::Vector3;
use spinsat_scenario::{BodyState, Case, Columns, FlightTrajectory, Scenario};

use super::{Bars, Line, Measure, line, missing};
use crate::asymmetry::asymmetry;
use crate::error::CompareError;
use crate::metrics::ratio;
use crate::series::Series;

/// A flight to judge: its name in messages and what it holds (a file may lack the covers'
/// columns, or the IPS states the composite needs).
#[derive(Clone, Copy, Debug)]
pub struct FlightSubject<'a> {
    /// How it is named in messages.
    pub name: &'a str,
    /// The flight.
    pub flight: &'a FlightTrajectory,
    /// What the file holds of the trajectory's columns (θ needs every IPS's state).
    pub columns: Columns,
}

impl<'a> FlightSubject<'a> {
    /// An in-memory flight: every column group its samples carry.
    pub fn new(name: &'a str, flight: &'a FlightTrajectory) -> FlightSubject<'a> {
        FlightSubject {
            name,
            flight,
            columns: Columns::of(&flight.trajectory),
        }
    }

    fn has_ips_states(&self) -> bool {
        self.columns.ips_states > 0
    }
}

fn series(t: &[f64], v: Vec<f64>) -> Result<Series<f64>, CompareError> {
    Series::new(t.to_vec(), v)
}

pub(super) fn not_a_flight(case: &Case) -> CompareError {
    CompareError::InvalidInput {
        what: format!("case `{}`", case.name),
        message: "is not a flight ([[flight]]): it has no covers, stages or separations to judge"
            .into(),
    }
}

/// The flight lines of `subject` against `reference` in flight `case` (see the module
/// docs), θ and the spin rate on the rows outside `windows` (sorted, s). A case without a
/// flight plan is refused; a file whose cover columns do not match the fixture's
/// `[[cover]]` count is refused naming it.
pub fn flight_lines(
    scenario: &Scenario,
    case: &Case,
    subject: &FlightSubject<'_>,
    reference: &FlightSubject<'_>,
    windows: &[(f64, f64)],
    bars: &Bars,
) -> Result<Vec<Line>, CompareError> {
    let Some(plan) = case.flight.as_ref() else {
        return Err(not_a_flight(case));
    };
    let n_cov = scenario.covers.len();
    for s in [subject, reference] {
        let found = s.flight.n_covers();
        if found != 0 && found != n_cov {
            return Err(CompareError::InvalidInput {
                what: s.name.to_string(),
                message: format!(
                    "holds the columns of {found} cover(s); the fixture declares {n_cov} [[cover]]"
                ),
            });
        }
    }
    // The rows of the coarser file inside the common span.
    let times = |f: &FlightTrajectory| f.trajectory.times_s();
    let (ts, tr) = (times(subject.flight), times(reference.flight));
    let t0 = ts[0].max(tr[0]);
    let t1 = ts[ts.len() - 1].min(tr[tr.len() - 1]);
    let inside =
        |t: &[f64]| -> Vec<f64> { t.iter().copied().filter(|&x| x >= t0 && x <= t1).collect() };
    let (gs, gr) = (inside(&ts), inside(&tr));
    let grid = if gs.len() < gr.len() { gs } else { gr };
    if grid.len() < 2 {
        return Err(CompareError::CannotJudge {
            measure: "the flight".into(),
            reason: format!("the files share {} row(s) in [{t0}, {t1}] s", grid.len()),
        });
    }
    let mut lines = Vec::new();

    // θ and the spin rate of the composite on board.
    if subject.has_ips_states()
        && reference.has_ips_states()
        && n_cov > 0
        && subject.flight.n_covers() == n_cov
        && reference.flight.n_covers() == n_cov
    {
        let of = |s: &FlightSubject<'_>| -> Result<(Series<f64>, Series<f64>), CompareError> {
            let a = asymmetry(scenario, case, &s.flight.trajectory, Some(&s.flight.covers))?;
            Ok((
                series(&a.t_s, a.nutation_rad)?.resample(&grid)?,
                series(&a.t_s, a.spin_rate_rad_s)?.resample(&grid)?,
            ))
        };
        let ((th_s, w_s), (th_r, w_r)) = (of(subject)?, of(reference)?);
        let outside = |t: f64| !windows.iter().any(|&(a, b)| t >= a && t <= b);
        let worst = |a: &Series<f64>, b: &Series<f64>| -> (f64, f64) {
            a.values()
                .iter()
                .zip(b.values())
                .zip(&grid)
                .filter(|(_, t)| outside(**t))
                .map(|((x, y), t)| ((x - y).abs(), *t))
                .fold((0.0, grid[0]), |m, x| if x.0 > m.0 { x } else { m })
        };
        let left_out = if windows.is_empty() {
            String::new()
        } else {
            format!(", {} pulse windows left out", windows.len())
        };
        let at = |t: f64| format!("at t = {} s{left_out}", crate::fmt_trim(t, 6));
        let (d, t) = worst(&th_s, &th_r);
        lines.push(line(Measure::Nutation, d, bars, at(t)));
        let scale = w_r.values().iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let (d, t) = worst(&w_s, &w_r);
        lines.push(line(Measure::SpinRate, ratio(d, scale), bars, at(t)));
    } else {
        let why = [subject, reference]
            .iter()
            .find(|s| !s.has_ips_states() || s.flight.n_covers() != n_cov)
            .map_or("the fixture declares no cover".to_string(), |s| {
                format!(
                    "{} holds {}: the composite on board is not known",
                    s.name,
                    if s.has_ips_states() {
                        "no cover columns"
                    } else {
                        "no IPS states"
                    }
                )
            });
        lines.push(missing(Measure::Nutation, why.clone()));
        lines.push(missing(Measure::SpinRate, why));
    }

    // Each cover once it has left.
    if n_cov > 0 && subject.flight.n_covers() == n_cov && reference.flight.n_covers() == n_cov {
        let cover = |f: &FlightTrajectory, c: usize, get: &dyn Fn(&BodyState) -> Vector3<f64>| {
            Series::new(
                f.trajectory.times_s(),
                f.covers.iter().map(|row| get(&row[c])).collect(),
            )
        };
        let (mut wv, mut ww) = ((0.0f64, String::new()), (0.0f64, String::new()));
        for c in 0..n_cov {
            let t_c = plan.separation_s[c];
            let rows: Vec<f64> = grid
                .iter()
                .copied()
                .filter(|&t| t >= t_c + case.output_step_s)
                .collect();
            if rows.is_empty() {
                continue;
            }
            let name = spinsat_scenario::cover_name(c);
            let dv = scenario.covers[c].separation_speed_m_s;
            let v = |f: &FlightTrajectory| cover(f, c, &|b: &BodyState| b.v_m_s)?.resample(&rows);
            let w = |f: &FlightTrajectory| cover(f, c, &|b: &BodyState| b.w_rad_s)?.resample(&rows);
            let (vs, vr) = (v(subject.flight)?, v(reference.flight)?);
            let (ws, wr) = (w(subject.flight)?, w(reference.flight)?);
            let dmax = |a: &Series<Vector3<f64>>, b: &Series<Vector3<f64>>| {
                a.values()
                    .iter()
                    .zip(b.values())
                    .map(|(x, y)| (x - y).norm())
                    .fold(0.0, f64::max)
            };
            let xv = ratio(dmax(&vs, &vr), dv);
            let scale = wr.values().iter().fold(0.0f64, |m, x| m.max(x.norm()));
            let xw = ratio(dmax(&ws, &wr), scale);
            let detail = |x: f64| {
                format!(
                    "worst: {name} (left at {} s), {x:.3e}",
                    crate::fmt_trim(t_c, 6)
                )
            };
            if xv >= wv.0 || wv.1.is_empty() {
                wv = (xv, detail(xv));
            }
            if xw >= ww.0 || ww.1.is_empty() {
                ww = (xw, detail(xw));
            }
        }
        for (m, (x, d)) in [(Measure::CoverVelocity, wv), (Measure::CoverRate, ww)] {
            if d.is_empty() {
                lines.push(missing(
                    m,
                    "no cover leaves inside the files' common span".into(),
                ));
            } else {
                lines.push(line(m, x, bars, d));
            }
        }
    } else {
        let why = if n_cov == 0 {
            "the fixture declares no cover".to_string()
        } else {
            let who = if subject.flight.n_covers() != n_cov {
                subject.name
            } else {
                reference.name
            };
            format!("{who} holds no cover columns")
        };
        lines.push(missing(Measure::CoverVelocity, why.clone()));
        lines.push(missing(Measure::CoverRate, why));
    }
    Ok(lines)
}
