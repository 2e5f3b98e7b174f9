//! Richardson extrapolation of two first-order runs: x* = (r·x(h/r) − x(h)) / (r − 1), the
//! one combination every extrapolated quantity goes through — scalars, vectors and
//! quaternions component by component (quaternions on one hemisphere, renormalized), body
//! states, samples on a common output grid, and stop pulses.

use nalgebra::{Quaternion, Vector3};
use spinsat_scenario::{BodyState, HingeState, Sample};

use crate::ReferenceError;
use crate::run::Pulse;

/// A quantity of a first-order run that can be extrapolated from a fine and a coarse run.
pub(crate) trait Richardson {
    /// The extrapolation from `self` (the run at step h/r) and `coarse` (the run at step h),
    /// `ratio` = r.
    fn richardson(&self, coarse: &Self, ratio: f64) -> Self;
}

/// The combination itself.
pub(crate) fn combine(fine: f64, coarse: f64, ratio: f64) -> f64 {
    (ratio * fine - coarse) / (ratio - 1.0)
}

impl Richardson for f64 {
    fn richardson(&self, coarse: &f64, ratio: f64) -> f64 {
        combine(*self, *coarse, ratio)
    }
}

impl Richardson for Vector3<f64> {
    fn richardson(&self, coarse: &Vector3<f64>, ratio: f64) -> Vector3<f64> {
        self.zip_map(coarse, |f, c| combine(f, c, ratio))
    }
}

impl Richardson for Quaternion<f64> {
    fn richardson(&self, coarse: &Quaternion<f64>, ratio: f64) -> Quaternion<f64> {
        // q and −q are the same attitude: extrapolate on the same hemisphere.
        let coarse = if self.coords.dot(&coarse.coords) < 0.0 {
            -coarse
        } else {
            *coarse
        };
        let q = Quaternion::from(
            self.coords
                .zip_map(&coarse.coords, |f, c| combine(f, c, ratio)),
        );
        q / q.norm()
    }
}

impl Richardson for BodyState {
    fn richardson(&self, coarse: &BodyState, ratio: f64) -> BodyState {
        BodyState {
            r_m: self.r_m.richardson(&coarse.r_m, ratio),
            v_m_s: self.v_m_s.richardson(&coarse.v_m_s, ratio),
            q: self.q.richardson(&coarse.q, ratio),
            w_rad_s: self.w_rad_s.richardson(&coarse.w_rad_s, ratio),
        }
    }
}

impl Richardson for HingeState {
    fn richardson(&self, coarse: &HingeState, ratio: f64) -> HingeState {
        HingeState {
            alpha_rad: self.alpha_rad.richardson(&coarse.alpha_rad, ratio),
            alpha_dot_rad_s: self
                .alpha_dot_rad_s
                .richardson(&coarse.alpha_dot_rad_s, ratio),
        }
    }
}

/// Every column at the fine sample's instant. The loads and the spring energy are
/// extrapolated too; callers that can recompute them from the extrapolated state (model E)
/// overwrite them.
impl Richardson for Sample {
    fn richardson(&self, coarse: &Sample, ratio: f64) -> Sample {
        Sample {
            t_s: self.t_s,
            bodies: self
                .bodies
                .iter()
                .zip(&coarse.bodies)
                .map(|(f, c)| f.richardson(c, ratio))
                .collect(),
            hinges: self
                .hinges
                .iter()
                .zip(&coarse.hinges)
                .map(|(f, c)| f.richardson(c, ratio))
                .collect(),
            fd_n: self.fd_n.richardson(&coarse.fd_n, ratio),
            md_n_m: self.md_n_m.richardson(&coarse.md_n_m, ratio),
            e_spring_j: self.e_spring_j.richardson(&coarse.e_spring_j, ratio),
        }
    }
}

/// Instants, impulse and peak; the IPS of the fine pulse.
impl Richardson for Pulse {
    fn richardson(&self, coarse: &Pulse, ratio: f64) -> Pulse {
        Pulse {
            ips: self.ips,
            t_start_s: self.t_start_s.richardson(&coarse.t_start_s, ratio),
            t_end_s: self.t_end_s.richardson(&coarse.t_end_s, ratio),
            impulse_n_s: self.impulse_n_s.richardson(&coarse.impulse_n_s, ratio),
            peak_n: self.peak_n.richardson(&coarse.peak_n, ratio),
        }
    }
}

/// Extrapolate two sample lists on the same instants, row by row.
pub(crate) fn extrapolate(
    fine: &[Sample],
    coarse: &[Sample],
    ratio: f64,
) -> Result<Vec<Sample>, ReferenceError> {
    if fine.len() != coarse.len() {
        return Err(ReferenceError::Rapier {
            message: format!(
                "Richardson: the two runs have {} and {} rows",
                fine.len(),
                coarse.len()
            ),
        });
    }
    let mut out = Vec::with_capacity(fine.len());
    for (f, c) in fine.iter().zip(coarse) {
        if (f.t_s - c.t_s).abs() > 1e-12 * f.t_s.abs().max(1.0) {
            return Err(ReferenceError::Rapier {
                message: format!("Richardson: rows at {} s and {} s", f.t_s, c.t_s),
            });
        }
        out.push(f.richardson(c, ratio));
    }
    Ok(out)
}

/// Pulses extrapolated pairwise when both runs have the same pulses (same IPS in the same
/// order), else the fine run's.
pub(crate) fn extrapolate_pulses(fine: &[Pulse], coarse: &[Pulse], ratio: f64) -> Vec<Pulse> {
    if fine.len() != coarse.len() || fine.iter().zip(coarse).any(|(f, c)| f.ips != c.ips) {
        return fine.to_vec();
    }
    fine.iter()
        .zip(coarse)
        .map(|(f, c)| f.richardson(c, ratio))
        .collect()
}
