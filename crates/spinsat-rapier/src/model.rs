//! The scenario's parameters turned into rigid bodies: mass properties from parry shapes,
//! attachment points, spring and stop coefficients. Only *parameters* are read from the
//! scenario (masses, dimensions, geometry points, coefficients, times); every mass property
//! is computed here from parry3d-f64 shapes, independently of `spinsat_scenario::mass`.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Matrix3, Matrix6, UnitQuaternion, Vector3};
use parry3d_f64::mass_properties::MassProperties;
use parry3d_f64::shape::{Ball, Cuboid, Cylinder, Shape};
use rapier3d_f64::prelude::{Pose, Rotation};
use spinsat_scenario::{Case, IpsCase, IpsShape, Scenario};

use crate::convert::{m_from, m_to, v_from, v_to};
use crate::settings::Deadline;

/// Relative thickness t/R_s of the two-ball thin shell: inertia error (5/12)(t/R)² ≈ 4e-11,
/// rounding of the difference of the two balls ≈ 1e-16·R/t ≈ 5e-12.
const SHELL_RELATIVE_THICKNESS: f64 = 1e-5;

/// Mass, centre of mass and central inertia of a body in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Inertial {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass in the body frame, m.
    pub com_m: Vector3<f64>,
    /// Inertia about the centre of mass, in the body frame, kg·m².
    pub inertia_kg_m2: Matrix3<f64>,
}

impl Inertial {
    /// From parry mass properties (computed at unit mass), rescaled to the exact `mass_kg` of
    /// the fixture: the shape gives the mass distribution, the fixture the mass.
    fn from_parry(mp: &MassProperties, mass_kg: f64) -> Inertial {
        let scale = mass_kg / mp.mass();
        Inertial {
            mass_kg,
            com_m: v_from(mp.local_com),
            inertia_kg_m2: symmetrize(&m_from(&mp.reconstruct_inertia_matrix())) * scale,
        }
    }

    /// parry mass properties of this body (rapier's `additional_mass_properties`).
    pub fn to_parry(self) -> MassProperties {
        MassProperties::with_inertia_matrix(
            v_to(&self.com_m),
            self.mass_kg,
            m_to(&self.inertia_kg_m2),
        )
    }

    /// The same body placed at `offset_m` with attitude `rot` in a parent frame.
    pub fn placed(&self, offset_m: &Vector3<f64>, rot: &UnitQuaternion<f64>) -> Inertial {
        let r = rot.to_rotation_matrix();
        Inertial {
            mass_kg: self.mass_kg,
            com_m: offset_m + r * self.com_m,
            inertia_kg_m2: symmetrize(&(r.matrix() * self.inertia_kg_m2 * r.matrix().transpose())),
        }
    }

    /// Composite of several bodies given in one frame (parallel-axis theorem).
    pub fn composite(parts: &[Inertial]) -> Inertial {
        let mass_kg: f64 = parts.iter().map(|p| p.mass_kg).sum();
        let com_m = parts
            .iter()
            .map(|p| p.com_m * p.mass_kg)
            .sum::<Vector3<f64>>()
            / mass_kg;
        let mut inertia_kg_m2 = Matrix3::zeros();
        for p in parts {
            let d = p.com_m - com_m;
            inertia_kg_m2 += p.inertia_kg_m2
                + p.mass_kg * (Matrix3::identity() * d.norm_squared() - d * d.transpose());
        }
        Inertial {
            mass_kg,
            com_m,
            inertia_kg_m2: symmetrize(&inertia_kg_m2),
        }
    }
}

fn symmetrize(m: &Matrix3<f64>) -> Matrix3<f64> {
    (m + m.transpose()) * 0.5
}

/// The satellite: a parry `Cylinder` (built along its local y) rotated so that its axis is
/// B0's x — unless the fixture gives the satellite's inertia explicitly
/// (`satellite.inertia_kg_m2`), which then replaces the cylinder's (the mass and the CoM at
/// B0's origin stay).
fn satellite_inertial(scenario: &Scenario) -> Inertial {
    let mut body = satellite_cylinder(scenario);
    if let Some(given) = &scenario.satellite.inertia_given_kg_m2 {
        body.inertia_kg_m2 = symmetrize(given);
    }
    body
}

