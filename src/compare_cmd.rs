//! `spinsat compare A.csv B.csv`: judge trajectory A against reference B.

use std::path::Path;

use anyhow::{Context, Result, bail};
use nalgebra::UnitQuaternion;
use spinsat_compare as compare;
use spinsat_scenario::{Case, ModelKind, Scenario, Trajectory};

/// Outcome of a comparison: the largest vector NRMSE among e_ω, F_d, M_d.
pub struct Verdict {
    pub worst: f64,
    pub what: &'static str,
}

fn read(path: &Path) -> Result<Trajectory> {
    let t = Trajectory::read_csv(path)?;
    compare::validate(&t, &path.display().to_string())?;
    Ok(t)
}

/// Does `traj` keep IPS k in its stowed pose exactly until `case` releases it?
fn releases_match(s: &Scenario, case: &Case, traj: &Trajectory) -> bool {
    let n = s.ips.count;
    let rel = case.release_times_s(n);
    let stowed_gap = |smp: &spinsat_scenario::Sample, k: usize| -> f64 {
        let sat = &smp.bodies[0];
        let ips = &smp.bodies[k + 1];
        let q0 = UnitQuaternion::new_normalize(sat.q);
        match case.model {
            ModelKind::Unfold => {
                let dq = q0.inverse() * UnitQuaternion::new_normalize(ips.q);
                let a0 = Scenario::unfold_relative_attitude(s.unfold.stowed_angle_rad);
                dq.angle_to(&a0)
            }
            ModelKind::Expand => {
                let rho = q0.inverse() * (ips.r_m - sat.r_m);
                (rho - s.expand_stowed_com_m(k)).norm()
            }
        }
    };
    (1..n).all(|k| {
        let locked_ok = traj
            .samples
            .iter()
            .filter(|x| x.t_s < rel[k] - 1e-9)
            .all(|x| stowed_gap(x, k) < 1e-7);
        let moved = traj
            .samples
            .iter()
            .filter(|x| x.t_s > rel[k] + 0.02)
            .any(|x| stowed_gap(x, k) > 1e-5);
        locked_ok && moved
    })
}

/// The fixture's case that produced `traj`: same model, same IPS count, same horizon,
/// and IPS kept stowed exactly until their release times.
pub fn infer_case<'a>(s: &'a Scenario, traj: &Trajectory) -> Result<&'a Case> {
    let end = traj.samples.last().map_or(0.0, |x| x.t_s);
    let kind = if traj.has_hinges() {
        ModelKind::Unfold
    } else {
        ModelKind::Expand
    };
    let candidates: Vec<&Case> = s
        .cases
        .iter()
        .filter(|c| c.model == kind && (c.end_s - end).abs() <= 1e-6 * c.end_s.max(1.0))
        .filter(|_| traj.n_ips() == s.ips.count)
        .collect();
    let matching: Vec<&Case> = candidates
        .iter()
        .copied()
        .filter(|c| releases_match(s, c, traj))
        .collect();
    match (matching.as_slice(), candidates.as_slice()) {
        ([c], _) => Ok(c),
        ([], [c]) => Ok(c),
        _ => bail!(
            "cannot tell which case of {} this trajectory ({} model, {} IPS, ends at {end} s) belongs to; \
             candidates: {}; name it with --case",
            s.source,
            kind.as_str(),
            traj.n_ips(),
            if candidates.is_empty() {
                "none".to_string()
            } else {
                candidates
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        ),
    }
}

/// Compare `a` (the model) with `b` (the reference) and print the tables.
pub fn run(
    scenario: &Scenario,
    a_path: &Path,
    b_path: &Path,
    case_name: Option<&str>,
    tolerance: f64,
) -> Result<Verdict> {
    let a = read(a_path)?;
    let b = read(b_path)?;
    let case = match case_name {
        Some(n) => scenario.case(n)?,
        None => infer_case(scenario, &b).context("identifying the case of the reference file")?,
    };
    let ff = spinsat_newton_euler::simulate(
        scenario,
        case,
        spinsat_newton_euler::Model::FreeFlight,
        &spinsat_newton_euler::Settings::default(),
    )?;
    let la = compare::Loads::from_case(scenario, case, &a)
        .with_context(|| format!("loads of {}", a_path.display()))?;
    let lb = compare::Loads::from_case(scenario, case, &b)
        .with_context(|| format!("loads of {}", b_path.display()))?;
    let loads = compare::disturbance_table_loads(&la, &lb)?;
    let dev = compare::deviation_table(&a, &b, &ff)?;
    let (an, bn) = (a_path.display().to_string(), b_path.display().to_string());
    println!("# {an} vs {bn} (case `{}`)\n", case.name);
    println!("## Disturbance (Table-2 style; reference = {bn})\n");
    println!("{}", compare::render_table(&loads, &an, &bn));
    println!("## Deviations from free flight\n");
    println!("{}", compare::render_table(&dev, &an, &bn));
    // A reference that is identically zero over the window (free flight against free
    // flight) gives 0 when the model is zero too, and ∞ otherwise.
    let nrmse = |t: &compare::Table, q: &str| {
        t.group(q).map_or(f64::INFINITY, |g| {
            g.vector_nrmse.unwrap_or(if g.rms_norm_model == 0.0 {
                0.0
            } else {
                f64::INFINITY
            })
        })
    };
    let e_w = match compare::e_omega_nrmse(&a, &b, &ff) {
        Ok(x) => x,
        Err(compare::CompareError::ZeroReference { .. }) => nrmse(&dev, "e_w"),
        Err(e) => return Err(e.into()),
    };
    let rows = [
        ("e_ω", e_w),
        ("F_d", nrmse(&loads, "F_d")),
        ("M_d", nrmse(&loads, "M_d")),
    ];
    println!("## Verdict (vector NRMSE, tolerance {tolerance:e})\n");
    println!("| quantity | NRMSE | |\n|---|---|---|");
    let mut verdict = Verdict {
        worst: 0.0,
        what: "e_ω",
    };
    for (what, x) in rows {
        let ok = x <= tolerance;
        println!(
            "| {what} | {} | {} |",
            compare::fmt_sig(x, 3),
            if ok { "pass" } else { "FAIL" }
        );
        // NaN (an undefined ratio) counts as the worst.
        if x.is_nan() || x > verdict.worst {
            verdict = Verdict { worst: x, what };
        }
    }
    Ok(verdict)
}
