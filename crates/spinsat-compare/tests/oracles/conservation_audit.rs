//! Conservation audit: exact rigid motions conserve everything, hand-made defects are
//! flagged, and the recomputed potentials match closed forms.

use approx::assert_relative_eq;
use nalgebra::{Matrix6, Quaternion, UnitQuaternion, Vector3};
use spinsat_compare::{AuditMetric, CompareError, Scale, Tolerance, audit};
use spinsat_scenario::{ModelKind, Pose, Scenario};

use crate::common::{body, case, grid, locked_potential, rest, rigid_spin, sample, unfold_hinges};

fn q_init() -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(0.1, 0.35, -0.6)
}

fn spin_of(model: ModelKind) -> spinsat_scenario::Trajectory {
    let s = Scenario::paper();
    rigid_spin(
        &s,
        model,
        q_init(),
        10.0,
        Vector3::new(1.0, -2.0, 0.5),
        Vector3::new(0.3, 0.1, -0.2),
        &grid(1.0, 1e-3),
    )
}

#[test]
fn a_rigid_spinning_drifting_composite_conserves_p_h_and_e() {
    let s = Scenario::paper();
    for model in [ModelKind::Unfold, ModelKind::Expand] {
        let a = audit(&s, &case(&s, model), &spin_of(model)).unwrap();
        // Closed forms from the scenario crate's composite inertia.
        let (m, _, j) = s.composite(model, Pose::Stowed);
        let v_c = Vector3::new(0.3, 0.1, -0.2);
        let ke = 0.5 * j[(0, 0)] * 100.0 + 0.5 * m * v_c.norm_squared();
        assert_relative_eq!(
            a.e0_j,
            ke + locked_potential(&s, model),
            max_relative = 1e-12
        );
        assert_relative_eq!(a.h0_n_m_s.norm(), j[(0, 0)] * 10.0, max_relative = 1e-12);
        assert_relative_eq!(a.p0_n_s, v_c * m, max_relative = 1e-12);
        assert!(
            a.momentum_drift_rel() < 1e-14,
            "{model:?} {}",
            a.momentum_drift_rel()
        );
        assert!(
            a.angular_momentum_drift_rel() < 1e-13,
            "{model:?} {}",
            a.angular_momentum_drift_rel()
        );
        assert!(
            a.energy_drift_rel() < 1e-13,
            "{model:?} {}",
            a.energy_drift_rel()
        );
        assert!(a.energy_rise_rel() < 1e-13);
        assert!(a.max_q_norm_error < 1e-15);
        assert!(
            a.spring_mismatch_rel() < 1e-13,
            "{model:?}: recomputed potential = closed form"
        );
        for tol in [
            Tolerance::momentum(1e-12),
            Tolerance::angular_momentum(1e-12),
            Tolerance::energy_rise(1e-12),
            Tolerance::energy_drift(1e-12),
            Tolerance::quaternion_norm(1e-12),
            Tolerance::spring_energy_mismatch(1e-12),
        ] {
            assert!(tol.check(&a).pass, "{}", tol.check(&a));
        }
    }
}

#[test]
fn a_hand_made_energy_rise_is_flagged_with_its_instants() {
    let s = Scenario::paper();
    let mut t = spin_of(ModelKind::Unfold);
    for smp in t
        .samples
        .iter_mut()
        .filter(|x| x.t_s >= 0.4 && x.t_s <= 0.6)
    {
        smp.bodies[0].w_rad_s *= 1.01;
    }
    let a = audit(&s, &case(&s, ModelKind::Unfold), &t).unwrap();
    let j0x = s.satellite.inertia_kg_m2[(0, 0)];
    let rise = 0.5 * j0x * 100.0 * (1.01f64.powi(2) - 1.0);
    assert_relative_eq!(a.max_rise_j, rise, max_relative = 1e-9);
    assert_relative_eq!(a.energy_rise_rel(), rise / a.e0_j, max_relative = 1e-9);
    let v = Tolerance::energy_rise(1e-6).check(&a);
    assert!(!v.pass);
    assert!(v.to_string().contains("FAIL"), "{v}");
    assert!(!Tolerance::angular_momentum(1e-6).check(&a).pass);
    let rises = a.energy_rises(1e-6);
    assert_eq!(rises.len(), 1, "{rises:?}");
    assert!(rises[0].t_from_s < 0.4 && rises[0].t_to_s >= 0.4 && rises[0].t_to_s <= 0.6);
}

