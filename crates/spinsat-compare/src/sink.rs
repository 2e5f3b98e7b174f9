//! Energy-sink theory for an axisymmetric spinner (docs/physics.md §13): with angular
//! momentum H constant, the rotational energy T = (H²/2)(cos²θ/I_s + sin²θ/I_t) fixes the
//! nutation angle θ; a sink that removes energy moves θ by θ̇ = 2 I_s I_t Ṫ /
//! (H² sin 2θ (I_s − I_t)). Integrated with a run's own energy series this predicts θ(t);
//! its end state (θ = 90°) is the spin about a transverse axis, ω_f = H/I_t.

/// A rigid axisymmetric body with angular momentum `h`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spinner {
    /// Moment about the symmetry (spin) axis, kg·m².
    pub i_s_kg_m2: f64,
    /// Transverse moment, kg·m².
    pub i_t_kg_m2: f64,
    /// |H|, N·m·s.
    pub h_n_m_s: f64,
}

impl Spinner {
    /// T(θ), J.
    pub fn energy_j(&self, theta_rad: f64) -> f64 {
        let (c, s) = (theta_rad.cos(), theta_rad.sin());
        0.5 * self.h_n_m_s.powi(2) * (c * c / self.i_s_kg_m2 + s * s / self.i_t_kg_m2)
    }

    /// θ(T): cos²θ = (2T/H² − 1/I_t)/(1/I_s − 1/I_t), clamped to [0, 90°].
    pub fn angle_rad(&self, energy_j: f64) -> f64 {
        let (a, b) = (1.0 / self.i_s_kg_m2, 1.0 / self.i_t_kg_m2);
        let c2 = (2.0 * energy_j / self.h_n_m_s.powi(2) - b) / (a - b);
        c2.clamp(0.0, 1.0).sqrt().acos()
    }

    /// θ̇ from Ṫ (the energy-sink relation).
    pub fn angle_rate(&self, theta_rad: f64, energy_rate_w: f64) -> f64 {
        2.0 * self.i_s_kg_m2 * self.i_t_kg_m2 * energy_rate_w
            / (self.h_n_m_s.powi(2) * (2.0 * theta_rad).sin() * (self.i_s_kg_m2 - self.i_t_kg_m2))
    }

    /// θ(t) predicted from an energy series: θ(T(θ0) + E(t) − E(0)) — the energy-sink
    /// relation integrated, the sink's loss taken from the run itself.
    pub fn predict(&self, theta0_rad: f64, energy_j: &[f64]) -> Vec<f64> {
        let (t0, e0) = (
            self.energy_j(theta0_rad),
            energy_j.first().copied().unwrap_or(0.0),
        );
        energy_j
            .iter()
            .map(|e| self.angle_rad(t0 + e - e0))
            .collect()
    }

    /// The end state of a complete flip from θ0: (ω_f = H/I_t, T_f/T_0).
    pub fn flip(&self, theta0_rad: f64) -> (f64, f64) {
        let t_f = 0.5 * self.h_n_m_s.powi(2) / self.i_t_kg_m2;
        (
            self.h_n_m_s / self.i_t_kg_m2,
            t_f / self.energy_j(theta0_rad),
        )
    }
}

/// How a sink's dissipation grows with θ beyond small angles (docs/physics.md §13): a
/// quasi-static response of fixed impedance at the body-frame rate λ_n cos θ.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Law {
    /// First-order forcing ∝ ω_s ω_t (model E's out-of-plane motion): θ̇ = σ sinθ cos³θ.
    Linear,
    /// Second-order forcing ∝ ω_t² (model U's in-plane hinges): θ̇ = κ sin³θ cosθ.
    Cubic,
}

impl Law {
    /// ∫ dθ / (sinθ cos³θ) = ln tanθ + ½ tan²θ, or ∫ dθ / (sin³θ cosθ) = ln tanθ − 1/(2 tan²θ).
    fn primitive(self, theta_rad: f64) -> f64 {
        let t = theta_rad.tan();
        match self {
            Law::Linear => t.ln() + 0.5 * t * t,
            Law::Cubic => t.ln() - 0.5 / (t * t),
        }
    }

    /// Time for θ to grow from θ0 to θ at the rate coefficient `rate` (σ in 1/s, or κ in
    /// 1/(s·rad²)); infinite for a rate ≤ 0.
    pub fn time_s(self, rate: f64, theta0_rad: f64, theta_rad: f64) -> f64 {
        if rate <= 0.0 {
            return f64::INFINITY;
        }
        (self.primitive(theta_rad) - self.primitive(theta0_rad)) / rate
    }
}

