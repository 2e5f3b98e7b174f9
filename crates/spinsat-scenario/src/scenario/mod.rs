//! The validated scenario: satellite, IPS set, model U and model E parameters and the
//! named working conditions (`[[case]]`), read from TOML.

use std::path::Path;

mod flight;
mod overrides;
mod params;
mod raw;
mod validate;

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use crate::error::ScenarioError;
use crate::mass::{self, MassProperties};

pub use flight::{Cover, FlightPlan};
pub use overrides::{Override, field, set_field};
pub use params::{
    Case, Dispersion, ExpandParams, IpsCase, IpsSet, IpsShape, Law, ModelKind, Satellite,
    UnfoldParams,
};
use raw::RawScenario;
use validate::{syntax_error, validate};

pub use validate::{MAX_END_S, MAX_EVENT_ROWS, MAX_IPS, MAX_ROWS, MIN_STEP_S};

/// The fixture compiled into the binary: paper Table 1 plus the project's defaults and
/// the paper's four working conditions.
pub const PAPER_FIXTURE_TOML: &str = include_str!("../../../../fixtures/paper.toml");
/// How the embedded fixture is named in messages.
pub const PAPER_FIXTURE_NAME: &str = "<embedded fixtures/paper.toml>";

/// The embedded fixture without its Monte Carlo `[[dispersion]]` set, which the file keeps
/// last: for studies and tests that declare dispersions of their own.
pub fn paper_fixture_without_dispersions() -> &'static str {
    PAPER_FIXTURE_TOML
        .split("\n# Monte Carlo dispersions")
        .next()
        .unwrap_or(PAPER_FIXTURE_TOML)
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
    /// The covers over the stowed IPS (`[[cover]]`), in fixture order; only flights use
    /// them.
    pub covers: Vec<Cover>,
    /// The whole flights (`[[flight]]`, docs/physics.md §11), in fixture order: cases with
    /// a [`FlightPlan`], kept apart from `cases` (every deployment case is run by the
    /// report, the goldens and the gate; a flight has stages and models of its own).
    pub flights: Vec<Case>,
    /// The fields a Monte Carlo study draws (`[[dispersion]]`), in fixture order.
    pub dispersions: Vec<Dispersion>,
    /// What validation let through but a user should hear: an output step that does not
    /// resolve a case, … (each names the file and the field path).
    pub warnings: Vec<String>,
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
        validate(raw, file)
    }

    /// This scenario as `case` runs it: the case's `[[case.ips]]` entries (masses, spring
    /// and damper factors) in [`IpsSet::per_ips`], so every per-IPS quantity of the result
    /// ([`IpsSet::mass_of`], the pack and sphere mass properties, [`Scenario::composite`],
    /// the hinge springs) is the case's.
    pub fn for_case(&self, case: &Case) -> Scenario {
        let mut s = self.clone();
        if case.ips.len() == s.ips.count {
            s.ips.per_ips = case.ips.clone();
        }
        s
    }

    /// The case or flight called `name`.
    pub fn case(&self, name: &str) -> Result<&Case, ScenarioError> {
        self.cases
            .iter()
            .chain(&self.flights)
            .find(|c| c.name == name)
            .ok_or_else(|| ScenarioError::UnknownCase {
                file: self.source.clone(),
                name: name.into(),
                known: self
                    .cases
                    .iter()
                    .chain(&self.flights)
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
            self.ips.mass_of(k),
            Vector3::new(u.pack_length_m, u.pack_width_m, u.pack_thickness_m),
        );
        let rot = self.ips.azimuth_rotation(k).to_rotation_matrix();
        MassProperties {
            mass_kg: principal.mass_kg,
            inertia_kg_m2: mass::rotate(rot.matrix(), &principal.inertia_kg_m2),
        }
    }

    /// The fixture's pack inertia about its hinge line, I_h = J_xx,central + m d² (kg·m²),
    /// the inertia the hinge law is given per unit of (paper eq. 8).
    pub fn unfold_hinge_inertia_kg_m2(&self) -> f64 {
        self.unfold_hinge_inertia_of(usize::MAX)
    }

    /// Inertia of pack `k` about its hinge line, kg·m² (its own mass; see
    /// [`Scenario::unfold_hinge_inertia_kg_m2`] for the fixture's).
    pub fn unfold_hinge_inertia_of(&self, k: usize) -> f64 {
        // The cuboid's own J_xx: the azimuth turns the pack about x, which leaves it as it is.
        let u = &self.unfold;
        let mp = mass::cuboid(
            self.ips.mass_of(k),
            Vector3::new(u.pack_length_m, u.pack_width_m, u.pack_thickness_m),
        );
        mp.inertia_kg_m2[(0, 0)] + mp.mass_kg * u.com_lever_m.powi(2)
    }

    /// The hinge spring and damper of pack `k`, physical: k = I_h K s_k (N·m/rad) and
    /// c = I_h Ξ d_k (N·m·s/rad), with I_h the fixture's pack ([`Scenario::unfold_hinge_inertia_kg_m2`])
    /// — a hinge keeps its spring when a case gives its pack another mass — and s_k, d_k the
    /// case's factors.
    pub fn unfold_hinge_spring_of(&self, k: usize) -> (f64, f64) {
        let i_h = self.unfold_hinge_inertia_kg_m2();
        (
            i_h * self.unfold.stiffness_per_s2 * self.ips.spring_scale_of(k),
            i_h * self.unfold.damping_per_s * self.ips.damper_scale_of(k),
        )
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

    /// Mass properties of an inflated IPS of the fixture's mass (model E), in its own frame.
    pub fn expand_ips_mass_properties(&self) -> MassProperties {
        self.expand_ips_mass_properties_of(usize::MAX)
    }

    /// Mass properties of inflated IPS `k` (model E), in its own frame.
    pub fn expand_ips_mass_properties_of(&self, k: usize) -> MassProperties {
        let (m, r) = (self.ips.mass_of(k), self.expand.sphere_radius_m);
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
                    (self.expand_ips_mass_properties_of(k), com)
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
