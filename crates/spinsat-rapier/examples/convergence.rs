//! Convergence of the rapier reference with the step size, the impulse-joint cross-check,
//! the default reference's own error against a finer reference, and the wall time of every
//! case at the default settings.
//!
//! ```text
//! cargo run --release -p spinsat-rapier --example convergence            # every part
//! cargo run --release -p spinsat-rapier --example convergence -- unfold  # one part:
//!                                           unfold | expand | impulse | default | wall
//! cargo run --release -p spinsat-rapier --example convergence -- --quick # coarse steps only
//! ```
//!
//! Model E runs use the default pulse refinement (pulse steps dt/1000).
use std::time::Instant;

use spinsat_rapier::{
    ConvergenceTable, Errors, JointKind, ReferenceSettings, convergence_study, free_flight,
    reference_accuracy, simulate, simulate_detailed, trajectory_errors,
};
use spinsat_scenario::{ModelKind, Scenario};

fn row(label: &str, e: &Errors, model: ModelKind, order: Option<f64>) {
    let order = order.map_or("".to_string(), |p| format!("{p:.2}"));
    match model {
        ModelKind::Unfold => println!(
            "| {label} | {:.2e} | {order} | {:.2e} | {:.2e} | {:.2e} |",
            e.e_omega_nrmse, e.alpha_max_rad, e.fd_nrmse, e.md_nrmse
        ),
        ModelKind::Expand => println!(
            "| {label} | {:.2e} | {order} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {:.2e} |",
            e.e_omega_nrmse,
            e.impulse_max_rel,
            e.peak_max_rel,
            e.tightening_max_s,
            e.fd_nrmse,
            e.md_nrmse
        ),
    }
}

fn header(model: ModelKind) {
    match model {
        ModelKind::Unfold => {
            println!("| run | e_ω NRMSE | order | max Δα (rad) | F_d NRMSE | M_d NRMSE |");
            println!("|---|---:|---:|---:|---:|---:|");
        }
        ModelKind::Expand => {
            println!(
                "| run | e_ω NRMSE | order | impulse (rel) | peak (rel) | tightening (s) | F_d NRMSE | M_d NRMSE |"
            );
            println!("|---|---:|---:|---:|---:|---:|---:|---:|");
        }
    }
}

fn print_table(t: &ConvergenceTable) {
    println!("\n### {} — errors against {}\n", t.case, t.reference);
    header(t.model);
    for r in &t.rows {
        let label = format!(
            "dt = {:.0e} s ({} steps, {:.2} s)",
            r.dt_s, r.steps, r.wall_s
        );
        row(&label, &r.errors, t.model, r.order);
    }
    for r in &t.richardson {
        let label = format!("Richardson ({:.0e}, {:.0e})", r.coarse_dt_s, r.fine_dt_s);
        row(&label, &r.errors, t.model, None);
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Scenario::paper();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let picked: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    let only = |what: &str| picked.is_empty() || picked.iter().any(|a| *a == what);
    let u = scenario.case("unfold-te0.01")?;
    let e = scenario.case("expand-te0.01")?;

    if only("unfold") {
        let dts: &[f64] = if quick {
            &[1e-3, 1e-4, 1e-5]
        } else {
            &[1e-3, 1e-4, 1e-5, 1e-6]
        };
        print_table(&convergence_study(&scenario, u, dts)?);
    }
    if only("expand") {
        // 1e-3 s is refused: beyond the explicit stop's stability limit.
        let s = ReferenceSettings {
            expand_dt_s: 1e-3,
            expand_richardson: false,
            ..Default::default()
        };
        if let Err(err) = simulate(&scenario, e, &s) {
            println!("\n{} at dt = 1e-3 s: {err}", e.name);
        }
        let dts: &[f64] = if quick {
            &[1e-4, 1e-5]
        } else {
            &[1e-4, 1e-5, 1e-6]
        };
        print_table(&convergence_study(&scenario, e, dts)?);
    }
    if only("impulse") {
        // Maximal coordinates against the default (multibody, Richardson) reference.
        let reference = simulate(&scenario, u, &ReferenceSettings::default())?;
        let ff = free_flight(&scenario, u, &ReferenceSettings::default())?;
        println!(
            "\n### {} — impulse joints against the default multibody reference\n",
            u.name
        );
        header(ModelKind::Unfold);
        for dt in [1e-4, 1e-5] {
            for joints in [JointKind::Impulse, JointKind::Multibody] {
                let s = ReferenceSettings {
                    joints,
                    ..ReferenceSettings::single(dt)
                };
                let t0 = Instant::now();
                let traj = simulate(&scenario, u, &s)?;
                let wall = t0.elapsed().as_secs_f64();
                let label = format!("{joints:?}, dt = {dt:.0e} s ({wall:.2} s)");
                row(
                    &label,
                    &trajectory_errors(&traj, &reference, &ff)?,
                    ModelKind::Unfold,
                    None,
                );
            }
        }
    }
    if only("default") {
        println!("\n### The default reference against a finer one\n");
        println!(
            "| case | e_ω NRMSE | F_d NRMSE (all, outside pulses) | M_d NRMSE (all, outside pulses) | max Δα (rad) | onset (s) | impulse (rel) | peak (rel) | pulses |"
        );
        println!("|---|---:|---:|---:|---:|---:|---:|---:|---|");
        for case in &scenario.cases {
            let a = reference_accuracy(&scenario, case)?;
            if case == &scenario.cases[0] {
                println!("<!-- {} against {} -->", a.measured, a.against);
            }
            println!(
                "| {} | {:.2e} | {:.2e}, {:.2e} | {:.2e}, {:.2e} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {}, {} |",
                case.name,
                a.e_omega_nrmse,
                a.fd_nrmse,
                a.fd_nrmse_outside_pulses,
                a.md_nrmse,
                a.md_nrmse_outside_pulses,
                a.alpha_max_rad,
                a.onset_max_s,
                a.impulse_max_rel,
                a.peak_max_rel,
                a.pulses,
                a.pulses_finer
            );
        }
    }
    if only("wall") {
        println!("\n### Wall time at the default settings\n");
        println!("| case | wall (s) | rows | rapier steps | Richardson | stop pulses |");
        println!("|---|---:|---:|---:|---|---:|");
        for case in &scenario.cases {
            let t0 = Instant::now();
            let r = simulate_detailed(&scenario, case, &ReferenceSettings::default(), &|_| {})?;
            println!(
                "| {} | {:.2} | {} | {} | {} | {} |",
                case.name,
                t0.elapsed().as_secs_f64(),
                r.trajectory.samples.len(),
                r.steps,
                if r.extrapolated {
                    "yes"
                } else {
                    "no (fine run)"
                },
                r.pulses.len()
            );
        }
    }
    Ok(())
}
