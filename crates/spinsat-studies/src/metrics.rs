//! The per-run metrics every study records, computed while the rows stream past (no
//! trajectory is kept): peak ‖F_d‖ and ‖M_d‖, the impulses, the deployment duration, the
//! final spin rate, the residual nutation angle and the audit's ΔH.
//!
//! Every metric follows the definition of the whole-trajectory function in spinsat-compare
//! that a report or `spinsat compare` uses, so a study's numbers are the report's numbers:
//! * peaks: the largest ‖F_d‖, ‖M_d‖ over the rows (`spinsat_compare::load_peaks`);
//! * impulses: the jump-aware trapezoid of `spinsat_compare::impulses` on
//!   `Loads::from_case` — every release and every stop tightening at which δ crosses 0
//!   upward is a jump, snapped to a row within `EVENT_SNAP_S` or inserted between rows;
//! * duration: docs/physics.md §6 as `spinsat_compare::deployment_duration` (model U: α
//!   from the body states; model E: the onset of the final tightening);
//! * ΔH: `spinsat_compare::audit`'s max |H − H(0)| / |H(0)| about the system CoM, from the
//!   body states and the scenario's mass properties.
//!
//! The whole-trajectory functions keep every row; this accumulator keeps two. A test holds
//! both to the same numbers on every default case.

mod impulse;

use impulse::{Integrals, LoadRow};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use serde::Serialize;
use spinsat_compare::EVENT_SNAP_S;
use spinsat_compare::kinematics::{hinge_angle_rad, relative, tie_stretch, unit};
use spinsat_scenario::{Case, ModelKind, Sample, Scenario};

/// One per-run metric: its column name, unit and meaning.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct MetricDef {
    /// Column name in every table (`peak_fd_n`).
    pub key: &'static str,
    /// Short label for figures (`peak ‖F_d‖`).
    pub label: &'static str,
    /// Unit (`N`).
    pub unit: &'static str,
    /// What it is, in one line.
    pub meaning: &'static str,
}

/// The metrics, in table order.
pub const METRICS: [MetricDef; 10] = [
    MetricDef {
        key: "peak_fd_n",
        label: "peak ‖F_d‖",
        unit: "N",
        meaning: "largest ‖F_d‖ over the rows (disturbance force on the satellite, B0)",
    },
    MetricDef {
        key: "peak_md_n_m",
        label: "peak ‖M_d‖",
        unit: "N·m",
        meaning: "largest ‖M_d‖ over the rows (disturbance torque about the satellite CoM, B0)",
    },
    MetricDef {
        key: "impulse_n_s",
        label: "‖∫F_d dt‖",
        unit: "N·s",
        meaning: "norm of the impulse ∫F_d dt, components in B0 (the paper's figure)",
    },
    MetricDef {
        key: "angular_impulse_n_m_s",
        label: "‖∫M_d dt‖",
        unit: "N·m·s",
        meaning: "norm of the angular impulse ∫M_d dt, components in B0 (the paper's figure)",
    },
    MetricDef {
        key: "impulse_inertial_n_s",
        label: "‖∫R0·F_d dt‖",
        unit: "N·s",
        meaning: "norm of ∫R0·F_d dt in N, the satellite's momentum change m0·Δv0",
    },
    MetricDef {
        key: "angular_impulse_inertial_n_m_s",
        label: "‖∫R0·M_d dt‖",
        unit: "N·m·s",
        meaning: "norm of ∫R0·M_d dt in N, the change of the satellite's own angular momentum",
    },
    MetricDef {
        key: "duration_s",
        label: "deployment duration",
        unit: "s",
        meaning: "first release until deployed (docs/physics.md §6); empty when it never settles",
    },
    MetricDef {
        key: "final_spin_rad_s",
        label: "final spin rate",
        unit: "rad/s",
        meaning: "ω0,x, the satellite's rate about its spin axis, at the last row",
    },
    MetricDef {
        key: "nutation_deg",
        label: "residual nutation",
        unit: "deg",
        meaning: "angle between the satellite's x axis and the total angular momentum H at the last row",
    },
    MetricDef {
        key: "dh_rel",
        label: "ΔH (audit)",
        unit: "",
        meaning: "max |H − H(0)| / |H(0)|, H about the system CoM from the body states (the audit's figure)",
    },
];