#[test]
fn a_decaying_energy_has_no_rise() {
    let s = Scenario::paper();
    let mut t = spin_of(ModelKind::Expand);
    for smp in &mut t.samples {
        let f = (-smp.t_s).exp();
        for b in &mut smp.bodies {
            b.v_m_s *= f;
            b.w_rad_s *= f;
        }
    }
    let a = audit(&s, &case(&s, ModelKind::Expand), &t).unwrap();
    assert_eq!(a.max_rise_j, 0.0);
    assert!(a.energy_rises(0.0).is_empty());
    assert!(Tolerance::energy_rise(0.0).check(&a).pass);
    assert!(a.energy_drift_rel() > 0.1); // but not conserved: a zero-damping check fails
    assert!(!Tolerance::energy_drift(1e-6).check(&a).pass);
}

#[test]
fn hinge_potential_is_half_ih_k_alpha_squared_from_the_relative_attitude() {
    let s = Scenario::paper();
    let alphas = [0.3, -0.2, 1.0];
    let t = unfold_hinges(&s, 10.0, |k, _| alphas[k], &grid(0.1, 0.01));
    let a = audit(&s, &case(&s, ModelKind::Unfold), &t).unwrap();
    let expect: f64 = alphas
        .iter()
        .map(|x| 0.5 * s.unfold_hinge_inertia_kg_m2() * s.unfold.stiffness_per_s2 * x * x)
        .sum();
    for v in &a.series.potential_j {
        assert_relative_eq!(*v, expect, max_relative = 1e-12);
    }
    // The trajectory reports e_spring = 0: the consistency figure shows the whole potential.
    assert_relative_eq!(a.max_spring_mismatch_j, expect, max_relative = 1e-12);
}

#[test]
fn expansion_potential_resolves_delta_in_the_ips_frame_and_adds_the_stop() {
    let mut s = Scenario::paper();
    s.ips.count = 1;
    let mut k6 = Matrix6::zeros();
    k6[(0, 0)] = 100.0;
    k6[(1, 1)] = 200.0;
    k6[(2, 2)] = 300.0;
    k6[(5, 5)] = 40.0;
    s.expand.stiffness = k6;
    let c = case(&s, ModelKind::Expand);
    let pos = |d: Vector3<f64>| s.expand_anchor_m(0) + d;
    let rz = |a: f64| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a);
    let traj = |r: Vector3<f64>, q: UnitQuaternion<f64>| spinsat_scenario::Trajectory {
        samples: vec![
            sample(
                0.0,
                vec![rest(), body(r, Vector3::zeros(), q, Vector3::zeros())],
            ),
            sample(
                1.0,
                vec![rest(), body(r, Vector3::zeros(), q, Vector3::zeros())],
            ),
        ],
    };
    // 1 cm inward along e_1 = ŷ (tie slack), no rotation: Δ = (0, −0.01, 0) → ½·200·1e-4.
    let a = audit(&s, &c, &traj(pos(Vector3::new(0.0, -0.01, 0.0)), rz(0.0))).unwrap();
    assert_relative_eq!(a.series.potential_j[0], 0.01, max_relative = 1e-12);
    // Same place, IPS turned 90° about z: Δ in Bk is (−0.01, 0, 0) → ½·100·1e-4, plus
    // the rotational spring ½·40·(π/2)².
    let a = audit(
        &s,
        &c,
        &traj(
            pos(Vector3::new(0.0, -0.01, 0.0)),
            rz(std::f64::consts::FRAC_PI_2),
        ),
    )
    .unwrap();
    let rot = 0.5 * 40.0 * std::f64::consts::FRAC_PI_2.powi(2);
    assert_relative_eq!(a.series.potential_j[0], 0.005 + rot, max_relative = 1e-12);
    // 1 mm outward: Δ = (0, 0.001, 0) and the tie stretched by δ = 1 mm → ½ k_stop δ².
    let a = audit(&s, &c, &traj(pos(Vector3::new(0.0, 0.001, 0.0)), rz(0.0))).unwrap();
    let stop = 0.5 * s.expand.stop_stiffness_n_per_m * 1e-6;
    assert_relative_eq!(
        a.series.potential_j[0],
        0.5 * 200.0 * 1e-6 + stop,
        max_relative = 1e-9
    );
}

