//! Mass properties of the shapes the scenario is built from, in closed form.
//!
//! Every inertia here is *central* (about the shape's own centre of mass) and resolved in
//! the shape's own principal frame; [`parallel_axis`] and [`rotate`] move it elsewhere.

use nalgebra::{Matrix3, Vector3};

/// Mass and central inertia of one rigid body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Central inertia tensor, kg·m², in the body's frame.
    pub inertia_kg_m2: Matrix3<f64>,
}

/// Solid cylinder whose axis is the body **x** axis:
/// J = diag(½ m r², m (3r² + h²)/12, m (3r² + h²)/12).
pub fn solid_cylinder_x(mass_kg: f64, radius_m: f64, height_m: f64) -> MassProperties {
    let axial = 0.5 * mass_kg * radius_m * radius_m;
    let transverse = mass_kg * (3.0 * radius_m * radius_m + height_m * height_m) / 12.0;
    MassProperties {
        mass_kg,
        inertia_kg_m2: Matrix3::from_diagonal(&Vector3::new(axial, transverse, transverse)),
    }
}

/// Solid cuboid with edge lengths `(a, b, c)` along the body x, y, z axes:
/// J = m/12 · diag(b² + c², a² + c², a² + b²).
pub fn cuboid(mass_kg: f64, edges_m: Vector3<f64>) -> MassProperties {
    let [a2, b2, c2] = [edges_m.x.powi(2), edges_m.y.powi(2), edges_m.z.powi(2)];
    MassProperties {
        mass_kg,
        inertia_kg_m2: Matrix3::from_diagonal(&Vector3::new(b2 + c2, a2 + c2, a2 + b2))
            * (mass_kg / 12.0),
    }
}

/// Thin spherical shell (a membrane) of radius r: J = ⅔ m r² · I.
pub fn thin_spherical_shell(mass_kg: f64, radius_m: f64) -> MassProperties {
    MassProperties {
        mass_kg,
        inertia_kg_m2: Matrix3::identity() * (2.0 / 3.0 * mass_kg * radius_m * radius_m),
    }
}

/// Solid sphere of radius r: J = ⅖ m r² · I.
pub fn solid_sphere(mass_kg: f64, radius_m: f64) -> MassProperties {
    MassProperties {
        mass_kg,
        inertia_kg_m2: Matrix3::identity() * (0.4 * mass_kg * radius_m * radius_m),
    }
}

/// Steiner's theorem: the inertia of a body of mass m about a point at `offset_m` from its
/// centre of mass, J + m (|d|² I − d dᵀ).
pub fn parallel_axis(
    central_kg_m2: &Matrix3<f64>,
    mass_kg: f64,
    offset_m: &Vector3<f64>,
) -> Matrix3<f64> {
    central_kg_m2
        + (Matrix3::identity() * offset_m.norm_squared() - offset_m * offset_m.transpose())
            * mass_kg
}

/// An inertia resolved in frame A, given the rotation R that maps frame-B vectors into A
/// and the inertia in B: J_A = R J_B Rᵀ.
pub fn rotate(rotation_b_to_a: &Matrix3<f64>, inertia_b: &Matrix3<f64>) -> Matrix3<f64> {
    rotation_b_to_a * inertia_b * rotation_b_to_a.transpose()
}

/// Mass, centre of mass and inertia about that centre of a set of bodies, each given by
/// its mass properties resolved in a common frame and its CoM position in that frame.
pub fn composite(bodies: &[(MassProperties, Vector3<f64>)]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let mass_kg: f64 = bodies.iter().map(|(mp, _)| mp.mass_kg).sum();
    let com_m = bodies
        .iter()
        .map(|(mp, r)| r * mp.mass_kg)
        .fold(Vector3::zeros(), |a, b| a + b)
        / mass_kg;
    let inertia = bodies.iter().fold(Matrix3::zeros(), |acc, (mp, r)| {
        acc + parallel_axis(&mp.inertia_kg_m2, mp.mass_kg, &(r - com_m))
    });
    (mass_kg, com_m, inertia)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn closed_form_cylinder_matches_paper_satellite() {
        // Paper Table 1: 150 kg, r = 0.6 m, h = 1.7 m.
        let mp = solid_cylinder_x(150.0, 0.6, 1.7);
        assert_relative_eq!(mp.inertia_kg_m2[(0, 0)], 27.0, epsilon = 1e-12);
        assert_relative_eq!(mp.inertia_kg_m2[(1, 1)], 49.625, epsilon = 1e-12);
        assert_relative_eq!(mp.inertia_kg_m2[(2, 2)], 49.625, epsilon = 1e-12);
    }

    #[test]
    fn closed_form_shell_is_between_sphere_and_point_ring() {
        // A shell carries all its mass at r: more inertia than the solid ball, less than
        // m r² (every mass element at distance ≤ r from any axis).
        let shell = thin_spherical_shell(2.0, 0.3).inertia_kg_m2[(0, 0)];
        let ball = solid_sphere(2.0, 0.3).inertia_kg_m2[(0, 0)];
        assert!(ball < shell && shell < 2.0 * 0.09);
        assert_relative_eq!(shell, 0.12, epsilon = 1e-15);
        assert_relative_eq!(ball, 0.072, epsilon = 1e-15);
    }

    #[test]
    fn closed_form_composite_of_two_point_like_cuboids() {
        // Two tiny cubes of 1 kg at ±1 m on y: I_x = I_z = 2 kg·m², I_y ≈ 0.
        let tiny = cuboid(1.0, Vector3::repeat(1e-6));
        let (m, c, j) = composite(&[
            (tiny, Vector3::new(0.0, 1.0, 0.0)),
            (tiny, Vector3::new(0.0, -1.0, 0.0)),
        ]);
        assert_eq!(m, 2.0);
        assert_relative_eq!(c.norm(), 0.0);
        assert_relative_eq!(j[(0, 0)], 2.0, epsilon = 1e-9);
        assert_relative_eq!(j[(1, 1)], 0.0, epsilon = 1e-9);
        assert_relative_eq!(j[(2, 2)], 2.0, epsilon = 1e-9);
    }
}
