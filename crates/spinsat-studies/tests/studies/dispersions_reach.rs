//! Every dispersion the fixture declares reaches the model: each value a run records is
//! recovered from that run's own trajectory and mass properties — the initial rates from
//! its first row, the masses from its momentum balance, the pack lever from its geometry,
//! the hinge spring and damper from the torque about each hinge line, the expansion
//! spring, damper and stop from each IPS's acceleration, the release jitter from the
//! instant each IPS leaves its stowed pose. A value that did not reach the model is
//! recovered as something else, and the test fails.

use nalgebra::{DMatrix, DVector, Vector3};
use spinsat_compare::kinematics::{tie_stretch, unit};
use spinsat_newton_euler::{Model, Settings};
use spinsat_scenario::{
    Case, ModelKind, Override, PAPER_FIXTURE_NAME, PAPER_FIXTURE_TOML, Scenario, Trajectory,
};
use spinsat_studies::Fixture;
use spinsat_studies::dispersion::Plan;

/// Least squares: the x minimising |A x − b|.
fn lsq(rows: &[(Vec<f64>, f64)]) -> Vec<f64> {
    let n = rows[0].0.len();
    let a = DMatrix::from_fn(rows.len(), n, |i, j| rows[i].0[j]);
    let b = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
    let x = a.svd(true, true).solve(&b, 1e-300).unwrap();
    x.iter().copied().collect()
}

/// Fourth-order central difference at row i of a uniformly spaced stencil i−2..i+2 that
/// does not straddle an instant of `breaks` (the loads jump there).
fn d5<T>(tr: &Trajectory, i: usize, breaks: &[f64], f: impl Fn(usize) -> T) -> Option<T>
where
    T: std::ops::Sub<Output = T>
        + std::ops::Mul<f64, Output = T>
        + std::ops::Add<Output = T>
        + Copy,
{
    let s = &tr.samples;
    if i < 2 || i + 2 >= s.len() {
        return None;
    }
    let h = s[i + 1].t_s - s[i].t_s;
    for j in i - 2..i + 2 {
        if ((s[j + 1].t_s - s[j].t_s) - h).abs() > 1e-9 * h {
            return None;
        }
    }
    if breaks
        .iter()
        .any(|b| *b > s[i - 2].t_s - 1e-12 && *b < s[i + 2].t_s + 1e-12)
    {
        return None;
    }
    Some((f(i - 2) - f(i - 1) * 8.0 + f(i + 1) * 8.0 - f(i + 2)) * (1.0 / (12.0 * h)))
}

fn masses(s: &Scenario, case: &Case) -> Vec<f64> {
    (0..s.ips.count).map(|k| case.ips[k].mass_kg).collect()
}

/// Bus mass from the momentum balance m0 Δv0 = −Σ m_k Δv_k (IPS masses as applied).
fn bus_mass(s: &Scenario, case: &Case, tr: &Trajectory) -> f64 {
    let (a, b) = (&tr.samples[0], tr.samples.last().unwrap());
    let m = masses(s, case);
    let dv0 = b.bodies[0].v_m_s - a.bodies[0].v_m_s;
    let p: Vector3<f64> = (0..m.len())
        .map(|k| (b.bodies[k + 1].v_m_s - a.bodies[k + 1].v_m_s) * m[k])
        .sum();
    -p.dot(&dv0) / dv0.norm_squared()
}

/// Each IPS's mass from the momentum balance at every row (bus mass as applied).
fn ips_masses(s: &Scenario, tr: &Trajectory) -> Vec<f64> {
    let a = &tr.samples[0];
    let n = s.ips.count;
    let mut rows = Vec::new();
    for x in tr.samples.iter().step_by(7) {
        let dv0 = (x.bodies[0].v_m_s - a.bodies[0].v_m_s) * s.satellite.mass_kg;
        for c in 0..3 {
            let coeffs = (0..n)
                .map(|k| x.bodies[k + 1].v_m_s[c] - a.bodies[k + 1].v_m_s[c])
                .collect();
            rows.push((coeffs, -dv0[c]));
        }
    }
    lsq(&rows)
}

