//! Validation of the whole flight: `[[cover]]` entries and the stages of a `[[flight]]`
//! (docs/physics.md §11), each rule naming its field path and value.

use nalgebra::Vector3;

use super::super::raw::{RawCase, RawCover};
use super::Validator;
use crate::scenario::{Case, Cover, FlightPlan, IpsSet};

impl Validator<'_> {
    /// The `[[cover]]` entries: at most one per IPS, a positive mass, a physical inertia, a
    /// CoM outward of the axis, a finite non-negative separation speed.
    pub(super) fn covers(&mut self, raw: &[RawCover], ips: &IpsSet) -> Vec<Cover> {
        let mut out: Vec<Cover> = Vec::new();
        for (j, r) in raw.iter().enumerate() {
            let p = |f: &str| format!("cover[{j}].{f}");
            if let Some(k) = self.ips_index(&p("index"), r.index, ips)
                && let Some(other) = out.iter().position(|c| c.ips == k)
            {
                self.fail(
                    p("index"),
                    format!("IPS {} already has a cover (cover[{other}])", r.index),
                );
            }
            let mass_kg = self.positive(&p("mass_kg"), r.mass_kg);
            let inertia = self.inertia(&p("inertia_kg_m2"), r.inertia_kg_m2);
            let com = self.vector(&p("com_m"), r.com_m);
            if com.y.is_finite() && com.y <= 0.0 {
                self.fail(
                    p("com_m[1]"),
                    format!(
                        "{} m: the cover's CoM must lie outward of the spin axis along its IPS's e_k (the second component is radial), which is also the direction it separates in",
                        com.y
                    ),
                );
            }
            let speed = self.non_negative(&p("separation_speed_m_s"), r.separation_speed_m_s);
            self.at_most(
                &p("separation_speed_m_s"),
                speed,
                1e3,
                "a separation spring gives centimetres to metres per second",
            );
            out.push(Cover {
                ips: (r.index.clamp(1, ips.count as i64) - 1) as usize,
                mass_kg,
                inertia_ips_kg_m2: inertia,
                com_ips_m: Vector3::new(com.x, com.y, com.z),
                separation_speed_m_s: speed,
            });
        }
        out
    }

    /// A `[[flight]]` entry: the case fields, then one separation instant per cover (> 0,
    /// increasing, before the deployment) and the deployment's start.
    pub(super) fn flight(
        &mut self,
        prefix: &str,
        mut rc: RawCase,
        ips: &IpsSet,
        taken: &[(String, String)],
        covers: &[Cover],
    ) -> Case {
        let p = |f: &str| format!("{prefix}.{f}");
        let deploy_s = match rc.deploy_s {
            Some(d) => self.non_negative(&p("deploy_s"), d),
            None => {
                self.fail(
                    p("deploy_s"),
                    "missing: when the deployment starts (s)".into(),
                );
                0.0
            }
        };
        let separation_s = rc.separation_s.take().unwrap_or_default();
        if separation_s.len() != covers.len() {
            self.fail(
                p("separation_s"),
                format!(
                    "{} instant(s) for the fixture's {} cover(s): give one per [[cover]], in their order",
                    separation_s.len(),
                    covers.len()
                ),
            );
        }
        let mut last = 0.0_f64;
        for (j, &t) in separation_s.iter().enumerate() {
            let path = format!("{prefix}.separation_s[{j}]");
            let t = self.positive(&path, t);
            if t.is_finite() && j > 0 && t <= last {
                self.fail(
                    path.clone(),
                    format!(
                        "{t} s is not after the previous separation at {last} s: the covers separate one after another"
                    ),
                );
            }
            if t.is_finite() && deploy_s.is_finite() && t >= deploy_s {
                self.fail(
                    path,
                    format!(
                        "{t} s is not before the deployment (deploy_s = {deploy_s} s): the covers leave the stowed satellite"
                    ),
                );
            }
            last = t;
        }
        let deploy_s = if deploy_s.is_finite() { deploy_s } else { 0.0 };
        let mut case = self.case(prefix, rc, ips, taken, deploy_s);
        case.flight = Some(FlightPlan {
            separation_s,
            deploy_s,
        });
        case
    }
}
