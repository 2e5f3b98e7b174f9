//! The validated scenario: satellite, IPS set, model U and model E parameters and the
//! named working conditions (`[[case]]`), read from TOML.

use std::path::Path;

use nalgebra::{Matrix3, Matrix6, UnitQuaternion, Vector3};
use serde::Deserialize;

use crate::error::ScenarioError;
use crate::mass::{self, MassProperties};

/// The fixture compiled into the binary: paper Table 1 plus the project's defaults and
/// the paper's four working conditions.
pub const PAPER_FIXTURE_TOML: &str = include_str!("../../../fixtures/paper.toml");
/// How the embedded fixture is named in messages.
pub const PAPER_FIXTURE_NAME: &str = "<embedded fixtures/paper.toml>";

// ---------------------------------------------------------------------------------------
// Raw fixture, exactly as the TOML spells it. `deny_unknown_fields` everywhere: a typo is
// an error naming the key, never a silently ignored value.
// ---------------------------------------------------------------------------------------

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    satellite: RawSatellite,
    ips: RawIps,
    unfold: RawUnfold,
    expand: RawExpand,
    case: Vec<RawCase>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSatellite {
    mass_kg: f64,
    radius_m: f64,
    height_m: f64,
    inertia_kg_m2: Option<[[f64; 3]; 3]>,
    position_m: [f64; 3],
    velocity_m_s: [f64; 3],
    euler_deg: [f64; 3],
    omega0_rad_s: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawIps {
    count: i64,
    mass_kg: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawUnfold {
    hinge_radius_m: f64,
    pack_length_m: f64,
    pack_width_m: f64,
    pack_thickness_m: f64,
    com_lever_m: f64,
    stowed_angle_deg: f64,
    stiffness_per_s2: f64,
    damping_per_s: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawExpand {
    shape: IpsShape,
    sphere_radius_m: f64,
    stowed_radius_m: f64,
    anchor_radius_m: f64,
    tie_radius_m: f64,
    tie_length_m: f64,
    stiffness: RawStiffness,
    damping: RawDamping,
    stop: RawStop,
}

/// A 3×3 block given as a scalar (isotropic, s·I) or a full row-major array.
#[derive(Deserialize, Clone, Copy)]
#[serde(untagged)]
enum RawBlock {
    Scalar(f64),
    Full([[f64; 3]; 3]),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStiffness {
    force_disp_n_per_m: RawBlock,
    force_rot_n_per_rad: RawBlock,
    torque_disp_n: RawBlock,
    torque_rot_n_m_per_rad: RawBlock,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDamping {
    force_disp_n_s_per_m: RawBlock,
    force_rot_n_s_per_rad: RawBlock,
    torque_disp_n_s: RawBlock,
    torque_rot_n_m_s_per_rad: RawBlock,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStop {
    stiffness_n_per_m: f64,
    damping_n_s_per_m: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCase {
    name: String,
    model: ModelKind,
    interval_s: f64,
    end_s: f64,
    output_step_s: f64,
    event_step_s: Option<f64>,
    event_window_s: Option<f64>,
}

// ---------------------------------------------------------------------------------------
// Validated scenario.
// ---------------------------------------------------------------------------------------

/// Which of the paper's two deployment models a working condition uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// Model U: spring-hinge unfolding (paper §3.1).
    Unfold,
    /// Model E: spring expansion (paper §3.2).
    Expand,
}

impl ModelKind {
    /// The name used in fixtures and output.
    pub fn as_str(self) -> &'static str {
        match self {
            ModelKind::Unfold => "unfold",
            ModelKind::Expand => "expand",
        }
    }
}

/// Shape of an inflated IPS in model E.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IpsShape {
    /// Thin membrane shell, J = ⅔ m R².
    ThinShell,
    /// Solid sphere, J = ⅖ m R².
    SolidSphere,
}

/// The satellite (body 0).
#[derive(Clone, Debug, PartialEq)]
pub struct Satellite {
    /// Mass m0, kg.
    pub mass_kg: f64,
    /// Cylinder radius, m.
    pub radius_m: f64,
    /// Cylinder height (along the spin axis x), m.
    pub height_m: f64,
    /// Central inertia J0 in B0, kg·m² (the solid cylinder unless the fixture overrides it).
    pub inertia_kg_m2: Matrix3<f64>,
    /// The inertia the fixture gives explicitly (`satellite.inertia_kg_m2`), if any: a
    /// model that derives mass properties from shapes of its own uses this instead of its
    /// shape only when it is given.
    pub inertia_given_kg_m2: Option<Matrix3<f64>>,
    /// Initial CoM position in N, m.
    pub position_m: Vector3<f64>,
    /// Initial CoM velocity in N, m/s.
    pub velocity_m_s: Vector3<f64>,
    /// Initial attitude, intrinsic z-y′-x″: (yaw, pitch, roll), rad.
    pub euler_rad: [f64; 3],
    /// Initial angular velocity in B0, rad/s.
    pub omega0_rad_s: Vector3<f64>,
}

impl Satellite {
    /// Mass properties of the satellite.
    pub fn mass_properties(&self) -> MassProperties {
        MassProperties {
            mass_kg: self.mass_kg,
            inertia_kg_m2: self.inertia_kg_m2,
        }
    }

    /// Initial attitude q0 (body → N), R = Rz(yaw)·Ry(pitch)·Rx(roll).
    pub fn attitude(&self) -> UnitQuaternion<f64> {
        let [yaw, pitch, roll] = self.euler_rad;
        UnitQuaternion::from_euler_angles(roll, pitch, yaw)
    }
}

/// The set of IPS, evenly spaced about the spin axis.
#[derive(Clone, Debug, PartialEq)]
pub struct IpsSet {
    /// Number of IPS n ≥ 1.
    pub count: usize,
    /// Mass of each IPS, kg.
    pub mass_kg: f64,
}

impl IpsSet {
    /// Azimuth φ_k = 2π k / n of IPS `k` (0-based here; the paper's k − 1).
    pub fn phase_rad(&self, k: usize) -> f64 {
        std::f64::consts::TAU * k as f64 / self.count as f64
    }

    /// Radial unit vector e_k = (0, cos φ_k, sin φ_k) in B0.
    pub fn radial(&self, k: usize) -> Vector3<f64> {
        let phi = self.phase_rad(k);
        Vector3::new(0.0, phi.cos(), phi.sin())
    }

    /// Tangential unit vector t_k = x̂ × e_k in B0.
    pub fn tangential(&self, k: usize) -> Vector3<f64> {
        Vector3::x().cross(&self.radial(k))
    }

    /// Rotation about x by φ_k: maps the reference directions (ŷ, ẑ) onto (e_k, t_k).
    pub fn azimuth_rotation(&self, k: usize) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), self.phase_rad(k))
    }
}

/// Model U parameters: each IPS a cuboid pack on a hinge along x (SPEC §3, §4).
#[derive(Clone, Debug, PartialEq)]
pub struct UnfoldParams {
    /// Hinge line through P_k = hinge_radius·e_k, m.
    pub hinge_radius_m: f64,
    /// Pack edge along the hinge (x), m.
    pub pack_length_m: f64,
    /// Pack edge along the lever (e_k at α = 0), m.
    pub pack_width_m: f64,
    /// Pack edge along t_k at α = 0, m.
    pub pack_thickness_m: f64,
    /// Lever d from the hinge line to the pack CoM, m.
    pub com_lever_m: f64,
    /// Stowed hinge angle α0, rad (α = 0 is deployed).
    pub stowed_angle_rad: f64,
    /// K of paper eq. 8, s⁻².
    pub stiffness_per_s2: f64,
    /// Ξ of paper eq. 8, s⁻¹.
    pub damping_per_s: f64,
}

/// Model E parameters: each IPS a free sphere tied by a 6-DOF spring and a stop (SPEC §5).
#[derive(Clone, Debug, PartialEq)]
pub struct ExpandParams {
    /// Shape of the inflated IPS.
    pub shape: IpsShape,
    /// Sphere radius R_s, m.
    pub sphere_radius_m: f64,
    /// Stowed CoM at stowed_radius·e_k, m.
    pub stowed_radius_m: f64,
    /// Spring anchor ξ_k = anchor_radius·e_k, m.
    pub anchor_radius_m: f64,
    /// Stop tie from a_k = tie_radius·e_k to the IPS CoM, m.
    pub tie_radius_m: f64,
    /// Taut tie length L_max, m.
    pub tie_length_m: f64,
    /// 6×6 stiffness [K_fr K_fq; K_τr K_τq] (paper eq. 11), acting on [Δ; θ] in Bk.
    pub stiffness: Matrix6<f64>,
    /// 6×6 damping [Ξ_fr Ξ_fq; Ξ_τr Ξ_τq] (paper eq. 11), acting on [Δ̇; ω_rel] in Bk.
    pub damping: Matrix6<f64>,
    /// Stop stiffness k_stop, N/m.
    pub stop_stiffness_n_per_m: f64,
    /// Stop damping c_stop, N·s/m.
    pub stop_damping_n_s_per_m: f64,
}

/// One named working condition (`[[case]]`).
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// Unique name, e.g. `unfold-te0.01`.
    pub name: String,
    /// Which model the case runs.
    pub model: ModelKind,
    /// Release interval te: IPS k (0-based) is released at k·te, s.
    pub interval_s: f64,
    /// End of the simulated horizon, s.
    pub end_s: f64,
    /// Base output step, s.
    pub output_step_s: f64,
    /// Step of the extra output rows after every event, s (None: no extra rows).
    pub event_step_s: Option<f64>,
    /// Length of the window of extra rows after every event, s.
    pub event_window_s: f64,
}

