//! Conservation laws of the coupled models: total linear momentum and angular momentum
//! about the system CoM are exact invariants of both (no external loads), and the energy
//! (kinetic + spring + stop) never rises with damping and is constant without. The
//! published formulations are flagged: they break angular momentum by percents.
//! Momentum and energy are recomputed here from the body states and the scenario's mass
//! properties, not taken from the model.

use crate::common;

use spinsat_newton_euler::{Model, Settings, simulate, simulate_with_stats};
use spinsat_scenario::{PAPER_FIXTURE_TOML, Scenario, Trajectory};

struct Audit {
    dh_rel: f64,
    dp_rel: f64,
    rise_rel: f64,
    de_rel: f64,
}

fn audit(s: &Scenario, case: &str, traj: &Trajectory) -> Audit {
    let inertia = common::inertias(s, s.case(case).unwrap().model);
    let (p0, h0, k0) = common::momenta(&inertia, &traj.samples[0]);
    let e0 = k0 + traj.samples[0].e_spring_j;
    let mut a = Audit {
        dh_rel: 0.0,
        dp_rel: 0.0,
        rise_rel: 0.0,
        de_rel: 0.0,
    };
    let mut dp: f64 = 0.0;
    let mut v_scale: f64 = 0.0;
    let mut e_min = f64::INFINITY;
    for smp in &traj.samples {
        let (p, h, k) = common::momenta(&inertia, smp);
        let e = k + smp.e_spring_j;
        a.dh_rel = a.dh_rel.max((h - h0).norm() / h0.norm());
        dp = dp.max((p - p0).norm());
        e_min = e_min.min(e);
        a.rise_rel = a.rise_rel.max((e - e_min) / e0);
        a.de_rel = a.de_rel.max((e - e0).abs() / e0);
        for (b, (m, _)) in smp.bodies.iter().zip(&inertia).skip(1) {
            v_scale = v_scale.max(m * b.v_m_s.norm());
        }
    }
    a.dp_rel = dp / (v_scale * (inertia.len() - 1) as f64);
    a
}

const CASES: [&str; 4] = [
    "unfold-te0.01",
    "unfold-te0.4",
    "expand-te0.01",
    "expand-te0.08",
];

#[test]
fn conservation_coupled_all_cases() {
    let s = Scenario::paper();
    for name in CASES {
        let (traj, stats) = simulate_with_stats(
            &s,
            s.case(name).unwrap(),
            Model::Coupled,
            &Settings::default(),
        )
        .unwrap();
        let a = audit(&s, name, &traj);
        assert!(a.dh_rel <= 1e-12, "{name}: |ΔH|/|H0| = {:e}", a.dh_rel);
        assert!(
            a.dp_rel <= 1e-10,
            "{name}: |ΔP| / Σ m_k max|v_k| = {:e}",
            a.dp_rel
        );
        assert!(
            a.rise_rel <= 1e-10,
            "{name}: energy rose by {:e} E0",
            a.rise_rel
        );
        assert!(
            stats.max_quaternion_drift < 1e-12,
            "{name}: ||q|−1| = {:e}",
            stats.max_quaternion_drift
        );
        // Damping works: energy is dissipated.
        assert!(a.de_rel > 1e-3, "{name}: no dissipation?");
    }
}

/// Zero damping everywhere (hinge, 6-DOF spring, stop): the energy is an invariant, and
/// with an anisotropic, cross-coupled stiffness too (the conservative wrench derived
/// from the potential, docs/physics.md §4).
#[test]
fn conservation_energy_without_damping() {
    let undamped = PAPER_FIXTURE_TOML
        .replacen("damping_per_s = 13.0", "damping_per_s = 0.0", 1)
        .replacen(
            "force_disp_n_s_per_m = 10.0",
            "force_disp_n_s_per_m = 0.0",
            1,
        )
        .replacen(
            "torque_rot_n_m_s_per_rad = 2.0",
            "torque_rot_n_m_s_per_rad = 0.0",
            1,
        )
        .replacen("damping_n_s_per_m = 2.828e4", "damping_n_s_per_m = 0.0", 1);
    let aniso = undamped
        .replacen(
            "force_disp_n_per_m = 150.0",
            "force_disp_n_per_m = [[150.0, 20.0, -10.0], [20.0, 110.0, 5.0], [-10.0, 5.0, 90.0]]",
            1,
        )
        .replacen(
            "force_rot_n_per_rad = 0.0",
            "force_rot_n_per_rad = [[0.0, 3.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 2.0]]",
            1,
        )
        .replacen(
            "torque_disp_n = 0.0",
            "torque_disp_n = [[0.0, 1.0, 0.0], [3.0, 0.0, 0.0], [0.0, 0.0, 2.0]]",
            1,
        )
        .replacen(
            "torque_rot_n_m_per_rad = 50.0",
            "torque_rot_n_m_per_rad = [[50.0, 5.0, 0.0], [5.0, 30.0, 2.0], [0.0, 2.0, 40.0]]",
            1,
        );
    for (label, text, cases) in [
        ("undamped", &undamped, &CASES[..]),
        ("anisotropic", &aniso, &CASES[2..3]),
    ] {
        let s = Scenario::from_toml_str(text, label).unwrap();
        for &name in cases {
            let mut case = s.case(name).unwrap().clone();
            case.end_s = case.end_s.min(0.5);
            let traj = simulate(&s, &case, Model::Coupled, &Settings::default()).unwrap();
            let a = audit(&s, name, &traj);
            assert!(
                a.de_rel <= 1e-10,
                "{label} {name}: |ΔE|/E0 = {:e}",
                a.de_rel
            );
            assert!(
                a.dh_rel <= 1e-11,
                "{label} {name}: |ΔH|/|H0| = {:e}",
                a.dh_rel
            );
        }
    }
}

/// The gate has teeth: the published eq. 9 (no parallel-axis terms, no hinge-force
/// moment arms) loses about 6 % of the angular momentum on unfold-te0.01, eq. 12 (no
/// connection-force moment arms) about 13 % on expand-te0.01, while the coupled models
/// hold it to 1e-13.
#[test]
fn conservation_flags_the_paper_formulation() {
    let s = Scenario::paper();
    for (name, lo, hi) in [("unfold-te0.01", 0.03, 0.10), ("expand-te0.01", 0.05, 0.25)] {
        let case = s.case(name).unwrap();
        let paper = audit(
            &s,
            name,
            &simulate(&s, case, Model::Paper, &Settings::default()).unwrap(),
        );
        let coupled = audit(
            &s,
            name,
            &simulate(&s, case, Model::Coupled, &Settings::default()).unwrap(),
        );
        println!(
            "{name}: paper |ΔH|/|H0| = {:.3e}, coupled {:.3e}; paper energy rise {:.3e} E0",
            paper.dh_rel, coupled.dh_rel, paper.rise_rel
        );
        assert!(paper.dh_rel > 1e-4 && coupled.dh_rel < 1e-10);
        assert!(
            paper.dh_rel > lo && paper.dh_rel < hi,
            "{name}: paper |ΔH|/|H0| = {:e}",
            paper.dh_rel
        );
        // Linear momentum is conserved by both published forms (m_ua v̇0 = −Σ m_k v̇_k).
        assert!(paper.dp_rel < 1e-10, "{name}: {:e}", paper.dp_rel);
    }
}