/// The metrics of one run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RunMetrics {
    /// Largest ‖F_d‖, N.
    pub peak_fd_n: f64,
    /// Largest ‖M_d‖, N·m.
    pub peak_md_n_m: f64,
    /// ‖∫F_d dt‖ (B0), N·s.
    pub impulse_n_s: f64,
    /// ‖∫M_d dt‖ (B0), N·m·s.
    pub angular_impulse_n_m_s: f64,
    /// ‖∫R0·F_d dt‖ (N), N·s.
    pub impulse_inertial_n_s: f64,
    /// ‖∫R0·M_d dt‖ (N), N·m·s.
    pub angular_impulse_inertial_n_m_s: f64,
    /// Deployment duration, s (`None`: not settled within the run).
    pub duration_s: Option<f64>,
    /// ω0,x at the last row, rad/s.
    pub final_spin_rad_s: f64,
    /// Angle between the satellite's x axis and H at the last row, deg.
    pub nutation_deg: f64,
    /// max |H − H(0)| / |H(0)|.
    pub dh_rel: f64,
}

impl RunMetrics {
    /// The values in the order of [`METRICS`] (`None` for a duration that never settles).
    pub fn values(&self) -> [Option<f64>; METRICS.len()] {
        [
            Some(self.peak_fd_n),
            Some(self.peak_md_n_m),
            Some(self.impulse_n_s),
            Some(self.angular_impulse_n_m_s),
            Some(self.impulse_inertial_n_s),
            Some(self.angular_impulse_inertial_n_m_s),
            self.duration_s,
            Some(self.final_spin_rad_s),
            Some(self.nutation_deg),
            Some(self.dh_rel),
        ]
    }
}

/// Why the metrics could not be computed from the rows.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// No row reached the accumulator.
    #[error("no row to compute the metrics from")]
    Empty,
    /// A row is out of order or inconsistent with the scenario.
    #[error("t = {t_s} s: {what}")]
    BadRow {
        /// Time of the row, s.
        t_s: f64,
        /// What is wrong.
        what: String,
    },
}

/// The stop tie of one IPS (model E), followed as `spinsat_compare::tie_histories` does.
#[derive(Clone, Copy, Debug, Default)]
struct Tie {
    /// The previous row: t, δ, k δ + c δ̇, taut.
    prev: Option<(f64, f64, f64, bool)>,
    last_onset: Option<f64>,
    last_slackening: Option<f64>,
}

fn lerp(a: f64, b: f64, s: f64) -> f64 {
    a + (b - a) * s
}

/// A row of hinge angles (model U): its time and α of every IPS.
type Angles = (f64, Vec<f64>);

/// The per-run metrics of a stream of rows: hand it every row in order
/// ([`Accumulator::push`], e.g. as the sink of `simulate_to_sink`), then
/// [`Accumulator::finish`].
pub struct Accumulator<'a> {
    scenario: &'a Scenario,
    case: &'a Case,
    /// Mass and central inertia (own frame) of every body.
    props: Vec<(f64, Matrix3<f64>)>,
    total_mass: f64,
    /// The finite release instants, sorted: the load breaks known in advance.
    releases: Vec<f64>,
    next_release: usize,
    loads: Integrals,
    rows: usize,
    peak_fd: f64,
    peak_md: f64,
    h0: Option<Vector3<f64>>,
    max_dh: f64,
    last_h: Vector3<f64>,
    last_sat: Option<(UnitQuaternion<f64>, Vector3<f64>)>,
    /// Model U: the last row with a hinge outside its band, and the row after it.
    last_bad: Option<Angles>,
    after_bad: Option<Angles>,
    /// Per-row scratch (the bodies' attitudes, the hinge angles), kept to spare the
    /// allocations of every row.
    rot: Vec<UnitQuaternion<f64>>,
    alphas: Vec<f64>,
    ties: Vec<Tie>,
    last_t: f64,
    error: Option<MetricsError>,
}

