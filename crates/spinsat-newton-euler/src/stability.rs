//! The deployed steady spin linearised (docs/physics.md §13): the coupled model's equations
//! in body coordinates about the relative equilibrium ω0 = Ω x̂ (every hinge at α = 0, or
//! every IPS at its spinning equilibrium), their Jacobian by central differences, its
//! eigenvalues, and the nutation mode among them — whose real part is the growth rate of
//! the nutation angle while it is small.

use nalgebra::{Complex, DMatrix, DVector, Matrix3, Quaternion, Vector3};
use spinsat_scenario::{Case, ModelKind, Scenario};

use crate::SimError;
use crate::expand::Expand;
use crate::kin::{set_quat, set_v3, v3};
use crate::ode::HybridSystem;
use crate::record::Deploy;
use crate::unfold::Unfold;

/// The nutation mode of the deployed steady spin.
#[derive(Clone, Debug, PartialEq)]
pub struct NutationMode {
    /// `unfold` or `expand`.
    pub model: &'static str,
    /// Spin rate Ω of the steady spin, rad/s.
    pub spin_rate_rad_s: f64,
    /// The deployed composite's moments at the equilibrium: about x (I_s) and transverse
    /// (I_t, the larger of the other two), kg·m².
    pub i_s_kg_m2: f64,
    /// See `i_s_kg_m2`.
    pub i_t_kg_m2: f64,
    /// The rigid body's body-frame nutation rate (I_t − I_s)Ω/I_t, rad/s.
    pub rigid_rate_rad_s: f64,
    /// The mode's eigenvalue λ (Im > 0): Re λ is the growth rate σ of θ (1/s), Im λ its
    /// body-frame frequency (rad/s).
    pub eigenvalue: Complex<f64>,
    /// Every eigenvalue of the linearised system, sorted by imaginary then real part.
    pub eigenvalues: Vec<Complex<f64>>,
    /// max |ẋ| at the equilibrium (how well it is one).
    pub residual: f64,
    /// Radial CoM distance of each IPS at the equilibrium (model E), m.
    pub ips_radius_m: f64,
}

impl NutationMode {
    /// Growth rate σ = Re λ, 1/s.
    pub fn growth_rate_per_s(&self) -> f64 {
        self.eigenvalue.re
    }
}

/// The reduced system: body coordinates invariant under the rigid motions of the whole.
trait Reduced {
    fn dim(&self) -> usize;
    fn derivative(&mut self, x: &[f64]) -> Vec<f64>;
}

/// Model U: x = (R0ᵀv0, ω0, α_k, α̇_k).
struct UnfoldReduced {
    sys: Unfold,
    n: usize,
}

impl Reduced for UnfoldReduced {
    fn dim(&self) -> usize {
        6 + 2 * self.n
    }

    fn derivative(&mut self, x: &[f64]) -> Vec<f64> {
        let n = self.n;
        let mut y = vec![0.0; self.sys.dim()];
        set_quat(&mut y, 3, &Quaternion::identity());
        y[7..13].copy_from_slice(&x[..6]);
        y[13..13 + 2 * n].copy_from_slice(&x[6..]);
        let mut dy = vec![0.0; y.len()];
        self.sys.deriv(0.0, &y, &mut dy);
        let (v, w) = (v3(x, 0), v3(x, 3));
        let mut out = vec![0.0; x.len()];
        set_v3(&mut out, 0, &(v3(&dy, 7) - w.cross(&v)));
        set_v3(&mut out, 3, &v3(&dy, 10));
        out[6..].copy_from_slice(&dy[13..13 + 2 * n]);
        out
    }
}

/// Model E: x = (R0ᵀv0, ω0; per IPS R0ᵀ(r_k − r0), vec δq_k, R0ᵀ(v_k − v0), ω_k).
struct ExpandReduced {
    sys: Expand,
    n: usize,
}

impl ExpandReduced {
    fn full(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; 13 * (self.n + 1)];
        set_quat(&mut y, 3, &Quaternion::identity());
        y[7..13].copy_from_slice(&x[..6]);
        let v0 = v3(x, 0);
        for k in 0..self.n {
            let (b, i) = (13 * (k + 1), 6 + 12 * k);
            let phi = v3(x, i + 3);
            let w = (1.0 - phi.norm_squared()).max(0.0).sqrt();
            set_v3(&mut y, b, &v3(x, i));
            set_quat(&mut y, b + 3, &Quaternion::from_parts(w, phi));
            set_v3(&mut y, b + 7, &(v0 + v3(x, i + 6)));
            set_v3(&mut y, b + 10, &v3(x, i + 9));
        }
        y
    }
}