/// The satellite as the parry cylinder of the fixture's mass, radius and height.
fn satellite_cylinder(scenario: &Scenario) -> Inertial {
    let s = &scenario.satellite;
    let volume_m3 = std::f64::consts::PI * s.radius_m.powi(2) * s.height_m;
    let cylinder = Cylinder::new(0.5 * s.height_m, s.radius_m);
    let y_to_x = Pose::from_rotation(Rotation::from_rotation_z(-FRAC_PI_2));
    let mp = cylinder
        .mass_properties(1.0 / volume_m3)
        .transform_by(&y_to_x);
    let mut body = Inertial::from_parry(&mp, s.mass_kg);
    body.com_m = Vector3::zeros();
    body
}

/// Model U pack k: a parry `Cuboid` 0.8 (x) × 0.5 (lever) × 0.05 m whose local y, z are
/// turned onto e_k, t_k (Bk at α = 0).
fn pack_inertial(scenario: &Scenario, k: usize, mass_kg: f64) -> Inertial {
    let u = &scenario.unfold;
    let half = Vector3::new(u.pack_length_m, u.pack_width_m, u.pack_thickness_m) * 0.5;
    let volume_m3 = u.pack_length_m * u.pack_width_m * u.pack_thickness_m;
    let mp = Cuboid::new(v_to(&half)).mass_properties(1.0 / volume_m3);
    let mut body = Inertial::from_parry(&mp, mass_kg)
        .placed(&Vector3::zeros(), &scenario.ips.azimuth_rotation(k));
    body.com_m = Vector3::zeros();
    body
}

/// Model E sphere: a thin shell as the difference of two parry `Ball`s whose radii straddle
/// R_s (error (5/12)(t/R_s)²), or a solid `Ball`.
fn sphere_inertial(scenario: &Scenario, mass_kg: f64) -> Inertial {
    let m = mass_kg;
    let r = scenario.expand.sphere_radius_m;
    let ball_volume = |radius: f64| 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    let mp = match scenario.expand.shape {
        IpsShape::SolidSphere => Ball::new(r).mass_properties(1.0 / ball_volume(r)),
        IpsShape::ThinShell => {
            let half_t = 0.5 * SHELL_RELATIVE_THICKNESS * r;
            let (outer, inner) = (r + half_t, r - half_t);
            // Unit shell mass: parry's subtraction zeroes masses below f32::EPSILON.
            let density = 1.0 / (ball_volume(outer) - ball_volume(inner));
            Ball::new(outer).mass_properties(density) - Ball::new(inner).mass_properties(density)
        }
    };
    let mut body = Inertial::from_parry(&mp, m);
    body.com_m = Vector3::zeros();
    body
}

/// Each IPS as `case` has it (its `[[case.ips]]` entry; the fixture's IPS otherwise): mass,
/// spring and damper factors, and (through `Case::release_time_s`) its release.
fn per_ips(scenario: &Scenario, case: &Case) -> Vec<IpsCase> {
    (0..scenario.ips.count)
        .map(|k| {
            case.ips
                .get(k)
                .cloned()
                .unwrap_or_else(|| IpsCase::nominal(scenario.ips.mass_kg))
        })
        .collect()
}