impl<'a> Accumulator<'a> {
    /// For a run of `case` in `scenario`. The IPS masses are the case's (`[[case.ips]]`),
    /// their inertias scaled with them (the shape is the fixture's).
    pub fn new(scenario: &'a Scenario, case: &'a Case) -> Accumulator<'a> {
        let n = scenario.ips.count;
        let mut props = vec![(scenario.satellite.mass_kg, scenario.satellite.inertia_kg_m2)];
        for k in 0..n {
            let mp = match case.model {
                ModelKind::Unfold => scenario.unfold_pack_mass_properties(k),
                ModelKind::Expand => scenario.expand_ips_mass_properties(),
            };
            let m = case.ips.get(k).map_or(mp.mass_kg, |i| i.mass_kg);
            props.push((m, mp.inertia_kg_m2 * (m / mp.mass_kg)));
        }
        let total_mass = props.iter().map(|(m, _)| m).sum();
        let mut releases: Vec<f64> = case
            .release_times_s(n)
            .into_iter()
            .filter(|t| t.is_finite())
            .collect();
        releases.sort_by(f64::total_cmp);
        releases.dedup();
        let ties = match case.model {
            ModelKind::Expand => vec![Tie::default(); n],
            ModelKind::Unfold => Vec::new(),
        };
        Accumulator {
            scenario,
            case,
            props,
            total_mass,
            releases,
            next_release: 0,
            loads: Integrals::default(),
            rows: 0,
            peak_fd: 0.0,
            peak_md: 0.0,
            h0: None,
            max_dh: 0.0,
            last_h: Vector3::zeros(),
            last_sat: None,
            last_bad: None,
            after_bad: None,
            rot: Vec::new(),
            alphas: Vec::new(),
            ties,
            last_t: f64::NEG_INFINITY,
            error: None,
        }
    }

    fn fail(&mut self, t_s: f64, what: impl Into<String>) {
        if self.error.is_none() {
            self.error = Some(MetricsError::BadRow {
                t_s,
                what: what.into(),
            });
        }
    }

    /// Hand over the next rows, in time order.
    pub fn push(&mut self, rows: &[Sample]) {
        for s in rows {
            if self.error.is_some() {
                return;
            }
            self.row(s);
        }
    }

    fn row(&mut self, s: &Sample) {
        let n = self.scenario.ips.count;
        if s.bodies.len() != n + 1 {
            let what = format!("{} bodies, expected {}", s.bodies.len(), n + 1);
            return self.fail(s.t_s, what);
        }
        if !(s.t_s > self.last_t && s.t_s.is_finite()) {
            return self.fail(s.t_s, "time does not increase");
        }
        let mut rot = std::mem::take(&mut self.rot);
        rot.clear();
        for (b, body) in s.bodies.iter().enumerate() {
            match unit(&body.q) {
                Some(q) => rot.push(q),
                None => {
                    let what = format!(
                        "the attitude of {} is degenerate",
                        spinsat_scenario::body_name(b)
                    );
                    return self.fail(s.t_s, what);
                }
            }
        }
        let r0 = rot[0];
        self.loads.push(LoadRow {
            t: s.t_s,
            fd: s.fd_n,
            md: s.md_n_m,
            fdn: r0 * s.fd_n,
            mdn: r0 * s.md_n_m,
        });
        self.rows += 1;
        self.peak_fd = self.peak_fd.max(s.fd_n.norm());
        self.peak_md = self.peak_md.max(s.md_n_m.norm());
        while let Some(&b) = self.releases.get(self.next_release) {
            if b > s.t_s + EVENT_SNAP_S {
                break;
            }
            self.loads.mark(b);
            self.next_release += 1;
        }
        // Angular momentum about the system CoM, as the audit forms it.
        let p: Vector3<f64> = s
            .bodies
            .iter()
            .zip(&self.props)
            .map(|(b, (m, _))| b.v_m_s * *m)
            .sum();
        let c: Vector3<f64> = s
            .bodies
            .iter()
            .zip(&self.props)
            .map(|(b, (m, _))| b.r_m * *m)
            .sum::<Vector3<f64>>()
            / self.total_mass;
        let vc = p / self.total_mass;
        let mut h = Vector3::zeros();
        for ((b, (m, j)), q) in s.bodies.iter().zip(&self.props).zip(&rot) {
            h += q * (j * b.w_rad_s) + (b.r_m - c).cross(&(b.v_m_s - vc)) * *m;
        }
        let h0 = *self.h0.get_or_insert(h);
        self.max_dh = self.max_dh.max((h - h0).norm());
        self.last_h = h;
        self.last_sat = Some((r0, s.bodies[0].w_rad_s));
        match self.case.model {
            ModelKind::Unfold => self.hinges(s.t_s, &rot),
            ModelKind::Expand => self.stops(s),
        }
        self.rot = rot;
        self.last_t = s.t_s;
    }

    /// Model U: the hinge angles from the body states, against the 2 % band.
    fn hinges(&mut self, t: f64, rot: &[UnitQuaternion<f64>]) {
        let tol = 0.02 * self.scenario.unfold.stowed_angle_rad.abs();
        self.alphas.clear();
        self.alphas.extend(
            rot[1..]
                .iter()
                .map(|qk| hinge_angle_rad(&relative(&rot[0], qk))),
        );
        if self.alphas.iter().any(|a| a.abs() > tol) {
            // Overwrite the last row out of the band in place (most rows of a deployment).
            match &mut self.last_bad {
                Some((lt, a)) => {
                    *lt = t;
                    a.clone_from(&self.alphas);
                }
                None => self.last_bad = Some((t, self.alphas.clone())),
            }
            self.after_bad = None;
        } else if self.last_bad.is_some() && self.after_bad.is_none() {
            self.after_bad = Some((t, self.alphas.clone()));
        }
    }

    /// Model E: each stop tie's tightenings and slackenings, and the load breaks of the
    /// tightenings at which δ crosses 0 upward.
    fn stops(&mut self, s: &Sample) {
        let (ks, cs) = (
            self.scenario.expand.stop_stiffness_n_per_m,
            self.scenario.expand.stop_damping_n_s_per_m,
        );
        let t = s.t_s;
        for k in 0..self.ties.len() {
            let Some((d, r)) = tie_stretch(self.scenario, k, &s.bodies[0], &s.bodies[k + 1]) else {
                return self.fail(t, "the satellite's attitude is degenerate");
            };
            let f = ks * d + cs * r;
            let taut = d > 0.0 && f > 0.0;
            let tie = self.ties[k];
            let mut brk = None;
            let mut next = tie;
            match tie.prev {
                None if taut => next.last_onset = Some(t),
                None => {}
                Some((tp, dp, fp, was)) => {
                    if taut && !was {
                        let by_stretch = dp <= 0.0;
                        let sfrac = if by_stretch {
                            dp / (dp - d)
                        } else {
                            fp / (fp - f)
                        };
                        let ts = lerp(tp, t, sfrac);
                        let onset = if t - ts <= EVENT_SNAP_S {
                            t
                        } else if ts - tp <= EVENT_SNAP_S {
                            tp
                        } else {
                            ts
                        };
                        next.last_onset = Some(onset);
                        if by_stretch {
                            brk = Some(onset);
                        }
                    } else if !taut && was {
                        let sfrac = if f <= 0.0 {
                            fp / (fp - f)
                        } else {
                            dp / (dp - d)
                        };
                        let ts = lerp(tp, t, sfrac);
                        let off = if ts - tp <= EVENT_SNAP_S {
                            tp
                        } else if t - ts <= EVENT_SNAP_S {
                            t
                        } else {
                            ts
                        };
                        next.last_slackening =
                            Some(next.last_slackening.map_or(off, |x| x.max(off)));
                    }
                }
            }
            next.prev = Some((t, d, f, taut));
            self.ties[k] = next;
            if let Some(b) = brk {
                self.loads.mark(b);
            }
        }
    }

    /// The metrics of the rows handed over.
    pub fn finish(mut self) -> Result<RunMetrics, MetricsError> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        let (r0, w0) = self.last_sat.ok_or(MetricsError::Empty)?;
        // A release a snap after the last row marks it.
        if let Some(&b) = self.releases.get(self.next_release)
            && b <= self.last_t + EVENT_SNAP_S
        {
            self.loads.mark(b);
        }
        self.loads.finish();
        let t_first = self.case.release_time_s(0);
        let t_settled = match self.case.model {
            ModelKind::Unfold => self.unfold_settled(t_first),
            ModelKind::Expand => {
                if self.ties.iter().all(|t| t.prev.is_some_and(|p| p.3)) {
                    self.ties
                        .iter()
                        .filter_map(|t| t.last_onset)
                        .reduce(f64::max)
                } else {
                    None
                }
            }
        };
        let h0 = self.h0.unwrap_or_default();
        let h = self.last_h;
        let x = r0 * Vector3::x();
        let nutation = x.cross(&h).norm().atan2(x.dot(&h)).to_degrees();
        let l = &self.loads;
        Ok(RunMetrics {
            peak_fd_n: self.peak_fd,
            peak_md_n_m: self.peak_md,
            impulse_n_s: l.fd.norm(),
            angular_impulse_n_m_s: l.md.norm(),
            impulse_inertial_n_s: l.fdn.norm(),
            angular_impulse_inertial_n_m_s: l.mdn.norm(),
            duration_s: t_settled.map(|x| x - t_first),
            final_spin_rad_s: w0.x,
            nutation_deg: nutation,
            dh_rel: ratio(self.max_dh, h0.norm()),
        })
    }

    fn unfold_settled(&self, t_first: f64) -> Option<f64> {
        let tol = 0.02 * self.scenario.unfold.stowed_angle_rad.abs();
        match (&self.last_bad, &self.after_bad) {
            (None, _) => Some(t_first),
            (Some(_), None) => None,
            (Some((ti, ai)), Some((tj, aj))) => Some(
                ai.iter()
                    .zip(aj)
                    .filter(|(x, _)| x.abs() > tol)
                    .map(|(&x, &y)| {
                        let bound = if x > tol { tol } else { -tol };
                        lerp(*ti, *tj, (x - bound) / (x - y))
                    })
                    .fold(f64::NEG_INFINITY, f64::max),
            ),
        }
    }
}

