//! The whole flight (docs/physics.md §11) and the off-nominal deployments (§12): the audit
//! of every stage of the coupled model's flights, each cover separation's energy against
//! ½ μ ΔV², and the asymmetry of a stuck IPS against its closed forms.

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Vector3};
use spinsat_compare::{asymmetry, audit_flight};
use spinsat_newton_euler::{Model, Settings, SimError, simulate, simulate_flight};
use spinsat_scenario::{Case, Scenario};

/// A relative change as a snapshot entry: below `round_off` in size (the analytic bar of
/// its measure) only its bucket is kept, the digits differ between machines; above, three
/// significant figures.
fn rounded(x: f64, round_off: f64) -> String {
    if x.abs() < round_off {
        format!("<{round_off:e} (round-off)")
    } else {
        format!("{x:.2e}")
    }
}

fn shortened(s: &Scenario, name: &str, end_s: f64) -> Case {
    let mut case = s.case(name).unwrap().clone();
    case.end_s = end_s;
    case
}

/// Every stage conserves P and H of all the bodies (the covers that left included) to
/// round-off — the analytic bars of `analytic_tolerances` — and never gains energy; every
/// separation adds exactly the ejection's ½ μ ΔV², μ recomputed by the audit from the
/// rest's composite (not the model's mass matrix).
#[test]
fn flight_audit_of_every_stage_and_separation() {
    let s = Scenario::paper();
    // Model E's stiff stop makes its minute of flight the expensive part: 3 s here (the
    // report runs the whole minute).
    for (name, end_s, model) in [
        ("flight-unfold", 60.0, Model::Coupled),
        ("flight-expand", 3.0, Model::Coupled),
        ("flight-unfold", 3.0, Model::FreeFlight),
    ] {
        let case = shortened(&s, name, end_s);
        let run = simulate_flight(&s, &case, model, &Settings::default()).unwrap();
        assert_eq!(run.separations.len(), 3);
        let a = audit_flight(&s, &case, &run.flight).unwrap();
        let what = format!("{name} {}", model.as_str());
        assert_eq!(a.stages.len(), 5, "{what}");
        for st in &a.stages {
            assert!(st.momentum_drift_rel <= 1e-11, "{what}: {st:?}");
            assert!(st.angular_momentum_drift_rel <= 1e-12, "{what}: {st:?}");
            assert!(st.energy_rise_rel <= 1e-12, "{what}: {st:?}");
        }
        // Before the deployment nothing dissipates.
        for st in &a.stages[..4] {
            assert!(st.energy_change_rel.abs() <= 1e-12, "{what}: {st:?}");
        }
        // The snapshot: per stage, the drifts bucketed and the energy the dampers took (the
        // deployment's, the only stage with a damper at work) to three figures.
        let stages: BTreeMap<String, BTreeMap<&str, String>> = a
            .stages
            .iter()
            .enumerate()
            .map(|(i, st)| {
                (
                    format!("{i} {}", st.name),
                    BTreeMap::from([
                        ("momentum_drift_rel", rounded(st.momentum_drift_rel, 1e-11)),
                        (
                            "angular_momentum_drift_rel",
                            rounded(st.angular_momentum_drift_rel, 1e-12),
                        ),
                        ("energy_rise_rel", rounded(st.energy_rise_rel, 1e-12)),
                        ("energy_change_rel", rounded(st.energy_change_rel, 1e-12)),
                    ]),
                )
            })
            .collect();
        insta::assert_yaml_snapshot!(
            format!("flight-audit-{name}-{}-to-{end_s}s", model.as_str()),
            stages
        );
        assert_eq!(a.separations.len(), 3);
        for (sep, applied) in a.separations.iter().zip(&run.separations) {
            assert!(sep.rel_error() <= 1e-9, "{what}: {sep:?}");
            // The model's μ (its 6×6 mass matrix) and the audit's (the composite) agree.
            let mu = applied.effective_mass_kg;
            assert!((mu - sep.effective_mass_kg).abs() <= 1e-12 * mu, "{what}");
        }
        // The covers take their share of H with them: |H| of the bodies on board falls.
        let asym = asymmetry(&s, &case, &run.flight.trajectory, Some(&run.flight.covers)).unwrap();
        let h = &asym.h_n_m_s;
        assert!(
            h[h.len() - 1] < h[0] * 0.99,
            "{what}: {} → {}",
            h[0],
            h[h.len() - 1]
        );
    }
}

/// The paper form has no parallel-axis terms to carry an offset cover: it refuses a flight.
#[test]
fn flight_paper_form_is_refused() {
    let s = Scenario::paper();
    let e = simulate_flight(
        &s,
        s.case("flight-unfold").unwrap(),
        Model::Paper,
        &Settings::default(),
    )
    .unwrap_err();
    assert!(matches!(e, SimError::Unsupported { .. }), "{e}");
    assert!(e.to_string().contains("flight-unfold"), "{e}");
}