impl Case {
    /// Release time t_k = k·te of IPS `k` (0-based), s.
    pub fn release_time_s(&self, k: usize) -> f64 {
        k as f64 * self.interval_s
    }

    /// Release times of all `n` IPS, s.
    pub fn release_times_s(&self, n: usize) -> Vec<f64> {
        (0..n).map(|k| self.release_time_s(k)).collect()
    }

    /// The base output grid: 0, h, 2h, … up to and including `end_s`. Computed as i·h
    /// (never by accumulation) so every model lands on the same instants.
    pub fn base_output_times_s(&self) -> Vec<f64> {
        let n = (self.end_s / self.output_step_s * (1.0 + 1e-12)).floor() as usize;
        let mut times: Vec<f64> = (0..=n).map(|i| i as f64 * self.output_step_s).collect();
        if self.end_s - times[n] > 1e-9 * self.output_step_s {
            times.push(self.end_s);
        }
        times
    }

    /// Extra output instants after an event at `t_event_s`: the event itself, then every
    /// `event_step_s` for `event_window_s`, all clipped to the horizon (an event after
    /// `end_s` gives none).
    pub fn event_output_times_s(&self, t_event_s: f64) -> Vec<f64> {
        if t_event_s > self.end_s {
            return Vec::new();
        }
        let mut times = vec![t_event_s];
        if let Some(step) = self.event_step_s {
            let n = (self.event_window_s / step).round() as usize;
            times.extend(
                (1..=n)
                    .map(|j| t_event_s + j as f64 * step)
                    .filter(|&t| t < self.end_s),
            );
        }
        times
    }
}