/// Everything model U needs, in SI units and B0 / Bk components.
#[derive(Clone, Debug)]
pub(crate) struct UnfoldModel {
    pub n: usize,
    pub satellite: Inertial,
    pub packs: Vec<Inertial>,
    /// Hinge points P_k in B0, m.
    pub hinge_m: Vec<Vector3<f64>>,
    /// Levers c_k from the hinge to the pack CoM, in Bk, m.
    pub lever_m: Vec<Vector3<f64>>,
    /// Pack inertia about its hinge line, kg·m².
    #[allow(dead_code)] // read by the tests
    pub hinge_inertia_kg_m2: Vec<f64>,
    /// Hinge spring k = I_h·K, N·m/rad.
    pub spring_n_m_per_rad: Vec<f64>,
    /// Hinge damper c = I_h·Ξ, N·m·s/rad.
    pub damper_n_m_s_per_rad: Vec<f64>,
    /// Stowed angle α0, rad.
    pub alpha0_rad: f64,
    /// Release times t_k, s.
    pub release_s: Vec<f64>,
    /// The hinges latch when they first reach α = 0 (docs/physics.md §10).
    pub latch: bool,
    /// Where a Richardson pair latches (one instant per hinge, +∞ for none); empty: each
    /// run latches where its hinge's angle changes sign.
    pub latch_at_s: Vec<f64>,
    pub initial: InitialState,
    /// What a run of the model may spend.
    pub deadline: Deadline,
}

/// Initial state of the satellite (and of the co-rotating stowed IPS).
#[derive(Clone, Copy, Debug)]
pub(crate) struct InitialState {
    pub r_m: Vector3<f64>,
    pub v_m_s: Vector3<f64>,
    pub q: UnitQuaternion<f64>,
    /// ω0 in B0, rad/s.
    pub w_rad_s: Vector3<f64>,
}

impl UnfoldModel {
    pub fn new(scenario: &Scenario, case: &Case) -> UnfoldModel {
        let n = scenario.ips.count;
        let u = &scenario.unfold;
        let per = per_ips(scenario, case);
        let packs: Vec<Inertial> = (0..n)
            .map(|k| pack_inertial(scenario, k, per[k].mass_kg))
            .collect();
        let lever_m: Vec<Vector3<f64>> = (0..n)
            .map(|k| scenario.ips.radial(k) * u.com_lever_m)
            .collect();
        let about_hinge = |p: &Inertial, c: &Vector3<f64>| {
            let j = p.inertia_kg_m2
                + p.mass_kg * (Matrix3::identity() * c.norm_squared() - c * c.transpose());
            j[(0, 0)]
        };
        let hinge_inertia_kg_m2: Vec<f64> = (0..n)
            .map(|k| about_hinge(&packs[k], &lever_m[k]))
            .collect();
        // The hinge law is per unit of the fixture's pack inertia (paper eq. 8): a hinge
        // keeps its spring when a case gives its pack another mass (docs/physics.md §7).
        let nominal_i_h: Vec<f64> = (0..n)
            .map(|k| {
                about_hinge(
                    &pack_inertial(scenario, k, scenario.ips.mass_kg),
                    &lever_m[k],
                )
            })
            .collect();
        UnfoldModel {
            deadline: Deadline::default(),
            n,
            satellite: satellite_inertial(scenario),
            hinge_m: (0..n)
                .map(|k| scenario.ips.radial(k) * u.hinge_radius_m)
                .collect(),
            spring_n_m_per_rad: (0..n)
                .map(|k| nominal_i_h[k] * u.stiffness_per_s2 * per[k].stiffness_scale)
                .collect(),
            damper_n_m_s_per_rad: (0..n)
                .map(|k| nominal_i_h[k] * u.damping_per_s * per[k].damping_scale)
                .collect(),
            hinge_inertia_kg_m2,
            packs,
            lever_m,
            alpha0_rad: u.stowed_angle_rad,
            release_s: case.release_times_s(n),
            latch: case.latch,
            latch_at_s: Vec::new(),
            initial: InitialState::new(scenario),
        }
    }