/// IPS 3 stuck in unfold-te0.01. The geometry is mirror symmetric about x = 0 (docs/physics.md
/// §12), so J_xy = J_xz = 0 and x stays a principal axis (no coning) while J_yz ≠ 0 and the
/// CoM leaves the axis; the offset and the spin rate are the closed forms of the composite at
/// the final hinge angles: c = Σ m_k ρ_k / M, and ω_x = |H0| cos θ_x / J_xx (x principal).
#[test]
fn flight_stuck_ips_asymmetry_closed_forms() {
    let s = Scenario::paper();
    let case = s.case("unfold-stuck3").unwrap();
    let t = simulate(&s, case, Model::Coupled, &Settings::default()).unwrap();
    let a = asymmetry(&s, case, &t, None).unwrap();
    let last = a.t_s.len() - 1;
    let jyz = a.products_kg_m2[last].z;
    assert!(jyz.abs() > 0.1, "J_yz {jyz}");
    assert!(
        a.max_x_product_kg_m2() <= 1e-12,
        "{:e}",
        a.max_x_product_kg_m2()
    );
    assert!(a.principal_tilt_rad.iter().all(|&x| x <= 1e-12));
    // The composite at the last row's hinge angles, from the fixture alone.
    let end = t.samples.last().unwrap();
    let mut parts = vec![(
        s.satellite.mass_kg,
        Vector3::zeros(),
        s.satellite.inertia_kg_m2,
    )];
    for k in 0..3 {
        let alpha = end.hinges[k].alpha_rad;
        let mp = s.unfold_pack_mass_properties(k);
        let r = spinsat_scenario::Scenario::unfold_relative_attitude(alpha).to_rotation_matrix();
        let j = r.matrix() * mp.inertia_kg_m2 * r.matrix().transpose();
        parts.push((mp.mass_kg, s.unfold_pack_com_m(k, alpha), j));
    }
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    let com: Vector3<f64> = parts.iter().map(|p| p.1 * p.0).sum::<Vector3<f64>>() / mass;
    let mut jc = Matrix3::zeros();
    for (m, c, j) in &parts {
        let d = c - com;
        jc += j + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m;
    }
    let off = com.yz().norm();
    println!(
        "stuck: CoM offset {off:e} m, J_yz {jyz:.6}, θ_x {:.6}",
        a.nutation_x_rad[last]
    );
    assert!(
        (a.com_offset_m[last] - off).abs() <= 1e-9 * off,
        "{} vs {off}",
        a.com_offset_m[last]
    );
    assert!((jyz - jc[(1, 2)]).abs() <= 1e-9 * jyz.abs());
    let wx = a.h_n_m_s[0] * a.nutation_x_rad[last].cos() / jc[(0, 0)];
    assert!(
        (a.spin_rate_rad_s[last] - wx).abs() <= 1e-6 * wx,
        "ω_x {} vs {wx}",
        a.spin_rate_rad_s[last]
    );
    // The nominal case keeps the CoM on the axis and θ constant; stuck, θ oscillates.
    let nominal = s.case("unfold-te0.01").unwrap();
    let tn = simulate(&s, nominal, Model::Coupled, &Settings::default()).unwrap();
    let an = asymmetry(&s, nominal, &tn, None).unwrap();
    let swing = |a: &spinsat_compare::AsymmetrySeries| {
        let r = a.range(|a, i| a.nutation_rad[i], 1.0, 2.0);
        (r.max - r.min) / r.mean
    };
    assert!(
        an.com_offset_m[last] < 1e-6 && swing(&an) < 1e-4,
        "{}",
        swing(&an)
    );
    assert!(swing(&a) > 1e-3, "{}", swing(&a));
}

/// A stuck IPS belongs to its case's identity both ways: a run where IPS 3 deploys is not a
/// run of `unfold-stuck3`, and the stuck run is not one of `unfold-te0.01`.
#[test]
fn flight_a_stuck_ips_is_part_of_the_case_identity() {
    let s = Scenario::paper();
    let (nominal, stuck) = (
        s.case("unfold-te0.01").unwrap(),
        s.case("unfold-stuck3").unwrap(),
    );
    let run = |c: &Case| simulate(&s, c, Model::Coupled, &Settings::default()).unwrap();
    let (tn, ts) = (run(nominal), run(stuck));
    let check = |c: &Case, t: &spinsat_scenario::Trajectory| {
        spinsat_compare::check_identity(&s, c, &spinsat_compare::Subject::new("run", t))
    };
    assert!(check(nominal, &tn).is_ok() && check(stuck, &ts).is_ok());
    let e = check(stuck, &tn).unwrap_err().to_string();
    assert!(
        e.contains("ips3") && e.contains("before its release"),
        "{e}"
    );
    let e = check(nominal, &ts).unwrap_err().to_string();
    assert!(e.contains("ips3") && e.contains("never leaves"), "{e}");
}
