//! Asymmetry and nutation (docs/physics.md §12), recomputed at every row from the body
//! states and the fixture's mass properties, for the composite of the bodies on board —
//! the satellite, the IPS and (in a flight) the covers not yet separated: its CoM offset
//! from the satellite's x axis, its products of inertia, the tilt of its spin principal axis
//! from body x, its spin-axis ratio, and the nutation angles between H (of the composite,
//! about its CoM) and body x or the spin principal axis.

use nalgebra::{Matrix3, Vector3};
use spinsat_scenario::{BodyState, Case, ModelKind, Scenario, Trajectory};

use crate::error::CompareError;
use crate::kinematics::unit;
use crate::resample::validate;

/// The metrics at every row.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AsymmetrySeries {
    /// Times, s.
    pub t_s: Vec<f64>,
    /// Distance of the composite CoM from the satellite's x axis, m.
    pub com_offset_m: Vec<f64>,
    /// Products of inertia (J_xy, J_xz, J_yz) of the composite about its CoM, B0, kg·m².
    pub products_kg_m2: Vec<Vector3<f64>>,
    /// Angle between body x and the principal axis nearest it, rad.
    pub principal_tilt_rad: Vec<f64>,
    /// Moment about that axis over the largest other.
    pub spin_axis_ratio: Vec<f64>,
    /// ∠(body x, H), rad.
    pub nutation_x_rad: Vec<f64>,
    /// ∠(spin principal axis, H), rad (the axis oriented so that it is ≤ 90°).
    pub nutation_rad: Vec<f64>,
    /// ω0·x̂, the satellite's spin rate, rad/s.
    pub spin_rate_rad_s: Vec<f64>,
    /// |H| of the composite about its CoM, N·m·s.
    pub h_n_m_s: Vec<f64>,
    /// The composite's principal moments at the first row: (about the spin principal axis,
    /// the largest other), kg·m².
    pub principal_moments_kg_m2: Vec<(f64, f64)>,
}

/// Extremes of a series over a window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Mean over the rows.
    pub mean: f64,
}

impl Range {
    fn of(x: &[f64]) -> Range {
        let n = x.len().max(1) as f64;
        Range {
            min: x.iter().copied().fold(f64::INFINITY, f64::min),
            max: x.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            mean: x.iter().sum::<f64>() / n,
        }
    }
}

impl AsymmetrySeries {
    /// Rows with t_from ≤ t ≤ t_to.
    fn window(&self, t_from_s: f64, t_to_s: f64) -> std::ops::Range<usize> {
        let a = self.t_s.partition_point(|&t| t < t_from_s);
        let b = self.t_s.partition_point(|&t| t <= t_to_s);
        a..b.max(a)
    }

    /// Extremes of `pick` over [t_from, t_to].
    pub fn range(
        &self,
        pick: impl Fn(&AsymmetrySeries, usize) -> f64,
        t_from_s: f64,
        t_to_s: f64,
    ) -> Range {
        let v: Vec<f64> = self
            .window(t_from_s, t_to_s)
            .map(|i| pick(self, i))
            .collect();
        Range::of(&v)
    }

    /// The largest |product of inertia| with x (J_xy, J_xz) over the rows.
    pub fn max_x_product_kg_m2(&self) -> f64 {
        self.products_kg_m2
            .iter()
            .map(|p| p.x.abs().max(p.y.abs()))
            .fold(0.0, f64::max)
    }
}

