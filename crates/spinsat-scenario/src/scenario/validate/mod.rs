//! Validation of the raw fixture: every rule names the field path and the value.

mod case;
mod flight;

use nalgebra::{Matrix3, Matrix6, Vector3};

use super::raw::{RawBlock, RawScenario};
use super::{Case, ExpandParams, IpsCase, IpsSet, Satellite, Scenario, UnfoldParams};
use crate::error::ScenarioError;
use crate::fmt::num;
use crate::mass;

pub(super) fn syntax_error(file: &str, text: &str, e: &toml::de::Error) -> ScenarioError {
    let (line, column) = match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            (line, column)
        }
        None => (1, 1),
    };
    ScenarioError::Syntax {
        file: file.into(),
        line,
        column,
        message: e.message().trim().to_string(),
    }
}

/// Validate a parsed fixture: the scenario, or the first rule it breaks.
pub(super) fn validate(raw: RawScenario, file: &str) -> Result<Scenario, ScenarioError> {
    let mut v = Validator {
        file,
        error: None,
        warnings: Vec::new(),
    };
    let scenario = v.scenario(raw, file);
    match v.error {
        Some(e) => Err(e),
        None => Ok(scenario),
    }
}

/// Collects the first validation failure while the raw fixture is converted.
struct Validator<'a> {
    file: &'a str,
    error: Option<ScenarioError>,
    warnings: Vec<String>,
}

/// Most IPS a scenario may have.
pub const MAX_IPS: usize = 64;
/// Longest horizon, s.
pub const MAX_END_S: f64 = 1e5;
/// Shortest output or event step, s.
pub const MIN_STEP_S: f64 = 1e-9;
/// Most base output rows of a case.
pub const MAX_ROWS: f64 = 1e9;
/// Most extra rows after one event.
pub const MAX_EVENT_ROWS: f64 = 1e6;
/// Bytes of one CSV row of the default three-IPS fixture (1.4 GB for 10⁶ rows of model U),
/// for the size named in the refusal.
const CSV_BYTES_PER_ROW: f64 = 1400.0;