/// A validated scenario. Build it with [`Scenario::paper`], [`Scenario::from_toml_file`]
/// or [`Scenario::from_toml_str`]; every constructor validates.
///
/// # Example
/// ```
/// let scenario = spinsat_scenario::Scenario::paper();
/// let case = scenario.case("unfold-te0.01").unwrap();
/// assert_eq!(case.release_times_s(scenario.ips.count), vec![0.0, 0.01, 0.02]);
/// assert!((scenario.unfold_hinge_inertia_kg_m2() - 0.1670833).abs() < 1e-7);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Where the scenario came from (file path or the embedded fixture's name).
    pub source: String,
    /// The satellite.
    pub satellite: Satellite,
    /// The IPS set.
    pub ips: IpsSet,
    /// Model U parameters.
    pub unfold: UnfoldParams,
    /// Model E parameters.
    pub expand: ExpandParams,
    /// The working conditions, in fixture order.
    pub cases: Vec<Case>,
}

impl Scenario {
    /// The embedded default fixture (paper Table 1 and the four working conditions).
    pub fn paper() -> Scenario {
        Scenario::from_toml_str(PAPER_FIXTURE_TOML, PAPER_FIXTURE_NAME)
            .expect("the embedded fixture is validated by the test suite")
    }

    /// Read and validate a fixture file.
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            file: file.clone(),
            source,
        })?;
        Scenario::from_toml_str(&text, &file)
    }

    /// Parse and validate fixture text; `file` names it in error messages.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        let blank = text
            .lines()
            .all(|l| l.trim().is_empty() || l.trim_start().starts_with('#'));
        if blank {
            return Err(ScenarioError::Empty { file: file.into() });
        }
        let de = toml::de::Deserializer::parse(text).map_err(|e| syntax_error(file, text, &e))?;
        let raw: RawScenario = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            if path.is_empty() || path == "?" {
                // Not tied to a field (e.g. a missing top-level table): report with the
                // parser's location.
                syntax_error(file, text, &inner)
            } else {
                ScenarioError::Field {
                    file: file.into(),
                    path,
                    message: inner.message().trim().to_string(),
                }
            }
        })?;
        let mut v = Validator { file, error: None };
        let scenario = v.scenario(raw, file);
        match v.error {
            Some(e) => Err(e),
            None => Ok(scenario),
        }
    }

    /// The case called `name`.
    pub fn case(&self, name: &str) -> Result<&Case, ScenarioError> {
        self.cases
            .iter()
            .find(|c| c.name == name)
            .ok_or_else(|| ScenarioError::UnknownCase {
                file: self.source.clone(),
                name: name.into(),
                known: self
                    .cases
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    // ----- derived quantities: model U ------------------------------------------------

    /// Hinge point P_k in B0 (model U).
    pub fn unfold_hinge_point_m(&self, k: usize) -> Vector3<f64> {
        self.ips.radial(k) * self.unfold.hinge_radius_m
    }

    /// Lever c_k from the hinge point to the pack CoM, in Bk (model U): d·e_k.
    pub fn unfold_lever_m(&self, k: usize) -> Vector3<f64> {
        self.ips.radial(k) * self.unfold.com_lever_m
    }

    /// Central inertia of pack `k` in its frame Bk (which equals B0 at α = 0): the
    /// cuboid's principal axes are x (hinge), e_k (lever) and t_k (thickness).
    pub fn unfold_pack_mass_properties(&self, k: usize) -> MassProperties {
        let u = &self.unfold;
        let principal = mass::cuboid(
            self.ips.mass_kg,
            Vector3::new(u.pack_length_m, u.pack_width_m, u.pack_thickness_m),
        );
        let rot = self.ips.azimuth_rotation(k).to_rotation_matrix();
        MassProperties {
            mass_kg: principal.mass_kg,
            inertia_kg_m2: mass::rotate(rot.matrix(), &principal.inertia_kg_m2),
        }
    }

    /// Pack inertia about its hinge line, I_h = J_xx,central + m d² (kg·m²).
    pub fn unfold_hinge_inertia_kg_m2(&self) -> f64 {
        let mp = self.unfold_pack_mass_properties(0);
        mp.inertia_kg_m2[(0, 0)] + mp.mass_kg * self.unfold.com_lever_m.powi(2)
    }

    /// Relative attitude δq_k(α) of pack `k` for hinge angle α (Bk → B0): rotation about x.
    pub fn unfold_relative_attitude(alpha_rad: f64) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha_rad)
    }

    /// Pack CoM in B0 at hinge angle α: P_k + δR(α)·c_k.
    pub fn unfold_pack_com_m(&self, k: usize, alpha_rad: f64) -> Vector3<f64> {
        self.unfold_hinge_point_m(k)
            + Scenario::unfold_relative_attitude(alpha_rad) * self.unfold_lever_m(k)
    }

    // ----- derived quantities: model E ------------------------------------------------

    /// Mass properties of an inflated IPS (model E), in its own frame.
    pub fn expand_ips_mass_properties(&self) -> MassProperties {
        let (m, r) = (self.ips.mass_kg, self.expand.sphere_radius_m);
        match self.expand.shape {
            IpsShape::ThinShell => mass::thin_spherical_shell(m, r),
            IpsShape::SolidSphere => mass::solid_sphere(m, r),
        }
    }

    /// Spring anchor ξ_k in B0 (model E).
    pub fn expand_anchor_m(&self, k: usize) -> Vector3<f64> {
        self.ips.radial(k) * self.expand.anchor_radius_m
    }

    /// Stop tie point a_k on the satellite, in B0 (model E).
    pub fn expand_tie_point_m(&self, k: usize) -> Vector3<f64> {
        self.ips.radial(k) * self.expand.tie_radius_m
    }

    /// Stowed CoM of IPS `k` in B0 (model E); its stowed attitude is B0's.
    pub fn expand_stowed_com_m(&self, k: usize) -> Vector3<f64> {
        self.ips.radial(k) * self.expand.stowed_radius_m
    }

    // ----- composites -----------------------------------------------------------------

    /// Composite mass properties in B0 with every IPS of `model` in the given pose:
    /// (total mass, CoM in B0, inertia about the composite CoM in B0).
    pub fn composite(&self, model: ModelKind, pose: Pose) -> (f64, Vector3<f64>, Matrix3<f64>) {
        let mut bodies = vec![(self.satellite.mass_properties(), Vector3::zeros())];
        for k in 0..self.ips.count {
            let (mp, com) = match model {
                ModelKind::Unfold => {
                    let alpha = match pose {
                        Pose::Stowed => self.unfold.stowed_angle_rad,
                        Pose::Deployed => 0.0,
                    };
                    let mp = self.unfold_pack_mass_properties(k);
                    let rot = Scenario::unfold_relative_attitude(alpha).to_rotation_matrix();
                    (
                        MassProperties {
                            mass_kg: mp.mass_kg,
                            inertia_kg_m2: mass::rotate(rot.matrix(), &mp.inertia_kg_m2),
                        },
                        self.unfold_pack_com_m(k, alpha),
                    )
                }
                ModelKind::Expand => {
                    let com = match pose {
                        Pose::Stowed => self.expand_stowed_com_m(k),
                        Pose::Deployed => self.expand_anchor_m(k),
                    };
                    (self.expand_ips_mass_properties(), com)
                }
            };
            bodies.push((mp, com));
        }
        mass::composite(&bodies)
    }
}

