//! The disturbance a model reports is computed from the connection loads (recovered from
//! the IPS side); it must agree with what the satellite's own motion requires:
//! F_d = R0ᵀ m0 a0 and M_d = J0 ω̇0 + ω0 × J0 ω0, with a0 and ω̇0 taken here by central
//! differences of the reported velocities on a fine output grid.

use spinsat_newton_euler::{Model, Settings, simulate};
use spinsat_scenario::Scenario;

#[test]
fn consistency_disturbance_matches_satellite_motion() {
    let s = Scenario::paper();
    let (m0, j0) = (s.satellite.mass_kg, s.satellite.inertia_kg_m2);
    // Windows free of stop events (the expansion window ends before the first tightening).
    for (name, end) in [("unfold-te0.01", 0.3), ("expand-te0.01", 0.03)] {
        let mut case = s.case(name).unwrap().clone();
        case.end_s = end;
        // Releases on the grid of 1e-5 s; each row is checked against its neighbours.
        case.output_step_s = 1e-5;
        case.event_step_s = None;
        case.event_window_s = 0.0;
        for model in [Model::Coupled, Model::Paper] {
            let traj = simulate(&s, &case, model, &Settings::default()).unwrap();
            let (mut ef, mut em, mut fmax, mut mmax): (f64, f64, f64, f64) = (0.0, 0.0, 0.0, 0.0);
            let releases = case.release_times_s(s.ips.count);
            for w in traj.samples.windows(3) {
                let (a, b, c) = (&w[0], &w[1], &w[2]);
                // The accelerations jump at a release (lock load → spring load): a central
                // difference across one is meaningless.
                if releases.iter().any(|&t| t >= a.t_s && t <= c.t_s) {
                    continue;
                }
                let dt = c.t_s - a.t_s;
                let q = nalgebra::UnitQuaternion::new_normalize(b.bodies[0].q);
                let a0 = (c.bodies[0].v_m_s - a.bodies[0].v_m_s) / dt;
                let wd = (c.bodies[0].w_rad_s - a.bodies[0].w_rad_s) / dt;
                let wb = b.bodies[0].w_rad_s;
                let f = q.inverse() * a0 * m0;
                let m = j0 * wd + wb.cross(&(j0 * wb));
                ef = ef.max((f - b.fd_n).norm());
                em = em.max((m - b.md_n_m).norm());
                fmax = fmax.max(b.fd_n.norm());
                mmax = mmax.max(b.md_n_m.norm());
            }
            println!(
                "{name} {model:?}: |F_d − m0 a0| ≤ {ef:.2e} of {fmax:.2e} N, |M_d − …| ≤ {em:.2e} of {mmax:.2e} N·m"
            );
            assert!(
                ef <= 1e-6 * fmax && em <= 1e-6 * mmax,
                "{name} {model:?}: {ef:e} N, {em:e} N·m"
            );
        }
    }
}