impl Reduced for ExpandReduced {
    fn dim(&self) -> usize {
        6 + 12 * self.n
    }

    fn derivative(&mut self, x: &[f64]) -> Vec<f64> {
        let y = self.full(x);
        let mut dy = vec![0.0; y.len()];
        self.sys.deriv(0.0, &y, &mut dy);
        let (v0, w0) = (v3(x, 0), v3(x, 3));
        let mut out = vec![0.0; x.len()];
        set_v3(&mut out, 0, &(v3(&dy, 7) - w0.cross(&v0)));
        set_v3(&mut out, 3, &v3(&dy, 10));
        let q0_dot = Quaternion::from_imag(w0) * 0.5;
        for k in 0..self.n {
            let (b, i) = (13 * (k + 1), 6 + 12 * k);
            let p = v3(x, i);
            let u = v3(x, i + 6);
            let qk = Quaternion::new(y[b + 3], y[b + 4], y[b + 5], y[b + 6]);
            let qk_dot = Quaternion::new(dy[b + 3], dy[b + 4], dy[b + 5], dy[b + 6]);
            let dq_dot = q0_dot.conjugate() * qk + qk_dot;
            set_v3(&mut out, i, &(u - w0.cross(&p)));
            set_v3(&mut out, i + 3, &dq_dot.imag());
            set_v3(
                &mut out,
                i + 6,
                &(v3(&dy, b + 7) - v3(&dy, 7) - w0.cross(&u)),
            );
            set_v3(&mut out, i + 9, &v3(&dy, b + 10));
        }
        out
    }
}

/// The Jacobian of `f` at `x` by central differences, the steps h and h/2 extrapolated
/// (error O(h⁴) plus round-off/h).
fn jacobian(f: &mut dyn Reduced, x: &[f64], scale: &[f64]) -> DMatrix<f64> {
    let n = f.dim();
    let mut j = DMatrix::zeros(n, n);
    for c in 0..n {
        let h = 1e-4 * scale[c];
        let mut column = |h: f64| {
            let (mut a, mut b) = (x.to_vec(), x.to_vec());
            a[c] += h;
            b[c] -= h;
            let (fa, fb) = (f.derivative(&a), f.derivative(&b));
            DVector::from_iterator(n, fa.iter().zip(&fb).map(|(p, m)| (p - m) / (2.0 * h)))
        };
        let (coarse, fine) = (column(h), column(h / 2.0));
        j.set_column(c, &((fine * 4.0 - coarse) / 3.0));
    }
    j
}

/// The deployed composite's inertia about the system CoM (at the origin, by symmetry) and
/// the moments (I_s about x, I_t the largest other).
fn moments(parts: &[(f64, Matrix3<f64>, Vector3<f64>)]) -> (f64, f64) {
    let mut j = Matrix3::zeros();
    for (m, jc, p) in parts {
        j += jc + (Matrix3::identity() * p.norm_squared() - p * p.transpose()) * *m;
    }
    (j[(0, 0)], j[(1, 1)].max(j[(2, 2)]))
}