    /// Relative attitude δq(α) of a pack: rotation about x by α.
    pub fn relative_attitude(alpha_rad: f64) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha_rad)
    }

    /// Pack CoM in B0 at hinge angle α: P_k + δR(α)·c_k.
    pub fn pack_com_m(&self, k: usize, alpha_rad: f64) -> Vector3<f64> {
        self.hinge_m[k] + Self::relative_attitude(alpha_rad) * self.lever_m[k]
    }

    /// The satellite with the packs `locked` rigidly attached at the stowed angle, in B0.
    pub fn composite(&self, locked: &[bool]) -> Inertial {
        let mut parts = vec![self.satellite];
        for k in (0..self.n).filter(|&k| locked[k]) {
            let q = Self::relative_attitude(self.alpha0_rad);
            parts.push(self.packs[k].placed(&self.pack_com_m(k, self.alpha0_rad), &q));
        }
        Inertial::composite(&parts)
    }

    /// Spring potential Σ ½ k α² (locked packs included, at α0), J.
    pub fn spring_energy_j(&self, alpha_rad: &[f64]) -> f64 {
        alpha_rad
            .iter()
            .zip(&self.spring_n_m_per_rad)
            .map(|(a, k)| 0.5 * k * a * a)
            .sum()
    }
}

impl InitialState {
    fn new(scenario: &Scenario) -> InitialState {
        let s = &scenario.satellite;
        InitialState {
            r_m: s.position_m,
            v_m_s: s.velocity_m_s,
            q: s.attitude(),
            w_rad_s: s.omega0_rad_s,
        }
    }
}

/// Everything model E needs.
#[derive(Clone, Debug)]
pub(crate) struct ExpandModel {
    pub n: usize,
    pub satellite: Inertial,
    /// The inflated IPS, each with its case's mass.
    pub spheres: Vec<Inertial>,
    /// Stowed CoM of IPS k in B0, m (attitude B0).
    pub stowed_m: Vec<Vector3<f64>>,
    /// Spring anchors ξ_k in B0, m.
    pub anchor_m: Vec<Vector3<f64>>,
    /// Stop tie points a_k in B0, m.
    pub tie_m: Vec<Vector3<f64>>,
    /// Taut tie length L_max, m.
    pub tie_length_m: f64,
    /// Per IPS: 6×6 stiffness on (Δ, θ) (the fixture's times the case's factor).
    pub stiffness: Vec<Matrix6<f64>>,
    /// Per IPS: 6×6 damping on (Δ̇, ω_rel).
    pub damping: Vec<Matrix6<f64>>,
    /// Stop stiffness, N/m.
    pub stop_k_n_per_m: f64,
    /// Stop damping, N·s/m.
    pub stop_c_n_s_per_m: f64,
    /// Release times t_k, s.
    pub release_s: Vec<f64>,
    /// The state of the satellite (and its locked IPS) at `start_s`.
    pub initial: InitialState,
    /// Where a run starts, s: 0 for a case; a flight's deployment start when a stowed
    /// flight before it has left the satellite in `initial` (every IPS still locked).
    pub start_s: f64,
    /// What a run of the model may spend.
    pub deadline: Deadline,
}

impl ExpandModel {
    pub fn new(scenario: &Scenario, case: &Case) -> ExpandModel {
        let n = scenario.ips.count;
        let e = &scenario.expand;
        let per = per_ips(scenario, case);
        ExpandModel {
            deadline: Deadline::default(),
            n,
            satellite: satellite_inertial(scenario),
            spheres: per
                .iter()
                .map(|p| sphere_inertial(scenario, p.mass_kg))
                .collect(),
            stowed_m: (0..n)
                .map(|k| scenario.ips.radial(k) * e.stowed_radius_m)
                .collect(),
            anchor_m: (0..n)
                .map(|k| scenario.ips.radial(k) * e.anchor_radius_m)
                .collect(),
            tie_m: (0..n)
                .map(|k| scenario.ips.radial(k) * e.tie_radius_m)
                .collect(),
            tie_length_m: e.tie_length_m,
            stiffness: per
                .iter()
                .map(|p| e.stiffness * p.stiffness_scale)
                .collect(),
            damping: per.iter().map(|p| e.damping * p.damping_scale).collect(),
            stop_k_n_per_m: e.stop_stiffness_n_per_m,
            stop_c_n_s_per_m: e.stop_damping_n_s_per_m,
            release_s: case.release_times_s(n),
            initial: InitialState::new(scenario),
            start_s: 0.0,
        }
    }