/// Model U: K_k and Ξ_k of each hinge from the torque about its line.
fn hinge_laws(s: &Scenario, case: &Case, tr: &Trajectory) -> Vec<(f64, f64)> {
    let releases = case.release_times_s(s.ips.count);
    (0..s.ips.count)
        .map(|k| {
            let m = case.ips[k].mass_kg;
            let mp = s.unfold_pack_mass_properties(k);
            let j = mp.inertia_kg_m2 * (m / mp.mass_kg);
            // The spring is I_h K per unit angle with I_h of the fixture's pack: a pack of
            // another mass keeps its hinge spring (docs/physics.md §7).
            let i_h = mp.inertia_kg_m2[(0, 0)] + mp.mass_kg * s.unfold.com_lever_m.powi(2);
            let mut rows = Vec::new();
            for i in 0..tr.samples.len() {
                let x = &tr.samples[i];
                if x.t_s <= releases[k] + 3e-3 {
                    continue;
                }
                let (Some(a), Some(wd)) = (
                    d5(tr, i, &releases, |r| tr.samples[r].bodies[k + 1].v_m_s),
                    d5(tr, i, &releases, |r| tr.samples[r].bodies[k + 1].w_rad_s),
                ) else {
                    continue;
                };
                let (sat, ips) = (&x.bodies[0], &x.bodies[k + 1]);
                let (r0, rk) = (unit(&sat.q).unwrap(), unit(&ips.q).unwrap());
                let w = ips.w_rad_s;
                let tau = rk * (j * wd + w.cross(&(j * w)));
                let f = a * m;
                let p = sat.r_m + r0 * s.unfold_hinge_point_m(k);
                let axial = (r0 * Vector3::x()).dot(&(tau - (p - ips.r_m).cross(&f)));
                let h = x.hinges[k];
                rows.push((vec![-i_h * h.alpha_rad, -i_h * h.alpha_dot_rad_s], axial));
            }
            let x = lsq(&rows);
            (x[0], x[1])
        })
        .collect()
}

/// Model U: the pack lever from the geometry of the first row.
fn com_lever(s: &Scenario, tr: &Trajectory) -> f64 {
    let x = &tr.samples[0];
    let r0 = unit(&x.bodies[0].q).unwrap();
    (r0.inverse() * (x.bodies[1].r_m - x.bodies[0].r_m) - s.unfold_hinge_point_m(0)).norm()
}

/// The instant each IPS leaves its stowed pose: the last row it is still there.
fn releases(s: &Scenario, case: &Case, tr: &Trajectory) -> Vec<f64> {
    (0..s.ips.count)
        .map(|k| {
            tr.samples
                .iter()
                .take_while(|x| match case.model {
                    ModelKind::Unfold => x.hinges[k].alpha_rad == s.unfold.stowed_angle_rad,
                    ModelKind::Expand => {
                        let r0 = unit(&x.bodies[0].q).unwrap();
                        let rho = r0.inverse() * (x.bodies[k + 1].r_m - x.bodies[0].r_m);
                        (rho - s.expand_stowed_com_m(k)).norm() < 1e-12
                    }
                })
                .last()
                .map_or(f64::NAN, |x| x.t_s)
        })
        .collect()
}