/// Where the IPS are when a composite inertia is formed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pose {
    /// Every IPS stowed (model U: α = α0; model E: CoM at the stowed radius).
    Stowed,
    /// Every IPS deployed (model U: α = 0; model E: CoM at the anchor, tie taut).
    Deployed,
}

fn syntax_error(file: &str, text: &str, e: &toml::de::Error) -> ScenarioError {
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

/// Collects the first validation failure while the raw fixture is converted.
struct Validator<'a> {
    file: &'a str,
    error: Option<ScenarioError>,
}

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
            self.fail(path, format!("must be a finite number, got {x}"));
        }
        x
    }

    fn positive(&mut self, path: &str, x: f64) -> f64 {
        if self.finite(path, x) <= 0.0 && x.is_finite() {
            self.fail(path, format!("must be > 0, got {x}"));
        }
        x
    }

    fn non_negative(&mut self, path: &str, x: f64) -> f64 {
        if self.finite(path, x) < 0.0 {
            self.fail(path, format!("must be ≥ 0, got {x}"));
        }
        x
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
        }
        let ips = IpsSet {
            count: raw.ips.count.max(1) as usize,
            mass_kg: self.positive("ips.mass_kg", raw.ips.mass_kg),
        };

        let u = &raw.unfold;
        let unfold = UnfoldParams {
            hinge_radius_m: self.positive("unfold.hinge_radius_m", u.hinge_radius_m),
            pack_length_m: self.positive("unfold.pack_length_m", u.pack_length_m),
            pack_width_m: self.positive("unfold.pack_width_m", u.pack_width_m),
            pack_thickness_m: self.positive("unfold.pack_thickness_m", u.pack_thickness_m),
            com_lever_m: self.positive("unfold.com_lever_m", u.com_lever_m),
            stowed_angle_rad: self
                .finite("unfold.stowed_angle_deg", u.stowed_angle_deg)
                .to_radians(),
            stiffness_per_s2: self.non_negative("unfold.stiffness_per_s2", u.stiffness_per_s2),
            damping_per_s: self.non_negative("unfold.damping_per_s", u.damping_per_s),
        };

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
        if expand.stowed_radius_m - expand.tie_radius_m > expand.tie_length_m {
            self.fail(
                "expand.stowed_radius_m",
                format!(
                    "the stowed IPS ({} m) would already stretch the tie (from {} m, {} m long)",
                    expand.stowed_radius_m, expand.tie_radius_m, expand.tie_length_m
                ),
            );
        }

        if raw.case.is_empty() {
            self.fail("case", "the fixture defines no [[case]]".into());
        }
        let mut cases: Vec<Case> = Vec::new();
        for (i, rc) in raw.case.into_iter().enumerate() {
            let p = |f: &str| format!("case[{i}].{f}");
            if rc.name.trim().is_empty() {
                self.fail(p("name"), "must not be empty".into());
            }
            if let Some(j) = cases.iter().position(|c| c.name == rc.name) {
                self.fail(
                    p("name"),
                    format!("duplicate case name `{}` (also case[{j}])", rc.name),
                );
            }
            let interval_s = self.non_negative(&p("interval_s"), rc.interval_s);
            let end_s = self.positive(&p("end_s"), rc.end_s);
            let last_release = (ips.count - 1) as f64 * interval_s;
            if end_s.is_finite() && interval_s.is_finite() && end_s <= last_release {
                self.fail(
                    p("end_s"),
                    format!(
                        "{end_s} s ends before the last release at {last_release} s ({} IPS every {interval_s} s)",
                        ips.count
                    ),
                );
            }
            let output_step_s = self.positive(&p("output_step_s"), rc.output_step_s);
            let event_step_s = rc
                .event_step_s
                .map(|x| self.positive(&p("event_step_s"), x));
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
            cases.push(Case {
                name: rc.name,
                model: rc.model,
                interval_s,
                end_s,
                output_step_s,
                event_step_s,
                event_window_s,
            });
        }

        Scenario {
            source: file.into(),
            satellite,
            ips,
            unfold,
            expand,
            cases,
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