    /// The satellite with the IPS `locked` rigidly attached at their stowed pose, in B0.
    pub fn composite(&self, locked: &[bool]) -> Inertial {
        let mut parts = vec![self.satellite];
        for k in (0..self.n).filter(|&k| locked[k]) {
            parts.push(self.spheres[k].placed(&self.stowed_m[k], &UnitQuaternion::identity()));
        }
        Inertial::composite(&parts)
    }

    /// How long a stop pulse is stepped finely after its tightening (unless it slackens
    /// first): 10 of the tie transient's slowest time constants (e⁻¹⁰ of it is left) —
    /// 1/(ζω_n) when underdamped or critical, 1/(ω_n(ζ − √(ζ² − 1))) when overdamped —
    /// or 10 periods when the stop is undamped.
    pub fn stop_pulse_window_s(&self) -> f64 {
        let mu = self.reduced_mass_kg();
        let (k, c) = (self.stop_k_n_per_m, self.stop_c_n_s_per_m);
        if k <= 0.0 {
            return 0.0;
        }
        let wn = (k / mu).sqrt();
        let zeta = c / (2.0 * (k * mu).sqrt());
        let tau = if zeta <= 0.0 {
            std::f64::consts::TAU / wn
        } else if zeta <= 1.0 {
            1.0 / (zeta * wn)
        } else {
            1.0 / (wn * (zeta - (zeta * zeta - 1.0).sqrt()))
        };
        10.0 * tau
    }

    /// Reduced mass of the lightest IPS and the satellite, kg (its tie is the stiffest
    /// oscillator).
    pub fn reduced_mass_kg(&self) -> f64 {
        let m = self
            .spheres
            .iter()
            .map(|s| s.mass_kg)
            .fold(f64::INFINITY, f64::min);
        1.0 / (1.0 / m + 1.0 / self.satellite.mass_kg)
    }

