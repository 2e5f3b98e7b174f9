//! The validated parameter types: satellite, IPS set, model U and E parameters, cases.

use nalgebra::{Matrix3, Matrix6, UnitQuaternion, Vector3};
use serde::Deserialize;

use crate::mass::MassProperties;

/// Which of the paper's two deployment models a working condition uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize, serde::Serialize)]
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
    /// Mass of each IPS, kg (the fixture's; a case may give one IPS another, see
    /// [`IpsSet::mass_of`]).
    pub mass_kg: f64,
    /// Per IPS, in a scenario made for one case ([`crate::Scenario::for_case`]): the case's
    /// `[[case.ips]]` entries; in the fixture's scenario, the nominal IPS.
    pub per_ips: Vec<IpsCase>,
}

impl IpsSet {
    /// Mass of IPS `k`, kg.
    pub fn mass_of(&self, k: usize) -> f64 {
        self.per_ips.get(k).map_or(self.mass_kg, |i| i.mass_kg)
    }

    /// Factor on the spring of IPS `k` (model U hinge K, model E 6-DOF K).
    pub fn spring_scale_of(&self, k: usize) -> f64 {
        self.per_ips.get(k).map_or(1.0, |i| i.stiffness_scale)
    }

    /// Factor on the damper of IPS `k` (model U hinge Ξ, model E 6-DOF Ξ).
    pub fn damper_scale_of(&self, k: usize) -> f64 {
        self.per_ips.get(k).map_or(1.0, |i| i.damping_scale)
    }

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

/// Model U parameters: each IPS a cuboid pack on a hinge along x (docs/physics.md §3).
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

/// Model E parameters: each IPS a free sphere tied by a 6-DOF spring and a stop (docs/physics.md §4).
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
    /// Model U: a hinge locks when its angle first reaches 0 (the deployed pose), an
    /// instantaneous inelastic lock whose impulse reaches the satellite.
    pub latch: bool,
    /// What is different for each IPS in this case (one entry per IPS, in order; the
    /// fixture's values where the case says nothing).
    pub ips: Vec<IpsCase>,
    /// A whole flight's stages (a `[[flight]]`): cover separations and the start of the
    /// deployment; None for a deployment case (`[[case]]`).
    pub flight: Option<super::FlightPlan>,
}

/// One IPS in one case: the case's `[[case.ips]]` entry, or the fixture's values.
#[derive(Clone, Debug, PartialEq)]
pub struct IpsCase {
    /// Never released (a stuck IPS stays in its stowed pose for the whole run).
    pub stuck: bool,
    /// Released this much after k·te, s.
    pub release_delay_s: f64,
    /// Factor on the IPS's spring: model U the hinge stiffness K, model E the 6-DOF
    /// stiffness K (not the stop).
    pub stiffness_scale: f64,
    /// Factor on its damper: model U the hinge damping Ξ, model E the 6-DOF damping Ξ (not
    /// the stop).
    pub damping_scale: f64,
    /// Its mass, kg (its inertia scales with it: the shape is the fixture's).
    pub mass_kg: f64,
}

impl IpsCase {
    /// The fixture's IPS: released on time, nominal spring, damper and mass.
    pub fn nominal(mass_kg: f64) -> IpsCase {
        IpsCase {
            stuck: false,
            release_delay_s: 0.0,
            stiffness_scale: 1.0,
            damping_scale: 1.0,
            mass_kg,
        }
    }

    /// Whether it differs from the nominal IPS of mass `mass_kg`.
    pub fn is_nominal(&self, mass_kg: f64) -> bool {
        *self == IpsCase::nominal(mass_kg)
    }
}

/// How a dispersed field is drawn in a Monte Carlo study.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Law {
    /// The nominal value plus σ·z, z standard normal, |z| ≤ `clip_sigma` when given (the
    /// draw is redrawn beyond it); with `relative`, σ is a fraction of the nominal.
    Normal {
        /// Standard deviation (absolute, or relative to the nominal).
        sigma: f64,
        /// σ is relative to the nominal value.
        relative: bool,
        /// Largest |z| kept, if any.
        clip_sigma: Option<f64>,
    },
    /// A value uniform in [low, high] (absolute).
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
}

/// A `[[dispersion]]` of the fixture: which field a Monte Carlo study draws, and how.
#[derive(Clone, Debug, PartialEq)]
pub struct Dispersion {
    /// The field path, as validation messages name it (`ips.mass_kg`,
    /// `unfold.stiffness_per_s2`, `satellite.omega0_rad_s[1]`); `ips[*].<field>` is drawn
    /// once per IPS, for the fields a case may set per IPS (`release_delay_s`,
    /// `stiffness_scale`, `damping_scale`, `mass_kg`).
    pub path: String,
    /// How it is drawn.
    pub law: Law,
}

impl Dispersion {
    /// Whether the field is drawn once per IPS (`ips[*].…`).
    pub fn per_ips(&self) -> bool {
        self.path.starts_with("ips[*].")
    }
}

impl Case {
    /// Release time of IPS `k` (0-based): k·te plus its delay (plus a flight's deployment
    /// start), s; +∞ for a stuck IPS.
    pub fn release_time_s(&self, k: usize) -> f64 {
        let start = self.flight.as_ref().map_or(0.0, |f| f.deploy_s);
        match self.ips.get(k) {
            Some(i) if i.stuck => f64::INFINITY,
            Some(i) => start + k as f64 * self.interval_s + i.release_delay_s,
            None => start + k as f64 * self.interval_s,
        }
    }

    /// Whether this is a whole flight (`[[flight]]`) rather than a deployment case.
    pub fn is_flight(&self) -> bool {
        self.flight.is_some()
    }

    /// Whether any IPS differs from the fixture's in this case (stuck, late, another
    /// spring, damper or mass).
    pub fn is_off_nominal(&self, nominal_mass_kg: f64) -> bool {
        self.ips.iter().any(|i| !i.is_nominal(nominal_mass_kg))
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
