//! Richardson extrapolation of two first-order runs on a common output grid:
//! x* = (r·x(h/r) − x(h)) / (r − 1), column by column; quaternions renormalized afterwards.

use nalgebra::{Quaternion, Vector3};
use spinsat_scenario::{BodyState, HingeState, Sample};

use crate::ReferenceError;

fn ex(fine: f64, coarse: f64, r: f64) -> f64 {
    (r * fine - coarse) / (r - 1.0)
}

fn ex3(fine: &Vector3<f64>, coarse: &Vector3<f64>, r: f64) -> Vector3<f64> {
    (fine * r - coarse) / (r - 1.0)
}

fn exq(fine: &Quaternion<f64>, coarse: &Quaternion<f64>, r: f64) -> Quaternion<f64> {
    // q and −q are the same attitude: extrapolate on the same hemisphere.
    let coarse = if fine.coords.dot(&coarse.coords) < 0.0 {
        -coarse
    } else {
        *coarse
    };
    let q = (fine * r - coarse) / (r - 1.0);
    q / q.norm()
}

/// Extrapolate every column of two sample lists on the same instants. The loads and the
/// spring energy are extrapolated too; callers that can recompute them from the
/// extrapolated state (model E) overwrite them.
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
        let bodies = f
            .bodies
            .iter()
            .zip(&c.bodies)
            .map(|(bf, bc)| BodyState {
                r_m: ex3(&bf.r_m, &bc.r_m, ratio),
                v_m_s: ex3(&bf.v_m_s, &bc.v_m_s, ratio),
                q: exq(&bf.q, &bc.q, ratio),
                w_rad_s: ex3(&bf.w_rad_s, &bc.w_rad_s, ratio),
            })
            .collect();
        let hinges = f
            .hinges
            .iter()
            .zip(&c.hinges)
            .map(|(hf, hc)| HingeState {
                alpha_rad: ex(hf.alpha_rad, hc.alpha_rad, ratio),
                alpha_dot_rad_s: ex(hf.alpha_dot_rad_s, hc.alpha_dot_rad_s, ratio),
            })
            .collect();
        out.push(Sample {
            t_s: f.t_s,
            bodies,
            hinges,
            fd_n: ex3(&f.fd_n, &c.fd_n, ratio),
            md_n_m: ex3(&f.md_n_m, &c.md_n_m, ratio),
            e_spring_j: ex(f.e_spring_j, c.e_spring_j, ratio),
        });
    }
    Ok(out)
}
