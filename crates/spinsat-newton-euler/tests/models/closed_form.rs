//! Closed-form oracles of the analytic models: the torque-free axisymmetric rigid body
//! (free flight of the stowed composite), the damped hinge oscillator on a base too heavy
//! to move, and the final spin from angular-momentum conservation.

use std::f64::consts::FRAC_PI_2;

use nalgebra::Vector3;
use spinsat_newton_euler::{Model, Settings, SimError, simulate, simulate_with_stats};
use spinsat_scenario::{Case, ModelKind, PAPER_FIXTURE_TOML, Pose, Scenario};

fn case(model: ModelKind, interval_s: f64, end_s: f64, step_s: f64) -> Case {
    Case {
        name: "closed-form".into(),
        model,
        interval_s,
        end_s,
        output_step_s: step_s,
        event_step_s: None,
        event_window_s: 0.0,
        latch: false,
        ips: vec![spinsat_scenario::IpsCase::nominal(2.0); 3],
        flight: None,
    }
}

/// A torque-free axisymmetric body: ω_x is constant and the transverse rate turns at
/// λ = (J_x − J_t) ω_x / J_t in the body frame, ω_⊥(t) = ω_⊥(0) e^{iλt}. The stowed U
/// composite is axisymmetric (three packs at 120°), with the CoM on the axis.
#[test]
fn closed_form_torque_free_axisymmetric_nutation() {
    let s = Scenario::paper();
    let (_, com, j) = s.composite(ModelKind::Unfold, Pose::Stowed);
    assert!(com.norm() < 1e-14);
    let (jx, jt) = (j[(0, 0)], j[(1, 1)]);
    assert!(
        (j[(2, 2)] - jt).abs() < 1e-12
            && (j - nalgebra::Matrix3::from_diagonal(&j.diagonal()))
                .abs()
                .max()
                < 1e-12
    );
    let c = case(ModelKind::Unfold, 0.01, 10.0, 0.05);
    let traj = simulate(&s, &c, Model::FreeFlight, &Settings::default()).unwrap();
    let w0 = s.satellite.omega0_rad_s;
    let lambda = (jx - jt) * w0.x / jt;
    let mut worst: f64 = 0.0;
    for smp in &traj.samples {
        let t = smp.t_s;
        let (sn, cs) = (lambda * t).sin_cos();
        let expect = Vector3::new(w0.x, w0.y * cs - w0.z * sn, w0.y * sn + w0.z * cs);
        worst = worst.max((smp.bodies[0].w_rad_s - expect).norm() / w0.norm());
    }
    assert!(worst < 1e-10, "max |ω − ω_analytic| / |ω0| = {worst:e}");
}

/// One pack on a 1e12 kg base that does not spin (inertia scaled alike by the cylinder
/// formula): the hinge law is then exactly paper eq. 8, α̈ = −Kα − Ξα̇, a damped
/// oscillator with α(0) = α0, α̇(0) = 0.
#[test]
fn closed_form_damped_hinge_on_fixed_base() {
    // Without the covers, the off-nominal cases and the flights: they name IPS 2 and 3.
    let between = |from: &str, to: &str| {
        let start = PAPER_FIXTURE_TOML.find(from).expect(from);
        let end = PAPER_FIXTURE_TOML.find(to).expect(to);
        &PAPER_FIXTURE_TOML[start..end]
    };
    let paper_cases = format!(
        "{}{}",
        between("", "\n# Covers over the stowed IPS"),
        between("\n# Working conditions", "\n# Off-nominal deployments")
    );
    let text = paper_cases
        .replacen("mass_kg = 150.0", "mass_kg = 1.0e12", 1)
        .replacen(
            "omega0_rad_s = [10.0, 0.03, 0.03]",
            "omega0_rad_s = [0.0, 0.0, 0.0]",
            1,
        )
        .replacen("count = 3", "count = 1", 1);
    let s = Scenario::from_toml_str(&text, "heavy-base").unwrap();
    let (k, xi) = (s.unfold.stiffness_per_s2, s.unfold.damping_per_s);
    let a0 = s.unfold.stowed_angle_rad;
    assert_eq!(a0, FRAC_PI_2);
    let wn = k.sqrt();
    let zeta = xi / (2.0 * wn);
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let c = case(ModelKind::Unfold, 0.0, 2.0, 1e-3);
    for model in [Model::Coupled, Model::Paper] {
        let traj = simulate(&s, &c, model, &Settings::default()).unwrap();
        let mut worst: f64 = 0.0;
        for smp in &traj.samples {
            let t = smp.t_s;
            let expect =
                (-zeta * wn * t).exp() * a0 * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin());
            worst = worst.max((smp.hinges[0].alpha_rad - expect).abs());
        }
        assert!(
            worst < 1e-9,
            "{model:?}: max |α − α_analytic| = {worst:e} rad"
        );
    }
}

