//! The covers of a flight (docs/physics.md §11) as the models carry them: rigid parts of the
//! satellite until they separate. Each attached cover adds its mass to the satellite's
//! equations exactly as a locked IPS does, and its lock load to F_d, M_d.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use spinsat_scenario::{Case, Scenario};

use crate::kin::{self, stack};

/// One cover, in B0.
#[derive(Clone, Debug)]
pub(crate) struct Part {
    pub m: f64,
    /// Central inertia in B0 (its frame is B0 while attached).
    pub j: Matrix3<f64>,
    /// CoM from the satellite CoM, B0.
    pub rho: Vector3<f64>,
    /// Separation direction e_k, B0.
    pub n: Vector3<f64>,
    /// Relative separation speed, m/s.
    pub dv: f64,
    pub attached: bool,
}

/// The covers a run carries (none for a deployment case).
#[derive(Clone, Debug, Default)]
pub(crate) struct Covers {
    pub parts: Vec<Part>,
}

impl Covers {
    /// The scenario's covers when `case` is a flight, else none.
    pub fn of(s: &Scenario, case: &Case) -> Covers {
        if !case.is_flight() {
            return Covers::default();
        }
        Covers {
            parts: (0..s.covers.len())
                .map(|c| {
                    let (mp, rho) = s.cover_mass_properties(c);
                    Part {
                        m: mp.mass_kg,
                        j: mp.inertia_kg_m2,
                        rho,
                        n: s.cover_separation_direction(c),
                        dv: s.covers[c].separation_speed_m_s,
                        attached: true,
                    }
                })
                .collect(),
        }
    }

    fn attached(&self) -> impl Iterator<Item = &Part> {
        self.parts.iter().filter(|p| p.attached)
    }

    /// Add the attached covers to the satellite's equations in the unknowns (R0ᵀv̇0, ω̇0):
    /// mass blocks [m I, −m[ρ]×; m[ρ]×, J + m[ρ]×ᵀ[ρ]×] and the velocity-product terms
    /// (−m ω×(ω×ρ), −ρ × m ω×(ω×ρ) − ω × Jω) on the right.
    pub fn add_to(
        &self,
        w0: &Vector3<f64>,
        mass: &mut Matrix6<f64>,
        rhs: Option<&mut Vector6<f64>>,
    ) {
        let mut f = Vector6::zeros();
        for p in self.attached() {
            let rx = kin::skew(&p.rho);
            let mut b = Matrix6::zeros();
            b.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(Matrix3::identity() * p.m));
            b.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-rx * p.m));
            b.fixed_view_mut::<3, 3>(3, 0).copy_from(&(rx * p.m));
            b.fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&(p.j + rx.transpose() * rx * p.m));
            *mass += b;
            let f_lin = -w0.cross(&w0.cross(&p.rho)) * p.m;
            f += stack(&f_lin, &(p.rho.cross(&f_lin) - w0.cross(&(p.j * w0))));
        }
        if let Some(rhs) = rhs {
            *rhs += f;
        }
    }

    /// The attached covers' lock loads on the satellite, added to F_d and M_d (B0), from
    /// the satellite's accelerations.
    pub fn loads(
        &self,
        a0: &Vector3<f64>,
        w0_dot: &Vector3<f64>,
        w0: &Vector3<f64>,
        fd: &mut Vector3<f64>,
        md: &mut Vector3<f64>,
    ) {
        for p in self.attached() {
            let a = a0 + w0_dot.cross(&p.rho) + w0.cross(&w0.cross(&p.rho));
            let f = a * p.m;
            *fd -= f;
            *md -= p.j * w0_dot + w0.cross(&(p.j * w0)) + p.rho.cross(&f);
        }
    }
}
