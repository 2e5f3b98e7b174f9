//! Validation of the working conditions: the fields a `[[case]]` and a `[[flight]]` share,
//! their per-IPS entries (`[[case.ips]]`), and the Monte Carlo `[[dispersion]]` entries,
//! each rule naming its field path and value.

use super::super::raw::{RawCase, RawDispersion, RawIpsCase};
use super::{CSV_BYTES_PER_ROW, MAX_END_S, MAX_EVENT_ROWS, MAX_ROWS, MIN_STEP_S, Validator};
use crate::fmt::{bytes, num};
use crate::scenario::{Case, Dispersion, IpsCase, IpsSet, Law, ModelKind};

impl Validator<'_> {
    /// One `[[case]]` or `[[flight]]` entry at `prefix` (`case[2]`, `flight[0]`): the fields
    /// they share. `taken` holds the names already used (with their paths); `start_s` is
    /// when the deployment starts (a flight's `deploy_s`, else 0).
    pub(super) fn case(
        &mut self,
        prefix: &str,
        rc: RawCase,
        ips: &IpsSet,
        taken: &[(String, String)],
        start_s: f64,
    ) -> Case {
        let p = |f: &str| format!("{prefix}.{f}");
        if rc.name.trim().is_empty() {
            self.fail(p("name"), "must not be empty".into());
        }
        if let Some((_, other)) = taken.iter().find(|(name, _)| *name == rc.name) {
            self.fail(
                p("name"),
                format!("duplicate case name `{}` (also {other})", rc.name),
            );
        }
        let interval_s = self.non_negative(&p("interval_s"), rc.interval_s);
        let end_s = self.positive(&p("end_s"), rc.end_s);
        let per_ips = self.ips_case(&rc.ips, ips, prefix);
        let last_release = (0..ips.count)
            .filter(|&k| !per_ips[k].stuck)
            .map(|k| start_s + k as f64 * interval_s + per_ips[k].release_delay_s)
            .fold(start_s, f64::max);
        if end_s.is_finite() && interval_s.is_finite() && end_s <= last_release {
            self.fail(
                p("end_s"),
                format!(
                    "{} s ends before the last release at {} s ({} IPS every {} s)",
                    num(end_s),
                    num(last_release),
                    ips.count,
                    num(interval_s)
                ),
            );
        }
        if rc.latch && rc.model != ModelKind::Unfold {
            self.fail(
                p("latch"),
                "a hinge latch is a model-U feature; this case runs model E".into(),
            );
        }
        self.at_most(
            &p("end_s"),
            end_s,
            MAX_END_S,
            "the frame N is taken as inertial, and at the ≈ 1e-3 rad/s orbit rate it turns by 100 rad in that time",
        );
        let output_step_s = self.positive(&p("output_step_s"), rc.output_step_s);
        // The size first: it says more than the bound on the step alone.
        if end_s.is_finite() && output_step_s.is_finite() && output_step_s > 0.0 {
            let rows = end_s / output_step_s;
            if rows > MAX_ROWS {
                self.fail(
                    p("output_step_s"),
                    format!(
                        "{} s gives {rows:.1e} rows over {} s, more than {MAX_ROWS:e} (≈ {} of CSV at ≈ {} a row)",
                        num(output_step_s),
                        num(end_s),
                        bytes(rows * CSV_BYTES_PER_ROW),
                        bytes(CSV_BYTES_PER_ROW),
                    ),
                );
            } else if output_step_s > end_s {
                self.fail(
                    p("output_step_s"),
                    format!(
                        "{} s is longer than the horizon end_s = {} s: no row after t = 0",
                        num(output_step_s),
                        num(end_s)
                    ),
                );
            }
        }
        self.at_least(
            &p("output_step_s"),
            output_step_s,
            MIN_STEP_S,
            "time itself is resolved to ≈ 1e-11 s at the longest horizon",
        );
        let event_step_s = rc.event_step_s.map(|x| {
            let x = self.positive(&p("event_step_s"), x);
            self.at_least(
                &p("event_step_s"),
                x,
                MIN_STEP_S,
                "time itself is resolved to ≈ 1e-11 s at the longest horizon",
            )
        });
        let event_window_s = match (rc.event_step_s, rc.event_window_s) {
            (Some(_), Some(w)) => self.positive(&p("event_window_s"), w),
            (None, Some(w)) => {
                self.fail(
                    p("event_window_s"),
                    format!("given ({w}) without event_step_s"),
                );
                w
            }
            (Some(_), None) => {
                self.fail(
                    p("event_window_s"),
                    "missing: event_step_s needs a window".into(),
                );
                0.0
            }
            (None, None) => 0.0,
        };
        if let (Some(step), w) = (event_step_s, event_window_s)
            && step.is_finite()
            && w.is_finite()
            && step > 0.0
        {
            if w / step > MAX_EVENT_ROWS {
                self.fail(
                    p("event_step_s"),
                    format!(
                        "{} s gives {:.3e} rows in each {} s window after an event, more than {MAX_EVENT_ROWS:e}",
                        num(step),
                        w / step,
                        num(w)
                    ),
                );
            } else if step > w {
                self.fail(
                    p("event_step_s"),
                    format!(
                        "{} s is longer than its window event_window_s = {} s",
                        num(step),
                        num(w)
                    ),
                );
            }
        }
        // An output step that does not resolve the case is allowed, with a warning.
        if interval_s > 0.0 && output_step_s > interval_s {
            self.warnings.push(format!(
                "{}: {}: {} s is longer than the release interval {} s: the releases fall between rows",
                self.file,
                p("output_step_s"),
                num(output_step_s),
                num(interval_s)
            ));
        } else if output_step_s > 0.0 && end_s / output_step_s < 100.0 {
            self.warnings.push(format!(
                "{}: {}: {} s gives only {} rows over the {} s horizon: the deployment is not resolved",
                self.file,
                p("output_step_s"),
                num(output_step_s),
                (end_s / output_step_s).floor() as u64 + 1,
                num(end_s)
            ));
        }
        Case {
            name: rc.name,
            model: rc.model,
            interval_s,
            end_s,
            output_step_s,
            event_step_s,
            event_window_s,
            latch: rc.latch,
            ips: per_ips,
            flight: None,
        }
    }

    /// The `[[case.ips]]` entries of case `i`, one per IPS with the fixture's values where
    /// the case says nothing.
    fn ips_case(&mut self, raw: &[RawIpsCase], ips: &IpsSet, prefix: &str) -> Vec<IpsCase> {
        let mut out = vec![IpsCase::nominal(ips.mass_kg); ips.count];
        let mut seen = vec![false; ips.count];
        for (j, r) in raw.iter().enumerate() {
            let p = |f: &str| format!("{prefix}.ips[{j}].{f}");
            let Some(k) = self.ips_index(&p("index"), r.index, ips) else {
                continue;
            };
            if seen[k] {
                self.fail(
                    p("index"),
                    format!("IPS {} has two entries in this case", r.index),
                );
            }
            seen[k] = true;
            let o = &mut out[k];
            o.stuck = r.stuck;
            if let Some(d) = r.release_delay_s {
                o.release_delay_s = self.non_negative(&p("release_delay_s"), d);
                if r.stuck {
                    self.fail(
                        p("release_delay_s"),
                        "a stuck IPS is never released: a delay means nothing".into(),
                    );
                }
            }
            if let Some(x) = r.stiffness_scale {
                o.stiffness_scale = self.non_negative(&p("stiffness_scale"), x);
            }
            if let Some(x) = r.damping_scale {
                o.damping_scale = self.non_negative(&p("damping_scale"), x);
            }
            if let Some(m) = r.mass_kg {
                o.mass_kg = self.positive(&p("mass_kg"), m);
            }
        }
        out
    }

    /// A `[[dispersion]]` entry: a field path (or a per-IPS field), one law, with its
    /// parameters in range. (That the path names a numeric field of the fixture is checked
    /// where the study applies it, by the same validation as a file.)
    pub(super) fn dispersion(&mut self, i: usize, d: &RawDispersion) -> Dispersion {
        let p = |f: &str| format!("dispersion[{i}].{f}");
        const PER_IPS: [&str; 4] = [
            "release_delay_s",
            "stiffness_scale",
            "damping_scale",
            "mass_kg",
        ];
        if let Some(field) = d.path.strip_prefix("ips[*].") {
            if !PER_IPS.contains(&field) {
                self.fail(
                    p("path"),
                    format!(
                        "`{field}` is not a per-IPS field (those are {})",
                        PER_IPS.join(", ")
                    ),
                );
            }
        } else if d.path.trim().is_empty() {
            self.fail(p("path"), "must name a fixture field".into());
        }
        let law = match (d.normal.as_ref(), d.uniform) {
            (Some(n), None) => {
                let sigma = self.positive(&p("normal.sigma"), n.sigma);
                let clip_sigma = n
                    .clip_sigma
                    .map(|c| self.positive(&p("normal.clip_sigma"), c));
                Law::Normal {
                    sigma,
                    relative: n.relative,
                    clip_sigma,
                }
            }
            (None, Some([low, high])) => {
                self.finite(&p("uniform[0]"), low);
                self.finite(&p("uniform[1]"), high);
                if low.is_finite() && high.is_finite() && low >= high {
                    self.fail(
                        p("uniform"),
                        format!(
                            "[{}, {}] is empty: the lower bound must be below the upper",
                            num(low),
                            num(high)
                        ),
                    );
                }
                Law::Uniform { low, high }
            }
            (Some(_), Some(_)) => {
                self.fail(
                    p("uniform"),
                    "give either normal or uniform, not both".into(),
                );
                Law::Uniform {
                    low: 0.0,
                    high: 1.0,
                }
            }
            (None, None) => {
                self.fail(
                    p("normal"),
                    "missing: give normal = { sigma = … } or uniform = [a, b]".into(),
                );
                Law::Uniform {
                    low: 0.0,
                    high: 1.0,
                }
            }
        };
        Dispersion {
            path: d.path.clone(),
            law,
        }
    }

    /// A 1-based IPS number of a field at `path`, as the 0-based index, if the scenario has
    /// that IPS.
    pub(super) fn ips_index(&mut self, path: &str, index: i64, ips: &IpsSet) -> Option<usize> {
        if index < 1 || index > ips.count as i64 {
            self.fail(
                path,
                format!(
                    "{index} is not an IPS of this scenario (1 to {})",
                    ips.count
                ),
            );
            return None;
        }
        Some((index - 1) as usize)
    }
}
