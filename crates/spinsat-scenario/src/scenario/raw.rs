//! The raw fixture, exactly as the TOML spells it. `deny_unknown_fields` everywhere: a
//! typo is an error naming the key, never a silently ignored value.

use serde::Deserialize;

use super::{IpsShape, ModelKind};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawScenario {
    pub(super) satellite: RawSatellite,
    pub(super) ips: RawIps,
    pub(super) unfold: RawUnfold,
    pub(super) expand: RawExpand,
    pub(super) case: Vec<RawCase>,
    #[serde(default)]
    pub(super) dispersion: Vec<RawDispersion>,
    #[serde(default)]
    pub(super) cover: Vec<RawCover>,
    #[serde(default)]
    pub(super) flight: Vec<RawCase>,
}

/// A `[[cover]]` entry: the cover over one stowed IPS (docs/physics.md §11).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCover {
    pub(super) index: i64,
    pub(super) mass_kg: f64,
    pub(super) inertia_kg_m2: [[f64; 3]; 3],
    pub(super) com_m: [f64; 3],
    pub(super) separation_speed_m_s: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSatellite {
    pub(super) mass_kg: f64,
    pub(super) radius_m: f64,
    pub(super) height_m: f64,
    pub(super) inertia_kg_m2: Option<[[f64; 3]; 3]>,
    pub(super) position_m: [f64; 3],
    pub(super) velocity_m_s: [f64; 3],
    pub(super) euler_deg: [f64; 3],
    pub(super) omega0_rad_s: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawIps {
    pub(super) count: i64,
    pub(super) mass_kg: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawUnfold {
    pub(super) hinge_radius_m: f64,
    pub(super) pack_length_m: f64,
    pub(super) pack_width_m: f64,
    pub(super) pack_thickness_m: f64,
    pub(super) com_lever_m: f64,
    pub(super) stowed_angle_deg: f64,
    pub(super) stiffness_per_s2: Option<f64>,
    pub(super) stiffness_n_m_per_rad: Option<f64>,
    pub(super) damping_per_s: Option<f64>,
    pub(super) damping_n_m_s_per_rad: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawExpand {
    pub(super) shape: IpsShape,
    pub(super) sphere_radius_m: f64,
    pub(super) stowed_radius_m: f64,
    pub(super) anchor_radius_m: f64,
    pub(super) tie_radius_m: f64,
    pub(super) tie_length_m: f64,
    pub(super) stiffness: RawStiffness,
    pub(super) damping: RawDamping,
    pub(super) stop: RawStop,
}

/// A 3×3 block given as a scalar (isotropic, s·I) or a full row-major array.
#[derive(Deserialize, Clone, Copy)]
#[serde(untagged)]
pub(super) enum RawBlock {
    Scalar(f64),
    Full([[f64; 3]; 3]),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawStiffness {
    pub(super) force_disp_n_per_m: RawBlock,
    pub(super) force_rot_n_per_rad: RawBlock,
    pub(super) torque_disp_n: RawBlock,
    pub(super) torque_rot_n_m_per_rad: RawBlock,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawDamping {
    pub(super) force_disp_n_s_per_m: RawBlock,
    pub(super) force_rot_n_s_per_rad: RawBlock,
    pub(super) torque_disp_n_s: RawBlock,
    pub(super) torque_rot_n_m_s_per_rad: RawBlock,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawStop {
    pub(super) stiffness_n_per_m: f64,
    pub(super) damping_n_s_per_m: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCase {
    pub(super) name: String,
    pub(super) model: ModelKind,
    pub(super) interval_s: f64,
    pub(super) end_s: f64,
    pub(super) output_step_s: f64,
    pub(super) event_step_s: Option<f64>,
    pub(super) event_window_s: Option<f64>,
    #[serde(default)]
    pub(super) latch: bool,
    #[serde(default)]
    pub(super) ips: Vec<RawIpsCase>,
    /// `[[flight]]` only: the separation instant of each cover, s.
    pub(super) separation_s: Option<Vec<f64>>,
    /// `[[flight]]` only: the start of the deployment, s.
    pub(super) deploy_s: Option<f64>,
}

/// A `[[case.ips]]` entry: what is different for one IPS in this case.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawIpsCase {
    pub(super) index: i64,
    #[serde(default)]
    pub(super) stuck: bool,
    pub(super) release_delay_s: Option<f64>,
    pub(super) stiffness_scale: Option<f64>,
    pub(super) damping_scale: Option<f64>,
    pub(super) mass_kg: Option<f64>,
}

/// A `[[dispersion]]` entry of a Monte Carlo study.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawDispersion {
    pub(super) path: String,
    pub(super) normal: Option<RawNormal>,
    pub(super) uniform: Option<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawNormal {
    pub(super) sigma: f64,
    #[serde(default)]
    pub(super) relative: bool,
    pub(super) clip_sigma: Option<f64>,
}