/// Model E: (k, c) of the translational spring while the tie is slack, and (k_stop,
/// c_stop) of the stop while it is taut, from each IPS's acceleration.
fn expand_laws(s: &Scenario, case: &Case, tr: &Trajectory) -> ((f64, f64), (f64, f64)) {
    let rel = case.release_times_s(s.ips.count);
    let (mut spring, mut stop) = (Vec::new(), Vec::new());
    let k6 = s.expand.stiffness;
    let c6 = s.expand.damping;
    for k in 0..s.ips.count {
        let m = case.ips[k].mass_kg;
        for i in 0..tr.samples.len() {
            let x = &tr.samples[i];
            if x.t_s <= rel[k] {
                continue;
            }
            let taut = |r: usize| {
                tie_stretch(s, k, &tr.samples[r].bodies[0], &tr.samples[r].bodies[k + 1])
                    .unwrap()
                    .0
                    > 0.0
            };
            if i < 2 || i + 2 >= tr.samples.len() {
                continue;
            }
            let all_taut = (i - 2..=i + 2).all(taut);
            let all_slack = (i - 2..=i + 2).all(|r| !taut(r));
            if !(all_taut || all_slack) {
                continue;
            }
            let Some(a) = d5(tr, i, &rel, |r| tr.samples[r].bodies[k + 1].v_m_s) else {
                continue;
            };
            let (sat, ips) = (&x.bodies[0], &x.bodies[k + 1]);
            let (r0, rk) = (unit(&sat.q).unwrap(), unit(&ips.q).unwrap());
            let rho = r0.inverse() * (ips.r_m - sat.r_m);
            let dq = r0.inverse() * rk;
            let delta = rk.inverse() * (ips.r_m - sat.r_m) - dq.inverse() * s.expand_anchor_m(k);
            let ddot = rk.inverse() * (ips.v_m_s - sat.v_m_s - r0 * sat.w_rad_s.cross(&rho));
            let f_b = rk.inverse() * (a * m);
            if all_slack {
                for c in 0..3 {
                    spring.push((vec![-delta[c], -ddot[c]], f_b[c]));
                }
            } else {
                let (d, dd) = tie_stretch(s, k, sat, ips).unwrap();
                let spring_b =
                    -(k6.fixed_view::<3, 3>(0, 0) * delta) - c6.fixed_view::<3, 3>(0, 0) * ddot;
                let u = ips.r_m - (sat.r_m + r0 * s.expand_tie_point_m(k));
                let t = -(rk * (f_b - spring_b)).dot(&u.normalize());
                stop.push((vec![d, dd], t));
            }
        }
    }
    let (a, b) = (lsq(&spring), lsq(&stop));
    ((a[0], a[1]), (b[0], b[1]))
}

/// What each recorded column is recovered as, from a run of `case_name`.
fn recovered(f: &Fixture, plan: &Plan, values: &[f64], case_name: &str) -> Vec<(String, f64, f64)> {
    let s = f.scenario(&plan.overrides(values)).unwrap();
    let case = s.case(case_name).unwrap();
    let settings = match case.model {
        ModelKind::Unfold => Settings::adaptive(1e-12, 1e-13),
        ModelKind::Expand => Settings::adaptive(1e-10, 1e-11),
    };
    let tr = spinsat_newton_euler::simulate(&s, case, Model::Coupled, &settings).unwrap();
    let mut out = Vec::new();
    let n = s.ips.count;
    let w = tr.samples[0].bodies[0].w_rad_s;
    let rel = releases(&s, case, &tr);
    let m = ips_masses(&s, &tr);
    let mut push = |name: String, v: f64, tol: f64| out.push((name, v, tol));
    push("satellite.omega0_rad_s[1]".into(), w.y, 1e-12);
    push("satellite.omega0_rad_s[2]".into(), w.z, 1e-12);
    push("satellite.mass_kg".into(), bus_mass(&s, case, &tr), 1e-6);
    for k in 0..n {
        push(format!("ips{}.mass_kg", k + 1), m[k], 1e-6);
        // Without per-IPS masses, every IPS has the lot mass.
        push(format!("ips.mass_kg#{k}"), m[k], 1e-6);
        push(
            format!("ips{}.release_delay_s", k + 1),
            rel[k] - k as f64 * case.interval_s,
            1e-12,
        );
    }
    match case.model {
        ModelKind::Unfold => {
            push("unfold.com_lever_m".into(), com_lever(&s, &tr), 1e-9);
            for (k, (kk, xi)) in hinge_laws(&s, case, &tr).into_iter().enumerate() {
                push(
                    format!("ips{}.stiffness_scale", k + 1),
                    kk / s.unfold.stiffness_per_s2,
                    1e-4,
                );
                push(
                    format!("ips{}.damping_scale", k + 1),
                    xi / s.unfold.damping_per_s,
                    1e-4,
                );
                push(
                    format!("unfold.stiffness_per_s2#{k}"),
                    kk / case.ips[k].stiffness_scale,
                    1e-4,
                );
                push(
                    format!("unfold.damping_per_s#{k}"),
                    xi / case.ips[k].damping_scale,
                    1e-4,
                );
            }
        }
        ModelKind::Expand => {
            let ((k, c), (ks, _)) = expand_laws(&s, case, &tr);
            push("expand.stiffness.force_disp_n_per_m".into(), k, 1e-4);
            push("expand.damping.force_disp_n_s_per_m".into(), c, 1e-3);
            push("expand.stop.stiffness_n_per_m".into(), ks, 1e-3);
        }
    }
    out
}