impl Validator<'_> {
    fn fail(&mut self, path: impl Into<String>, message: String) {
        if self.error.is_none() {
            self.error = Some(ScenarioError::Field {
                file: self.file.into(),
                path: path.into(),
                message,
            });
        }
    }

    fn finite(&mut self, path: &str, x: f64) -> f64 {
        if !x.is_finite() {
            self.fail(path, format!("must be a finite number, got {}", num(x)));
        }
        x
    }

    fn positive(&mut self, path: &str, x: f64) -> f64 {
        if self.finite(path, x) <= 0.0 && x.is_finite() {
            self.fail(path, format!("must be > 0, got {}", num(x)));
        }
        x
    }

    fn non_negative(&mut self, path: &str, x: f64) -> f64 {
        if self.finite(path, x) < 0.0 {
            self.fail(path, format!("must be ≥ 0, got {}", num(x)));
        }
        x
    }

    /// `x` within [lo, hi]; `why` says why the bound is there.
    fn at_most(&mut self, path: &str, x: f64, hi: f64, why: &str) -> f64 {
        if x.is_finite() && x > hi {
            self.fail(path, format!("{} is above {}: {why}", num(x), num(hi)));
        }
        x
    }

    fn at_least(&mut self, path: &str, x: f64, lo: f64, why: &str) -> f64 {
        if x.is_finite() && x < lo {
            self.fail(path, format!("{} is below {}: {why}", num(x), num(lo)));
        }
        x
    }

    /// Exactly one of two ways of giving a value: `(path, value)` pairs, the second
    /// converted to the first's unit by `to_first`.
    fn one_of(
        &mut self,
        first: (&str, Option<f64>),
        second: (&str, Option<f64>),
        to_first: impl Fn(f64) -> f64,
    ) -> f64 {
        match (first.1, second.1) {
            (Some(a), None) => self.non_negative(first.0, a),
            (None, Some(b)) => to_first(self.non_negative(second.0, b)),
            (Some(_), Some(_)) => {
                self.fail(
                    second.0,
                    format!("give either {} or {}, not both", first.0, second.0),
                );
                0.0
            }
            (None, None) => {
                self.fail(
                    first.0,
                    format!("missing: give {} or {}", first.0, second.0),
                );
                0.0
            }
        }
    }

    fn vector(&mut self, path: &str, x: [f64; 3]) -> Vector3<f64> {
        for (i, &xi) in x.iter().enumerate() {
            self.finite(&format!("{path}[{i}]"), xi);
        }
        Vector3::from(x)
    }

    fn block(&mut self, path: &str, b: RawBlock) -> Matrix3<f64> {
        match b {
            RawBlock::Scalar(s) => Matrix3::identity() * self.finite(path, s),
            RawBlock::Full(rows) => {
                for (i, row) in rows.iter().enumerate() {
                    for (j, &x) in row.iter().enumerate() {
                        self.finite(&format!("{path}[{i}][{j}]"), x);
                    }
                }
                Matrix3::from_fn(|i, j| rows[i][j])
            }
        }
    }

    /// A 6×6 connection matrix must be symmetric positive semi-definite (a stiffness or
    /// damping that can create energy is not a spring or a damper).
    fn symmetric_psd(&mut self, path: &str, m: &Matrix6<f64>) {
        if !m.iter().all(|x| x.is_finite()) {
            return; // already reported
        }
        let scale = m.abs().max().max(f64::MIN_POSITIVE);
        let asym = (m - m.transpose()).abs().max();
        if asym > 1e-12 * scale {
            self.fail(
                path,
                format!(
                    "the 6x6 block matrix must be symmetric (the cross blocks transposes of each other), asymmetry {asym:e}"
                ),
            );
            return;
        }
        let min_eig = m.symmetric_eigen().eigenvalues.min();
        if min_eig < -1e-12 * scale {
            self.fail(
                path,
                format!(
                    "the 6x6 block matrix must be positive semi-definite, smallest eigenvalue {min_eig:e}"
                ),
            );
        }
    }

    fn inertia(&mut self, path: &str, rows: [[f64; 3]; 3]) -> Matrix3<f64> {
        let j = self.block(path, RawBlock::Full(rows));
        if !j.iter().all(|x| x.is_finite()) {
            return j;
        }
        let scale = j.abs().max().max(f64::MIN_POSITIVE);
        if (j - j.transpose()).abs().max() > 1e-12 * scale {
            self.fail(
                path,
                format!("an inertia tensor must be symmetric, got {rows:?}"),
            );
            return j;
        }
        let mut e: Vec<f64> = j.symmetric_eigen().eigenvalues.iter().copied().collect();
        e.sort_by(f64::total_cmp);
        if e[0] <= 0.0 {
            self.fail(
                path,
                format!("an inertia tensor must be positive definite, principal moments {e:?}"),
            );
        } else if e[0] + e[1] < e[2] * (1.0 - 1e-12) {
            self.fail(
                path,
                format!(
                    "principal moments {e:?} break the triangle inequality I1 + I2 ≥ I3 (no mass distribution has them)"
                ),
            );
        }
        j
    }

    fn scenario(&mut self, raw: RawScenario, file: &str) -> Scenario {
        let s = &raw.satellite;
        let mass_kg = self.positive("satellite.mass_kg", s.mass_kg);
        let radius_m = self.positive("satellite.radius_m", s.radius_m);
        let height_m = self.positive("satellite.height_m", s.height_m);
        let inertia_given_kg_m2 = s
            .inertia_kg_m2
            .map(|rows| self.inertia("satellite.inertia_kg_m2", rows));
        let inertia_kg_m2 = inertia_given_kg_m2
            .unwrap_or_else(|| mass::solid_cylinder_x(mass_kg, radius_m, height_m).inertia_kg_m2);
        let euler = self.vector("satellite.euler_deg", s.euler_deg);
        let satellite = Satellite {
            mass_kg,
            radius_m,
            height_m,
            inertia_kg_m2,
            inertia_given_kg_m2,
            position_m: self.vector("satellite.position_m", s.position_m),
            velocity_m_s: self.vector("satellite.velocity_m_s", s.velocity_m_s),
            euler_rad: [
                euler.x.to_radians(),
                euler.y.to_radians(),
                euler.z.to_radians(),
            ],
            omega0_rad_s: self.vector("satellite.omega0_rad_s", s.omega0_rad_s),
        };

        if raw.ips.count < 1 {
            self.fail(
                "ips.count",
                format!("at least one IPS is needed, got {}", raw.ips.count),
            );
        } else if raw.ips.count > MAX_IPS as i64 {
            self.fail(
                "ips.count",
                format!(
                    "{} is above {MAX_IPS}: every IPS is a rigid body of 13 state columns, and more than {MAX_IPS} evenly spaced packs cannot fit on a satellite that carries the paper's three",
                    raw.ips.count
                ),
            );
        }
        let count = raw.ips.count.clamp(1, MAX_IPS as i64) as usize;
        let ips = IpsSet {
            per_ips: vec![IpsCase::nominal(raw.ips.mass_kg); count],
            count,
            mass_kg: self.positive("ips.mass_kg", raw.ips.mass_kg),
        };

        let u = &raw.unfold;
        let pack_width_m = self.positive("unfold.pack_width_m", u.pack_width_m);
        let com_lever_m = self.positive("unfold.com_lever_m", u.com_lever_m);
        if com_lever_m.is_finite() && pack_width_m.is_finite() && com_lever_m >= pack_width_m {
            self.fail(
                "unfold.com_lever_m",
                format!(
                    "{} m puts the CoM outside the pack: the hinge is on the pack's edge, so the lever to its CoM must be shorter than the pack's width along it ({} m; a uniform pack has {} m)",
                    num(com_lever_m),
                    num(pack_width_m),
                    num(pack_width_m / 2.0)
                ),
            );
        }
        let stowed_angle_deg = self.finite("unfold.stowed_angle_deg", u.stowed_angle_deg);
        if stowed_angle_deg.is_finite() && !(stowed_angle_deg > -180.0 && stowed_angle_deg <= 180.0)
        {
            self.fail(
                "unfold.stowed_angle_deg",
                format!(
                    "{} is outside (−180, 180]: the hinge angle is measured from the deployed pose, and a turn beyond half a revolution is the same pose as one within it",
                    num(stowed_angle_deg)
                ),
            );
        }
        let mut unfold = UnfoldParams {
            hinge_radius_m: self.positive("unfold.hinge_radius_m", u.hinge_radius_m),
            pack_length_m: self.positive("unfold.pack_length_m", u.pack_length_m),
            pack_width_m,
            pack_thickness_m: self.positive("unfold.pack_thickness_m", u.pack_thickness_m),
            com_lever_m,
            stowed_angle_rad: stowed_angle_deg.to_radians(),
            stiffness_per_s2: 0.0,
            damping_per_s: 0.0,
        };
        // The hinge law is per unit hinge inertia (paper eq. 8); the physical spring and
        // damper may be given instead: K = k / I_h, Ξ = c / I_h.
        let pack = mass::cuboid(
            ips.mass_kg,
            Vector3::new(unfold.pack_length_m, pack_width_m, unfold.pack_thickness_m),
        );
        let i_h = pack.inertia_kg_m2[(0, 0)] + ips.mass_kg * com_lever_m * com_lever_m;
        unfold.stiffness_per_s2 = self.one_of(
            ("unfold.stiffness_per_s2", u.stiffness_per_s2),
            ("unfold.stiffness_n_m_per_rad", u.stiffness_n_m_per_rad),
            |k| k / i_h,
        );
        unfold.damping_per_s = self.one_of(
            ("unfold.damping_per_s", u.damping_per_s),
            ("unfold.damping_n_m_s_per_rad", u.damping_n_m_s_per_rad),
            |c| c / i_h,
        );

        let e = &raw.expand;
        let k = &e.stiffness;
        let stiffness = self.six_by_six(
            "expand.stiffness",
            [
                ("force_disp_n_per_m", k.force_disp_n_per_m),
                ("force_rot_n_per_rad", k.force_rot_n_per_rad),
                ("torque_disp_n", k.torque_disp_n),
                ("torque_rot_n_m_per_rad", k.torque_rot_n_m_per_rad),
            ],
        );
        let c = &e.damping;
        let damping = self.six_by_six(
            "expand.damping",
            [
                ("force_disp_n_s_per_m", c.force_disp_n_s_per_m),
                ("force_rot_n_s_per_rad", c.force_rot_n_s_per_rad),
                ("torque_disp_n_s", c.torque_disp_n_s),
                ("torque_rot_n_m_s_per_rad", c.torque_rot_n_m_s_per_rad),
            ],
        );
        let expand = ExpandParams {
            shape: e.shape,
            sphere_radius_m: self.positive("expand.sphere_radius_m", e.sphere_radius_m),
            stowed_radius_m: self.positive("expand.stowed_radius_m", e.stowed_radius_m),
            anchor_radius_m: self.positive("expand.anchor_radius_m", e.anchor_radius_m),
            tie_radius_m: self.positive("expand.tie_radius_m", e.tie_radius_m),
            tie_length_m: self.positive("expand.tie_length_m", e.tie_length_m),
            stiffness,
            damping,
            stop_stiffness_n_per_m: self
                .non_negative("expand.stop.stiffness_n_per_m", e.stop.stiffness_n_per_m),
            stop_damping_n_s_per_m: self
                .non_negative("expand.stop.damping_n_s_per_m", e.stop.damping_n_s_per_m),
        };
        let x = &expand;
        if x.stowed_radius_m - x.tie_radius_m > x.tie_length_m {
            self.fail(
                "expand.stowed_radius_m",
                format!(
                    "the stowed IPS ({} m) would already stretch the tie (from {} m, {} m long)",
                    num(x.stowed_radius_m),
                    num(x.tie_radius_m),
                    num(x.tie_length_m)
                ),
            );
        }
        if x.tie_radius_m > satellite.radius_m * (1.0 + 1e-12) {
            self.fail(
                "expand.tie_radius_m",
                format!(
                    "{} m is off the satellite (radius {} m): the tie is attached to the satellite's surface or inside it",
                    num(x.tie_radius_m),
                    num(satellite.radius_m)
                ),
            );
        }
        if x.stowed_radius_m < satellite.radius_m {
            self.fail(
                "expand.stowed_radius_m",
                format!(
                    "{} m is inside the satellite (radius {} m): the stowed IPS is folded on its surface",
                    num(x.stowed_radius_m),
                    num(satellite.radius_m)
                ),
            );
        }
        if x.tie_length_m < x.sphere_radius_m {
            self.fail(
                "expand.tie_length_m",
                format!(
                    "{} m is shorter than the sphere's radius ({} m): the taut tie would pull the inflated sphere into the satellite",
                    num(x.tie_length_m),
                    num(x.sphere_radius_m)
                ),
            );
        }
        if x.anchor_radius_m <= x.stowed_radius_m {
            self.fail(
                "expand.anchor_radius_m",
                format!(
                    "{} m is not beyond the stowed CoM ({} m): the spring must pull the released IPS outward, or it never deploys",
                    num(x.anchor_radius_m),
                    num(x.stowed_radius_m)
                ),
            );
        }

        if raw.case.is_empty() {
            self.fail("case", "the fixture defines no [[case]]".into());
        }
        let mut cases: Vec<Case> = Vec::new();
        let mut taken: Vec<(String, String)> = Vec::new();
        for (i, rc) in raw.case.into_iter().enumerate() {
            let prefix = format!("case[{i}]");
            for (field, given) in [
                ("separation_s", rc.separation_s.is_some()),
                ("deploy_s", rc.deploy_s.is_some()),
            ] {
                if given {
                    self.fail(
                        format!("{prefix}.{field}"),
                        "a [[case]] is a deployment; a flight's stages belong in a [[flight]]"
                            .into(),
                    );
                }
            }
            let c = self.case(&prefix, rc, &ips, &taken, 0.0);
            taken.push((c.name.clone(), prefix));
            cases.push(c);
        }
        let covers = self.covers(&raw.cover, &ips);
        let mut flights: Vec<Case> = Vec::new();
        for (i, rc) in raw.flight.into_iter().enumerate() {
            let prefix = format!("flight[{i}]");
            let c = self.flight(&prefix, rc, &ips, &taken, &covers);
            taken.push((c.name.clone(), prefix));
            flights.push(c);
        }
        for (prefix, c) in cases
            .iter()
            .enumerate()
            .map(|(i, c)| (format!("case[{i}]"), c))
            .chain(
                flights
                    .iter()
                    .enumerate()
                    .map(|(i, c)| (format!("flight[{i}]"), c)),
            )
        {
            if c.latch && unfold.stowed_angle_rad == 0.0 {
                self.fail(
                    format!("{prefix}.latch"),
                    "unfold.stowed_angle_deg is 0: a hinge stowed at its deployed pose would latch at its release".into(),
                );
            }
        }
        let dispersions = raw
            .dispersion
            .iter()
            .enumerate()
            .map(|(i, d)| self.dispersion(i, d))
            .collect();

        Scenario {
            dispersions,
            warnings: std::mem::take(&mut self.warnings),
            source: file.into(),
            satellite,
            ips,
            unfold,
            expand,
            cases,
            covers,
            flights,
        }
    }

    fn six_by_six(&mut self, path: &str, blocks: [(&str, RawBlock); 4]) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        for (b, (name, raw)) in blocks.into_iter().enumerate() {
            let block = self.block(&format!("{path}.{name}"), raw);
            let (r, c) = ((b / 2) * 3, (b % 2) * 3);
            m.fixed_view_mut::<3, 3>(r, c).copy_from(&block);
        }
        self.symmetric_psd(path, &m);
        m
    }
}