#[test]
fn quaternion_norm_drift_is_reported_with_body_and_time() {
    let s = Scenario::paper();
    let mut t = spin_of(ModelKind::Unfold);
    t.samples[250].bodies[2].q *= 1.0 + 3e-7;
    let a = audit(&s, &case(&s, ModelKind::Unfold), &t).unwrap();
    assert_relative_eq!(a.max_q_norm_error, 3e-7, max_relative = 1e-6);
    assert_eq!(a.q_norm_body, "ips2");
    assert_eq!(a.t_q_norm_s, t.samples[250].t_s);
    assert!(!Tolerance::quaternion_norm(1e-9).check(&a).pass);
    // The rest of the audit uses the normalized attitude: H is unaffected.
    assert!(a.angular_momentum_drift_rel() < 1e-13);
}

#[test]
fn tolerances_carry_their_scale() {
    let s = Scenario::paper();
    let mut t = spin_of(ModelKind::Unfold);
    let last = t.samples.len() - 1;
    t.samples[last].bodies[0].v_m_s.x += 1e-3; // ΔP = m0·1e-3 = 0.15 N·s
    let a = audit(&s, &case(&s, ModelKind::Unfold), &t).unwrap();
    assert_relative_eq!(a.max_dp_n_s, 0.15, max_relative = 1e-9);
    let abs = Tolerance::new(AuditMetric::MomentumDrift, 0.2, Scale::Absolute).check(&a);
    assert!(abs.pass && (abs.measured - 0.15).abs() < 1e-9);
    let rel = Tolerance::momentum(1e-3).check(&a);
    assert_relative_eq!(
        rel.measured,
        0.15 / a.momentum_scale_n_s,
        max_relative = 1e-12
    );
    assert!(!rel.pass);
    assert!(rel.quantity().contains("Σ m max|v|"), "{}", rel.quantity());
}

#[test]
fn audit_refuses_a_trajectory_that_does_not_fit_the_scenario() {
    let s = Scenario::paper();
    let t = crate::common::sat_only(&[0.0, 1.0], |_| rest());
    assert!(matches!(
        audit(&s, &case(&s, ModelKind::Unfold), &t),
        Err(CompareError::BodyCount {
            expected: 4,
            found: 1,
            ..
        })
    ));
    let mut t = spin_of(ModelKind::Unfold);
    t.samples[3].bodies[1].q = Quaternion::new(0.0, 0.0, 0.0, 0.0);
    let err = audit(&s, &case(&s, ModelKind::Unfold), &t).unwrap_err();
    assert!(err.to_string().contains("ips1"), "{err}");
}

#[test]
fn audit_summary_snapshot_is_machine_stable() {
    let s = Scenario::paper();
    let a = audit(
        &s,
        &case(&s, ModelKind::Unfold),
        &spin_of(ModelKind::Unfold),
    )
    .unwrap();
    // Every figure of a rigid spin is round-off: its decade is snapshotted, its value
    // (machine-dependent) is not.
    let mut summary = a.summary();
    for f in [
        &mut summary.momentum_drift_rel,
        &mut summary.angular_momentum_drift_rel,
        &mut summary.energy_rise_rel,
        &mut summary.energy_drift_rel,
        &mut summary.quaternion_norm_error,
        &mut summary.spring_energy_mismatch_rel,
    ] {
        f.value = "[round-off]".into();
    }
    insta::assert_yaml_snapshot!("rigid_spin_unfold_summary", summary);
}