/// Check every column of `plan` against what runs of a U and an E case recover; `only`
/// picks the columns checked. Every checked column must be recovered in some case, to its
/// tolerance, and its drawn value must be far enough from the nominal for that to mean
/// something.
fn check(keep: &dyn Fn(&str) -> bool, only: &dyn Fn(&str) -> bool) {
    let text = PAPER_FIXTURE_TOML.to_string();
    let f = Fixture::new(
        &text,
        PAPER_FIXTURE_NAME,
        &[
            Override::number("case[unfold-te0.01].end_s", 0.4),
            Override::number("case[expand-te0.01].end_s", 0.12),
        ],
    )
    .unwrap();
    let base = f.scenario(&[]).unwrap();
    let declared: Vec<_> = base
        .dispersions
        .iter()
        .filter(|d| keep(&d.path))
        .cloned()
        .collect();
    let mut seen = std::collections::BTreeSet::new();
    for case_name in ["unfold-te0.01", "expand-te0.01"] {
        let case = base.case(case_name).unwrap().clone();
        let (plan, prepared) = Plan::new(&f, &base, &case, &declared).unwrap();
        let values = plan.draw(2024, 5).unwrap();
        let rec = recovered(&prepared, &plan, &values, case_name);
        for (col, v) in plan.columns.iter().zip(&values) {
            if !only(&col.name) {
                continue;
            }
            for (name, r, tol) in rec
                .iter()
                .filter(|(n, ..)| n.split('#').next() == Some(&col.name))
            {
                let scale = v.abs().max(1e-3);
                assert!(
                    (r - v).abs() <= tol * scale,
                    "{case_name}: {} applied {v:e}, recovered from the run {r:e} (as {name})",
                    col.name
                );
                let nominal = match col.nominal_from {
                    Some(g) => values[g],
                    None => col.nominal,
                };
                assert!(
                    (v - nominal).abs() > 10.0 * tol * scale,
                    "{}: the draw {v:e} is too close to the nominal {nominal:e} to tell",
                    col.name
                );
                seen.insert(col.name.clone());
            }
        }
    }
    let want: std::collections::BTreeSet<String> = declared
        .iter()
        .flat_map(|d| {
            if d.per_ips() {
                (1..=3)
                    .map(|k| d.path.replace("ips[*]", &format!("ips{k}")))
                    .collect()
            } else {
                vec![d.path.clone()]
            }
        })
        .filter(|n| only(n))
        .collect();
    let missed: Vec<_> = want.difference(&seen).collect();
    assert!(missed.is_empty(), "not recovered from any run: {missed:?}");
}

const PER_IPS: [&str; 3] = [
    "ips[*].mass_kg",
    "ips[*].stiffness_scale",
    "ips[*].damping_scale",
];

#[test]
fn every_global_dispersion_and_the_release_jitter_reach_the_model() {
    check(&|p| !PER_IPS.contains(&p), &|_| true);
}

/// The per-IPS mass, spring and damper factors, written into the case's `[[case.ips]]`.
#[test]
fn the_per_ips_mass_spring_and_damper_reach_the_model() {
    check(&|_| true, &|n| {
        n.ends_with(".mass_kg") && n.starts_with("ips") && n != "ips.mass_kg"
            || n.ends_with("stiffness_scale")
            || n.ends_with("damping_scale")
    });
}
