//! The hinge latch (docs/physics.md §10): every hinge locks when it first reaches α = 0;
//! P and H are conserved through each lock (the audit, recomputed from the states) and the
//! energy lost equals the kinetic energy of the velocity jump (Carnot's theorem), from the
//! body states just before and just after — an identity of plastic impacts that uses
//! neither the model's mass matrix nor its impulse.

use spinsat_compare::{analytic_tolerances, audit};
use spinsat_newton_euler::{Model, Settings, simulate};
use spinsat_scenario::{Case, Sample, Scenario, Trajectory};

fn case(s: &Scenario, latch: bool, end_s: f64) -> Case {
    let mut c = s.case("unfold-te0.01").unwrap().clone();
    c.latch = latch;
    c.end_s = end_s;
    // Half the default damping on every hinge: unlatched, a pack swings ~45° past deployed.
    for i in &mut c.ips {
        i.damping_scale = 0.5;
    }
    c
}

/// The latch instants in time order: each hinge's first row at α = 0 with α̇ = 0.
fn latches(t: &Trajectory) -> Vec<(usize, f64)> {
    let mut out: Vec<(usize, f64)> = (0..t.n_ips())
        .filter_map(|k| {
            t.samples
                .iter()
                .find(|s| s.hinges[k].alpha_rad == 0.0 && s.hinges[k].alpha_dot_rad_s == 0.0)
                .map(|s| (k, s.t_s))
        })
        .collect();
    out.sort_by(|a, b| a.1.total_cmp(&b.1));
    out
}

/// ½ Σ (m |Δv|² + Δωᵀ J Δω) between two samples at (almost) one instant.
fn carnot_j(s: &Scenario, before: &Sample, after: &Sample) -> f64 {
    let mut t = 0.0;
    for (b, (x, y)) in before.bodies.iter().zip(&after.bodies).enumerate() {
        let (m, j) = if b == 0 {
            (s.satellite.mass_kg, s.satellite.inertia_kg_m2)
        } else {
            let mp = s.unfold_pack_mass_properties(b - 1);
            (mp.mass_kg, mp.inertia_kg_m2)
        };
        let dv = y.v_m_s - x.v_m_s;
        let dw = y.w_rad_s - x.w_rad_s;
        t += 0.5 * m * dv.norm_squared() + 0.5 * dw.dot(&(j * dw));
    }
    t
}

#[test]
fn latch_conserves_momentum_and_loses_the_carnot_energy() {
    let s = Scenario::paper();
    let settings = Settings::default();
    let latched = case(&s, true, 1.0);
    let run = simulate(&s, &latched, Model::Coupled, &settings).unwrap();
    let found = latches(&run);
    assert_eq!(found.len(), 3, "every hinge latches: {found:?}");
    let a = audit(&s, &latched, &run).unwrap();
    for t in analytic_tolerances() {
        let v = t.check(&a);
        assert!(v.pass, "latched: {v}");
    }
    // Latched hinges stay at α = 0; unlatched, the same packs swing far past it.
    let free = simulate(&s, &case(&s, false, 1.0), Model::Coupled, &settings).unwrap();
    let min_alpha = |t: &Trajectory| {
        t.samples
            .iter()
            .flat_map(|s| s.hinges.iter().map(|h| h.alpha_rad))
            .fold(f64::INFINITY, f64::min)
    };
    println!("min α unlatched {:.3} rad", min_alpha(&free));
    assert!(min_alpha(&free) < -0.5, "{}", min_alpha(&free));
    assert!(min_alpha(&run) >= -1e-9, "{}", min_alpha(&run));
    for &(k, t_l) in &found {
        // The state just before the lock: the same run ended a hair before it.
        let mut pre = latched.clone();
        pre.end_s = t_l * (1.0 - 1e-10);
        let before = simulate(&s, &pre, Model::Coupled, &settings).unwrap();
        let b = before.samples.last().unwrap();
        let i = run.samples.iter().position(|x| x.t_s == t_l).unwrap();
        let after = &run.samples[i];
        let e = |traj: &Trajectory, c: &Case, row: usize| {
            audit(&s, c, traj).unwrap().series.energy_j()[row]
        };
        let lost = e(&before, &pre, before.samples.len() - 1) - e(&run, &latched, i);
        let carnot = carnot_j(&s, b, after);
        println!(
            "hinge {} latches at {t_l:.6} s at {:.4} rad/s: lost {lost:.9} J, Carnot {carnot:.9} J",
            k + 1,
            b.hinges[k].alpha_dot_rad_s
        );
        assert!(lost > 0.0);
        assert!(
            (lost - carnot).abs() <= 1e-7 * carnot,
            "hinge {}: lost {lost} J, Carnot {carnot} J",
            k + 1
        );
    }
}

/// The paper form latches in its own equations: it keeps its linear momentum through every
/// lock, its angular momentum not (docs/physics.md §10).
#[test]
fn latch_paper_form_keeps_its_momentum() {
    let s = Scenario::paper();
    let latched = case(&s, true, 1.0);
    let run = simulate(&s, &latched, Model::Paper, &Settings::default()).unwrap();
    assert_eq!(latches(&run).len(), 3);
    let a = audit(&s, &latched, &run).unwrap();
    assert!(
        a.momentum_drift_rel() <= 1e-11,
        "{:e}",
        a.momentum_drift_rel()
    );
    assert!(a.angular_momentum_drift_rel() > 1e-4);
}

/// A middle hinge that is not free while a later one is (released late here; latched in
/// the test above) must not take the later hinge's equation.
#[test]
fn latch_a_late_middle_hinge_keeps_the_others_exact() {
    let s = Scenario::paper();
    let mut c = s.case("unfold-te0.01").unwrap().clone();
    c.end_s = 0.6;
    c.ips[1].release_delay_s = 0.1;
    let run = simulate(&s, &c, Model::Coupled, &Settings::default()).unwrap();
    let a = audit(&s, &c, &run).unwrap();
    for t in analytic_tolerances() {
        let v = t.check(&a);
        assert!(v.pass, "{v}");
    }
}