    /// Largest stable step of the explicit stop: the tie is a damped oscillator of the
    /// reduced mass μ (IPS and satellite), ω_n = √(k/μ), ζ = c/(2√(kμ)); symplectic Euler
    /// (rapier's integrator, forces held over the step) is stable for
    /// ω_n·h < 2(√(ζ² + 1) − ζ) and ζ·ω_n·h < 1.
    pub fn stop_stable_step_s(&self) -> f64 {
        let mu = self.reduced_mass_kg();
        let (k, c) = (self.stop_k_n_per_m, self.stop_c_n_s_per_m);
        if k <= 0.0 && c <= 0.0 {
            return f64::INFINITY;
        }
        let wn = (k / mu).sqrt();
        let zeta = if k > 0.0 {
            c / (2.0 * (k * mu).sqrt())
        } else {
            f64::INFINITY
        };
        let by_k = if k > 0.0 {
            2.0 * ((zeta * zeta + 1.0).sqrt() - zeta) / wn
        } else {
            f64::INFINITY
        };
        let by_c = if c > 0.0 { 2.0 * mu / c } else { f64::INFINITY };
        by_k.min(by_c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use spinsat_scenario::{ModelKind, Pose};

    fn close(a: &Matrix3<f64>, b: &Matrix3<f64>, rel: f64) -> bool {
        (a - b).abs().max() <= rel * b.abs().max()
    }

    // Oracle: spinsat_scenario's closed forms (independent of the parry shapes used here).

    #[test]
    fn parry_cylinder_is_the_solid_cylinder_about_x() {
        // The default fixture gives no inertia: the satellite is parry's cylinder as it is,
        // which must agree with the closed form J = m·diag(r²/2, (3r² + h²)/12, (3r² + h²)/12)
        // — an independent check (parry's differs from it in the last bits).
        let s = Scenario::paper();
        assert!(s.satellite.inertia_given_kg_m2.is_none());
        let case = s.case("unfold-te0.01").unwrap();
        let m = UnfoldModel::new(&s, case);
        assert_eq!(
            m.satellite,
            satellite_cylinder(&s),
            "parry's cylinder, as it is"
        );
        let expected = Matrix3::from_diagonal(&Vector3::new(27.0, 49.625, 49.625));
        assert!(
            close(&m.satellite.inertia_kg_m2, &expected, 1e-12),
            "{}",
            m.satellite.inertia_kg_m2
        );
        assert!(close(
            &m.satellite.inertia_kg_m2,
            &s.satellite.mass_properties().inertia_kg_m2,
            1e-12
        ));
        assert_eq!(m.satellite.mass_kg, 150.0);
    }

    #[test]
    fn an_inertia_the_fixture_gives_replaces_the_cylinder() {
        let text = spinsat_scenario::PAPER_FIXTURE_TOML.replacen(
            "mass_kg = 150.0",
            "mass_kg = 150.0\ninertia_kg_m2 = [[30.0, 0.5, 0.0], [0.5, 45.0, -0.2], [0.0, -0.2, 50.0]]",
            1,
        );
        let s = Scenario::from_toml_str(&text, "<test>").unwrap();
        let given = s.satellite.inertia_given_kg_m2.expect("given");
        for model in [
            UnfoldModel::new(&s, s.case("unfold-te0.01").unwrap()).satellite,
            ExpandModel::new(&s, s.case("expand-te0.01").unwrap()).satellite,
        ] {
            assert_eq!(model.inertia_kg_m2, given);
            assert_eq!(model.mass_kg, 150.0);
        }
    }

    #[test]
    fn parry_cuboid_packs_match_the_closed_form() {
        let s = Scenario::paper();
        let case = s.case("unfold-te0.01").unwrap();
        let m = UnfoldModel::new(&s, case);
        for k in 0..m.n {
            let closed = s.unfold_pack_mass_properties(k);
            assert!(
                close(&m.packs[k].inertia_kg_m2, &closed.inertia_kg_m2, 1e-12),
                "pack {k}"
            );
            assert!((m.hinge_inertia_kg_m2[k] - s.unfold_hinge_inertia_kg_m2()).abs() < 1e-14);
        }
        let (mass, com, j) = s.composite(ModelKind::Unfold, Pose::Stowed);
        let ours = m.composite(&vec![true; m.n]);
        assert!((ours.mass_kg - mass).abs() < 1e-12 && (ours.com_m - com).norm() < 1e-14);
        assert!(close(&ours.inertia_kg_m2, &j, 1e-12));
    }

    #[test]
    fn two_parry_balls_make_the_thin_shell() {
        let s = Scenario::paper();
        let case = s.case("expand-te0.01").unwrap();
        let m = ExpandModel::new(&s, case);
        let closed = s.expand_ips_mass_properties();
        assert!((m.spheres[0].mass_kg - closed.mass_kg).abs() < 1e-10);
        assert!(
            close(&m.spheres[0].inertia_kg_m2, &closed.inertia_kg_m2, 1e-9),
            "{}",
            m.spheres[0].inertia_kg_m2
        );
        let (mass, com, j) = s.composite(ModelKind::Expand, Pose::Stowed);
        let ours = m.composite(&vec![true; m.n]);
        assert!((ours.mass_kg - mass).abs() < 1e-9 && (ours.com_m - com).norm() < 1e-12);
        assert!(close(&ours.inertia_kg_m2, &j, 1e-9));
    }

    #[test]
    fn stop_limits_of_the_paper_fixture() {
        let s = Scenario::paper();
        let m = ExpandModel::new(&s, s.case("expand-te0.01").unwrap());
        // ω_n = √(k/μ) ≈ 7.1e3 rad/s, ζ ≈ 1: h < 2(√2 − 1)/ω_n ≈ 1.17e-4 s.
        let h = m.stop_stable_step_s();
        assert!((1.1e-4..1.2e-4).contains(&h), "{h}");
        // Ten decay times 2μ/c ≈ 0.14 ms.
        let w = m.stop_pulse_window_s();
        assert!((1.3e-3..1.6e-3).contains(&w), "{w}");
    }
}