/// The nutation mode of `case`'s deployed composite spinning with angular momentum `h`
/// (Ω = h / I_s): the coupled model linearised about its steady spin. The case's per-IPS
/// changes (masses, springs) count; every IPS is deployed (stuck ones too: this is the
/// nominal deployed state).
pub fn nutation_mode(
    scenario: &Scenario,
    case: &Case,
    h_n_m_s: f64,
) -> Result<NutationMode, SimError> {
    let s = &scenario.for_case(case);
    let n = s.ips.count;
    let mut omega = h_n_m_s / s.composite(case.model, spinsat_scenario::Pose::Deployed).2[(0, 0)];
    let (mut f, x, scale, parts, radius): (Box<dyn Reduced>, Vec<f64>, Vec<f64>, _, f64) =
        match case.model {
            ModelKind::Unfold => {
                let mut sys = Unfold::new(s, false);
                let mut y = vec![0.0; sys.dim()];
                for k in 0..n {
                    sys.release(k, &mut y);
                }
                let mut x = vec![0.0; 6 + 2 * n];
                x[3] = omega;
                let mut scale = vec![1.0; x.len()];
                scale[3] = omega.abs().max(1.0);
                let parts: Vec<_> = std::iter::once((
                    s.satellite.mass_kg,
                    s.satellite.inertia_kg_m2,
                    Vector3::zeros(),
                ))
                .chain((0..n).map(|k| {
                    let mp = s.unfold_pack_mass_properties(k);
                    (mp.mass_kg, mp.inertia_kg_m2, s.unfold_pack_com_m(k, 0.0))
                }))
                .collect();
                (Box::new(UnfoldReduced { sys, n }), x, scale, parts, 0.0)
            }
            ModelKind::Expand => {
                // The radius where spring and tie hold each IPS on its circle, and Ω with
                // it: a few fixed-point passes of Ω = h / I_s(r).
                let mut r = s.expand.anchor_radius_m;
                let mut red = None;
                for _ in 0..4 {
                    let (rr, e) = expand_equilibrium(s, omega, r);
                    r = rr;
                    let parts = expand_parts(s, r);
                    omega = h_n_m_s / moments(&parts).0;
                    red = Some(e);
                }
                let (x, e) = expand_state(s, red.expect("four passes"), omega, r);
                let mut scale = vec![1.0; x.len()];
                scale[3] = omega.abs().max(1.0);
                (Box::new(e), x, scale, expand_parts(s, r), r)
            }
        };
    let residual = f.derivative(&x).iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let j = jacobian(f.as_mut(), &x, &scale);
    let mut eig: Vec<Complex<f64>> = j.complex_eigenvalues().iter().copied().collect();
    eig.sort_by(|a, b| a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re)));
    let (i_s, i_t) = moments(&parts);
    let rigid = (i_t - i_s) * omega / i_t;
    let mode = eig
        .iter()
        .filter(|l| l.im > 0.0)
        .min_by(|a, b| {
            (a.im - rigid.abs())
                .abs()
                .total_cmp(&(b.im - rigid.abs()).abs())
        })
        .copied()
        .ok_or(SimError::Singular { t_s: 0.0 })?;
    Ok(NutationMode {
        model: case.model.as_str(),
        spin_rate_rad_s: omega,
        i_s_kg_m2: i_s,
        i_t_kg_m2: i_t,
        rigid_rate_rad_s: rigid,
        eigenvalue: mode,
        eigenvalues: eig,
        residual,
        ips_radius_m: radius,
    })
}

fn expand_parts(s: &Scenario, r: f64) -> Vec<(f64, Matrix3<f64>, Vector3<f64>)> {
    std::iter::once((
        s.satellite.mass_kg,
        s.satellite.inertia_kg_m2,
        Vector3::zeros(),
    ))
    .chain((0..s.ips.count).map(|k| {
        let mp = s.expand_ips_mass_properties_of(k);
        (mp.mass_kg, mp.inertia_kg_m2, s.ips.radial(k) * r)
    }))
    .collect()
}

/// The reduced state of the steady spin at rate Ω with every IPS at radius r (attitude B0,
/// co-rotating), and the model in the modes that hold there.
fn expand_state(s: &Scenario, mut sys: Expand, omega: f64, r: f64) -> (Vec<f64>, ExpandReduced) {
    let n = s.ips.count;
    let w = Vector3::x() * omega;
    let mut x = vec![0.0; 6 + 12 * n];
    x[3] = omega;
    for k in 0..n {
        let i = 6 + 12 * k;
        let p = s.ips.radial(k) * r;
        set_v3(&mut x, i, &p);
        set_v3(&mut x, i + 6, &w.cross(&p));
        set_v3(&mut x, i + 9, &w);
    }
    let probe = ExpandReduced {
        sys: Expand::new(s, false),
        n,
    };
    let y = probe.full(&x);
    sys.free_all(&y);
    (x, ExpandReduced { sys, n })
}

/// The radius where each IPS spins on its circle at Ω (its radial acceleration is the
/// centripetal one), by the secant method from `r0`.
fn expand_equilibrium(s: &Scenario, omega: f64, r0: f64) -> (f64, Expand) {
    let radial = |r: f64| {
        let (x, mut e) = expand_state(s, Expand::new(s, false), omega, r);
        let dx = e.derivative(&x);
        (s.ips.radial(0).dot(&v3(&dx, 6 + 6)), e.sys)
    };
    let (mut a, mut b) = (r0, r0 * (1.0 + 1e-6));
    let (mut fa, _) = radial(a);
    let (mut fb, mut sys) = radial(b);
    for _ in 0..60 {
        if fb == fa || fb.abs() < 1e-13 {
            break;
        }
        let c = b - fb * (b - a) / (fb - fa);
        (a, fa) = (b, fb);
        b = c;
        (fb, sys) = radial(b);
    }
    (b, sys)
}