/// The metrics of `traj` (a run of `case`); `covers[i]` beside row i for a flight (a cover
/// is on board before its separation instant, gone from its row on).
pub fn asymmetry(
    scenario: &Scenario,
    case: &Case,
    traj: &Trajectory,
    covers: Option<&[Vec<BodyState>]>,
) -> Result<AsymmetrySeries, CompareError> {
    validate(traj, "trajectory")?;
    let s = &scenario.for_case(case);
    let n_ips = s.ips.count;
    if traj.n_ips() != n_ips {
        return Err(CompareError::BodyCount {
            what: "trajectory".into(),
            expected: n_ips + 1,
            found: traj.n_ips() + 1,
            detail: format!("the satellite and the scenario's {n_ips} IPS"),
        });
    }
    let mut props = vec![(s.satellite.mass_kg, s.satellite.inertia_kg_m2)];
    for k in 0..n_ips {
        let mp = match case.model {
            ModelKind::Unfold => s.unfold_pack_mass_properties(k),
            ModelKind::Expand => s.expand_ips_mass_properties_of(k),
        };
        props.push((mp.mass_kg, mp.inertia_kg_m2));
    }
    let seps = case
        .flight
        .as_ref()
        .map(|f| f.separation_s.clone())
        .unwrap_or_default();
    let mut out = AsymmetrySeries::default();
    for (i, sample) in traj.samples.iter().enumerate() {
        let t = sample.t_s;
        let mut bodies: Vec<(f64, Matrix3<f64>, BodyState)> = sample
            .bodies
            .iter()
            .zip(&props)
            .map(|(b, (m, j))| (*m, *j, *b))
            .collect();
        if let Some(c) = covers {
            for (d, b) in c[i].iter().enumerate() {
                if seps.get(d).is_some_and(|&ts| t < ts) {
                    let (mp, _) = s.cover_mass_properties(d);
                    bodies.push((mp.mass_kg, mp.inertia_kg_m2, *b));
                }
            }
        }
        let bad = |body: &str| CompareError::DegenerateQuaternion {
            what: "trajectory".into(),
            body: body.into(),
            t_s: t,
        };
        let q0 = unit(&sample.bodies[0].q).ok_or_else(|| bad("sat"))?;
        let mass: f64 = bodies.iter().map(|b| b.0).sum();
        let com = bodies.iter().map(|b| b.2.r_m * b.0).sum::<Vector3<f64>>() / mass;
        let vcom = bodies.iter().map(|b| b.2.v_m_s * b.0).sum::<Vector3<f64>>() / mass;
        let mut j_n = Matrix3::zeros();
        let mut h = Vector3::zeros();
        for (m, j, b) in &bodies {
            let q = unit(&b.q).ok_or_else(|| bad("a body on board"))?;
            let r = q.to_rotation_matrix();
            let d = b.r_m - com;
            j_n += r.matrix() * j * r.matrix().transpose()
                + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m;
            h += q * (j * b.w_rad_s) + d.cross(&(b.v_m_s - vcom)) * *m;
        }
        let r0 = q0.to_rotation_matrix();
        let j_b = r0.matrix().transpose() * j_n * r0.matrix();
        let off = q0.inverse() * (com - sample.bodies[0].r_m);
        let eig = j_b.symmetric_eigen();
        let (ix, _) = (0..3)
            .map(|c| (c, eig.eigenvectors.column(c)[0].abs()))
            .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a });
        let axis: Vector3<f64> = eig.eigenvectors.column(ix).into_owned();
        let i_s = eig.eigenvalues[ix];
        let i_t = (0..3)
            .filter(|&c| c != ix)
            .map(|c| eig.eigenvalues[c])
            .fold(f64::NEG_INFINITY, f64::max);
        let x_n = q0 * Vector3::x();
        let mut p_n = q0 * axis;
        if p_n.dot(&h) < 0.0 {
            p_n = -p_n;
        }
        let angle = |a: &Vector3<f64>| a.angle(&h);
        out.t_s.push(t);
        out.com_offset_m.push(off.yz().norm());
        out.products_kg_m2
            .push(Vector3::new(j_b[(0, 1)], j_b[(0, 2)], j_b[(1, 2)]));
        out.principal_tilt_rad.push(axis.x.abs().min(1.0).acos());
        out.spin_axis_ratio.push(i_s / i_t);
        out.nutation_x_rad.push(angle(&x_n));
        out.nutation_rad.push(angle(&p_n));
        out.spin_rate_rad_s.push(sample.bodies[0].w_rad_s.x);
        out.h_n_m_s.push(h.norm());
        out.principal_moments_kg_m2.push((i_s, i_t));
    }
    Ok(out)
}
