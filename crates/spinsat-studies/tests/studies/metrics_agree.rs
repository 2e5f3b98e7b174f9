//! The streamed per-run metrics are the whole-trajectory numbers of spinsat-compare (the
//! report's and `spinsat compare`'s) on every default case, coupled and paper.

use spinsat_compare::{Loads, audit, deployment_duration, impulses, load_peaks};
use spinsat_newton_euler::Model;
use spinsat_scenario::Scenario;
use spinsat_studies::{Engine, metrics, run_metrics, target_settings};

fn close(what: &str, a: f64, b: f64, rel: f64) {
    assert!(
        (a - b).abs() <= rel * b.abs().max(1e-300),
        "{what}: streamed {a:e}, whole-trajectory {b:e}"
    );
}

#[test]
fn streamed_metrics_equal_the_whole_trajectory_metrics() {
    let s = Scenario::paper();
    for case in &s.cases {
        for model in [Model::Coupled, Model::Paper] {
            let what = format!("{} {}", case.name, model.as_str());
            let settings = target_settings(case.model);
            let traj = spinsat_newton_euler::simulate(&s, case, model, &settings).unwrap();
            let loads = Loads::from_case(&s, case, &traj).unwrap();
            let peaks = load_peaks(&loads);
            let imp = impulses(&loads);
            let dur = deployment_duration(&s, case, &traj).unwrap();
            let a = audit(&s, case, &traj).unwrap();
            let last = traj.samples.last().unwrap();
            let h = *a.series.angular_momentum_n_m_s.last().unwrap();
            let x = spinsat_compare::kinematics::unit(&last.bodies[0].q).unwrap()
                * nalgebra::Vector3::x();
            let nutation = (x.dot(&h) / h.norm()).clamp(-1.0, 1.0).acos().to_degrees();

            let whole = metrics::of_samples(&s, case, &traj.samples).unwrap();
            let streamed = run_metrics(
                &s,
                case,
                &Engine::Analytic {
                    model,
                    settings: Some(settings),
                    budget: None,
                },
            )
            .unwrap();
            assert_eq!(
                whole, streamed,
                "{what}: streamed through the sink and summed after"
            );
            let m = streamed;
            close(
                &format!("{what} peak F"),
                m.peak_fd_n,
                peaks.force_n.norm.value,
                0.0,
            );
            close(
                &format!("{what} peak M"),
                m.peak_md_n_m,
                peaks.torque_n_m.norm.value,
                0.0,
            );
            close(
                &format!("{what} impulse"),
                m.impulse_n_s,
                imp.force_n_s.b0_norm,
                1e-13,
            );
            close(
                &format!("{what} angular impulse"),
                m.angular_impulse_n_m_s,
                imp.torque_n_m_s.b0_norm,
                1e-13,
            );
            close(
                &format!("{what} inertial impulse"),
                m.impulse_inertial_n_s,
                imp.force_n_s.inertial_norm,
                1e-13,
            );
            close(
                &format!("{what} inertial angular impulse"),
                m.angular_impulse_inertial_n_m_s,
                imp.torque_n_m_s.inertial_norm,
                1e-13,
            );
            // A case with a stuck IPS never completes its deployment: no duration on either side.
            assert_eq!(m.duration_s.is_some(), dur.duration_s.is_some(), "{what}");
            if let (Some(streamed), Some(whole)) = (m.duration_s, dur.duration_s) {
                close(&format!("{what} duration"), streamed, whole, 1e-15);
            }
            close(
                &format!("{what} ΔH"),
                m.dh_rel,
                a.angular_momentum_drift_rel(),
                1e-12,
            );
            close(
                &format!("{what} spin"),
                m.final_spin_rad_s,
                last.bodies[0].w_rad_s.x,
                0.0,
            );
            close(&format!("{what} nutation"), m.nutation_deg, nutation, 1e-6);
        }
    }
}