/// `num / den`, with 0/0 = 0 and x/0 = ∞ (as the audit's relative figures).
fn ratio(num: f64, den: f64) -> f64 {
    if den > 0.0 {
        num / den
    } else if num == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

/// The metrics of a whole trajectory (a CSV read back, a reference run).
pub fn of_samples(
    scenario: &Scenario,
    case: &Case,
    samples: &[Sample],
) -> Result<RunMetrics, MetricsError> {
    let mut acc = Accumulator::new(scenario, case);
    acc.push(samples);
    acc.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use spinsat_compare::Series;

    /// The streaming trapezoid against `Series::mark_breaks` + `integral` on a grid with
    /// breaks on rows, a snap away from rows, between rows (one and two in a gap), at
    /// the first row and after the last.
    #[test]
    fn streamed_integral_is_the_series_integral_with_breaks() {
        let t: Vec<f64> = vec![0.0, 0.1, 0.2, 0.25, 0.4, 0.5, 0.55, 0.7, 0.9, 1.0];
        let v: Vec<Vector3<f64>> = t
            .iter()
            .enumerate()
            .map(|(i, x)| Vector3::new(x * x + 1.0, (i as f64).sin(), -3.0 * x))
            .collect();
        let s = EVENT_SNAP_S;
        let breaks = [
            0.0,
            0.2,
            0.25 + 0.3 * s,
            0.4 - 0.5 * s,
            0.45,
            0.47,
            0.6,
            1.0 + 0.5 * s,
        ];
        let expected = Series::new(t.clone(), v.clone())
            .unwrap()
            .mark_breaks(&breaks, s)
            .unwrap()
            .integral();
        let mut it = Integrals::default();
        let mut next = 0;
        for (ti, vi) in t.iter().zip(&v) {
            it.push(LoadRow {
                t: *ti,
                fd: *vi,
                md: *vi,
                fdn: *vi,
                mdn: *vi,
            });
            while next < breaks.len() && breaks[next] <= ti + s {
                it.mark(breaks[next]);
                next += 1;
            }
        }
        it.finish();
        assert!(
            (it.fd - expected).norm() <= 1e-15 * expected.norm(),
            "{} vs {}",
            it.fd,
            expected
        );
        // And the plain trapezoid differs: the breaks matter on this grid.
        let plain = Series::new(t, v).unwrap().integral();
        assert!((plain - expected).norm() > 1e-3);
    }
}
