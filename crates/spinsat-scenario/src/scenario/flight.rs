//! The whole flight (docs/physics.md §11): the covers over the stowed IPS (`[[cover]]`) and
//! the stages of a `[[flight]]` — stowed flight, cover separations, deployment, free flight.

use nalgebra::{Matrix3, Vector3};

use super::Scenario;
use crate::mass::{self, MassProperties};

/// A cover over one stowed IPS (`[[cover]]`): a rigid body carried by the satellite until
/// it separates. Its inertia and CoM are given in the frame (x̂, e_k, t_k) of its IPS, so one
/// set of numbers serves every cover; while attached the cover's own frame is B0.
#[derive(Clone, Debug, PartialEq)]
pub struct Cover {
    /// The IPS it covers, 0-based (the fixture's `index` is 1-based).
    pub ips: usize,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Central inertia in the IPS frame (x̂, e_k, t_k), kg·m².
    pub inertia_ips_kg_m2: Matrix3<f64>,
    /// CoM in the IPS frame (x, radial, tangential), m.
    pub com_ips_m: Vector3<f64>,
    /// Relative speed the separation gives the cover's CoM along e_k, m/s.
    pub separation_speed_m_s: f64,
}

/// The stages of a flight (a `[[flight]]` entry): when each cover separates and when the
/// deployment starts.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightPlan {
    /// Separation instant of each cover, in the fixture's cover order, s (increasing, all
    /// before `deploy_s`).
    pub separation_s: Vec<f64>,
    /// Start of the deployment: IPS k is released at deploy_s + k·te (plus its delay), s.
    pub deploy_s: f64,
}

impl FlightPlan {
    /// Separation instants in time order with the cover each belongs to.
    pub fn separations(&self) -> Vec<(usize, f64)> {
        let mut s: Vec<(usize, f64)> = self.separation_s.iter().copied().enumerate().collect();
        s.sort_by(|a, b| a.1.total_cmp(&b.1));
        s
    }
}

impl Scenario {
    /// Mass properties of cover `c` in B0 (central inertia rotated from its IPS frame) and
    /// its CoM in B0.
    pub fn cover_mass_properties(&self, c: usize) -> (MassProperties, Vector3<f64>) {
        let cover = &self.covers[c];
        let rot = self.ips.azimuth_rotation(cover.ips).to_rotation_matrix();
        (
            MassProperties {
                mass_kg: cover.mass_kg,
                inertia_kg_m2: mass::rotate(rot.matrix(), &cover.inertia_ips_kg_m2),
            },
            rot * cover.com_ips_m,
        )
    }

    /// The separation direction of cover `c` in B0: e_k of its IPS.
    pub fn cover_separation_direction(&self, c: usize) -> Vector3<f64> {
        self.ips.radial(self.covers[c].ips)
    }

    /// A flight or a deployment case called `name` (flights are searched after cases).
    pub fn flight(&self, name: &str) -> Option<&super::Case> {
        self.flights.iter().find(|c| c.name == name)
    }
}