/// ω0 = (10, 0, 0) with every IPS released at once keeps the symmetry: H stays along x
/// and, once the packs have settled (ζω_n t ≈ 26 at 4 s), the assembly spins at
/// ω_x = J_x,stowed·10 / J_x,deployed. The same holds when IPS 2 is released 0.3 s late:
/// in between the composite is asymmetric, but the packs swing in the plane x = 0, so x
/// stays principal and H along it, and once the configuration is symmetric again the spin
/// is the same closed form.
#[test]
fn closed_form_final_spin_from_angular_momentum() {
    let text = PAPER_FIXTURE_TOML.replacen(
        "omega0_rad_s = [10.0, 0.03, 0.03]",
        "omega0_rad_s = [10.0, 0.0, 0.0]",
        1,
    );
    let s = Scenario::from_toml_str(&text, "pure-spin").unwrap();
    let (_, _, j_stowed) = s.composite(ModelKind::Unfold, Pose::Stowed);
    let (_, _, j_deployed) = s.composite(ModelKind::Unfold, Pose::Deployed);
    let expect = j_stowed[(0, 0)] * 10.0 / j_deployed[(0, 0)];
    // ≈ 9.4279 rad/s: the spin drops by 5.7 % (docs/physics.md §9: "several percent").
    assert!((expect - 9.4279).abs() < 1e-4);
    for delay in [0.0, 0.3] {
        let mut c = case(ModelKind::Unfold, 0.0, 4.0, 0.01);
        c.ips[1].release_delay_s = delay;
        let traj = simulate(&s, &c, Model::Coupled, &Settings::default()).unwrap();
        let last = traj.samples.last().unwrap();
        let spin = last.bodies[0].w_rad_s.x;
        assert!(
            ((spin - expect) / expect).abs() < 1e-8,
            "IPS 2 {delay} s late: settled spin {spin} rad/s, H_x/J_x,deployed = {expect} rad/s"
        );
        for h in &last.hinges {
            assert!(
                h.alpha_rad.abs() < 1e-9,
                "IPS 2 {delay} s late: pack not settled: α = {}",
                h.alpha_rad
            );
        }
        if delay > 0.0 {
            // In between, the spin is not the closed form: the test can tell.
            let mid = traj.samples.iter().find(|r| r.t_s >= 0.3).unwrap();
            assert!(((mid.bodies[0].w_rad_s.x - expect) / expect).abs() > 1e-3);
        }
    }
}

/// A run whose step cannot resolve the stop (RK4 at 10 ms against k_stop = 1e8 N/m)
/// blows up; it must stop with an error naming the time and the body, not write NaN.
#[test]
fn divergence_is_an_error_naming_time_and_body() {
    let s = Scenario::paper();
    let c = s.case("expand-te0.01").unwrap();
    let err = simulate_with_stats(&s, c, Model::Coupled, &Settings::rk4(1e-2)).unwrap_err();
    match &err {
        SimError::NonFinite { body, .. } | SimError::Diverged { body, .. } => {
            assert!(body.starts_with("ips") || body == "sat", "{err}");
        }
        other => panic!("unexpected error {other}"),
    }
    assert!(err.to_string().contains("t = "), "{err}");
    let bad = simulate(&s, c, Model::Coupled, &Settings::rk4(-1.0)).unwrap_err();
    assert!(bad.to_string().contains("step_s"), "{bad}");
}