/// Least-squares slope of ln x against t over the rows with t in [t_from, t_to] (the growth
/// rate of an exponential), 1/s.
pub fn log_slope(t_s: &[f64], x: &[f64], t_from_s: f64, t_to_s: f64) -> f64 {
    let pts: Vec<(f64, f64)> = t_s
        .iter()
        .zip(x)
        .filter(|(t, v)| **t >= t_from_s && **t <= t_to_s && **v > 0.0)
        .map(|(t, v)| (*t, v.ln()))
        .collect();
    let n = pts.len() as f64;
    if n < 2.0 {
        return f64::NAN;
    }
    let (mt, my) = pts
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
    let (sxy, sxx) = pts.iter().fold((0.0, 0.0), |a, p| {
        (a.0 + (p.0 - mt) * (p.1 - my), a.1 + (p.0 - mt).powi(2))
    });
    sxy / sxx
}

/// The deployed composite of `case` as a spinner with angular momentum `h`: its moments
/// about x and transverse at its spinning equilibrium (docs/physics.md §13). Model U: every
/// hinge at α = 0. Model E: every IPS on its e_k at the radius where spring and tie hold
/// it on its circle, m Ω² r = k_p (r − r_a) + k_stop (r − r_a,tie − L)⁺ (k_p the spring's
/// in-plane stiffness), Ω = h / I_s solved with it.
pub fn deployed_spinner(
    scenario: &spinsat_scenario::Scenario,
    case: &spinsat_scenario::Case,
    h_n_m_s: f64,
) -> Spinner {
    use nalgebra::{Matrix3, Vector3};
    use spinsat_scenario::{ModelKind, Pose};
    let s = &scenario.for_case(case);
    let moments = |j: &Matrix3<f64>| (j[(0, 0)], j[(1, 1)].max(j[(2, 2)]));
    let (i_s, i_t) = match case.model {
        ModelKind::Unfold => moments(&s.composite(ModelKind::Unfold, Pose::Deployed).2),
        ModelKind::Expand => {
            let e = &s.expand;
            let at = |r: f64| {
                let mut j = s.satellite.inertia_kg_m2;
                for k in 0..s.ips.count {
                    let mp = s.expand_ips_mass_properties_of(k);
                    let p: Vector3<f64> = s.ips.radial(k) * r;
                    j += mp.inertia_kg_m2
                        + (Matrix3::identity() * p.norm_squared() - p * p.transpose()) * mp.mass_kg;
                }
                moments(&j)
            };
            let (m, kp) = (s.ips.mass_kg, e.stiffness[(1, 1)]);
            let (ra, reach) = (e.anchor_radius_m, e.tie_radius_m + e.tie_length_m);
            let mut r = ra;
            for _ in 0..50 {
                let w2 = (h_n_m_s / at(r).0).powi(2);
                let free = ra * kp / (kp - m * w2);
                r = if free > reach {
                    let k = kp + e.stop_stiffness_n_per_m;
                    (kp * ra + e.stop_stiffness_n_per_m * reach) / (k - m * w2)
                } else {
                    free
                };
            }
            at(r)
        }
    };
    Spinner {
        i_s_kg_m2: i_s,
        i_t_kg_m2: i_t,
        h_n_m_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: Spinner = Spinner {
        i_s_kg_m2: 32.0,
        i_t_kg_m2: 52.0,
        h_n_m_s: 300.0,
    };

    #[test]
    fn energy_and_angle_invert_each_other_and_flip_ends_on_the_major_axis() {
        for th in [1e-3, 0.1, 0.7, 1.5] {
            assert!((S.angle_rad(S.energy_j(th)) - th).abs() < 1e-9, "{th}");
        }
        let (w, ratio) = S.flip(0.0);
        assert!((w - 300.0 / 52.0).abs() < 1e-12 && (ratio - 32.0 / 52.0).abs() < 1e-12);
        // θ̇ = Ṫ / (dT/dθ): against a finite difference of T(θ).
        let th = 0.4;
        let dt_dth = (S.energy_j(th + 1e-6) - S.energy_j(th - 1e-6)) / 2e-6;
        assert!((S.angle_rate(th, -2.0) - (-2.0 / dt_dth)).abs() < 1e-7);
    }

    #[test]
    fn the_laws_integrate_their_rates() {
        // d/dθ of the primitive is 1 / (the law's θ̇ / rate).
        for (law, rate) in [(Law::Linear, 0.3), (Law::Cubic, 0.02)] {
            let (a, b) = (0.3, 0.3001);
            let dt = law.time_s(rate, a, b);
            let th: f64 = 0.30005;
            let theta_dot = match law {
                Law::Linear => rate * th.sin() * th.cos().powi(3),
                Law::Cubic => rate * th.sin().powi(3) * th.cos(),
            };
            assert!((dt - 1e-4 / theta_dot).abs() < 1e-6 * dt, "{law:?}");
        }
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
        let x: Vec<f64> = t.iter().map(|t| 2.0 * (0.05 * t).exp()).collect();
        assert!((log_slope(&t, &x, 1.0, 8.0) - 0.05).abs() < 1e-12);
    }
}
