//! Convergence of the rapier reference with the step size, and wall time at the default
//! settings, for one model-U case (`unfold-te0.01`) and one model-E case (`expand-te0.01`).
//!
//! ```text
//! cargo run --release -p spinsat-rapier --example convergence
//! ```
use std::time::Instant;

use spinsat_rapier::{ConvergenceTable, Errors, ReferenceSettings, convergence_study, simulate};
use spinsat_scenario::{ModelKind, Scenario};

fn print_errors(label: &str, e: &Errors, model: ModelKind, order: Option<f64>) {
    let order = order.map_or("     ".to_string(), |p| format!("{p:5.2}"));
    match model {
        ModelKind::Unfold => println!(
            "| {label:>22} | {:9.2e} | {order} | {:9.2e} | {:9.2e} | {:9.2e} |",
            e.e_omega_nrmse, e.alpha_max_rad, e.fd_nrmse, e.md_nrmse
        ),
        ModelKind::Expand => println!(
            "| {label:>22} | {:9.2e} | {order} | {:9.2e} | {:9.2e} | {:9.2e} | {:9.2e} | {:9.2e} |",
            e.e_omega_nrmse,
            e.impulse_max_rel,
            e.peak_max_rel,
            e.tightening_max_s,
            e.fd_nrmse,
            e.md_nrmse
        ),
    }
}

fn print_table(t: &ConvergenceTable) {
    println!("\n### {} — errors against {}\n", t.case, t.reference);
    match t.model {
        ModelKind::Unfold => {
            println!("| run | e_ω NRMSE | order | max Δα (rad) | F_d NRMSE | M_d NRMSE |");
            println!("|---:|---:|---:|---:|---:|---:|");
        }
        ModelKind::Expand => {
            println!(
                "| run | e_ω NRMSE | order | impulse (rel) | peak (rel) | tightening (s) | F_d NRMSE | M_d NRMSE |"
            );
            println!("|---:|---:|---:|---:|---:|---:|---:|---:|");
        }
    }
    for r in &t.rows {
        print_errors(
            &format!("dt = {:.0e} s ({:.2} s)", r.dt_s, r.wall_s),
            &r.errors,
            t.model,
            r.order,
        );
    }
    for r in &t.richardson {
        print_errors(
            &format!("R({:.0e}, {:.0e})", r.coarse_dt_s, r.fine_dt_s),
            &r.errors,
            t.model,
            None,
        );
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Scenario::paper();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let u = scenario.case("unfold-te0.01")?;
    let e = scenario.case("expand-te0.01")?;
    let u_dts: &[f64] = if quick {
        &[1e-3, 1e-4]
    } else {
        &[1e-3, 1e-4, 1e-5]
    };
    let e_dts: &[f64] = if quick {
        &[1e-4, 1e-5]
    } else {
        &[1e-4, 1e-5, 1e-6, 1e-7]
    };
    print_table(&convergence_study(&scenario, u, u_dts)?);
    // Model E at 1e-3 s is refused: beyond the explicit stop's stability limit.
    let mut s = ReferenceSettings::single(1e-3);
    s.expand_dt_s = 1e-3;
    if let Err(err) = simulate(&scenario, e, &s) {
        println!("\nexpand-te0.01 at dt = 1e-3 s: {err}");
    }
    print_table(&convergence_study(&scenario, e, e_dts)?);

    println!("\n### Wall time at the default settings\n");
    println!("| case | wall (s) | rows |");
    println!("|---|---:|---:|");
    for case in &scenario.cases {
        let t0 = Instant::now();
        let traj = simulate(&scenario, case, &ReferenceSettings::default())?;
        println!(
            "| {} | {:.2} | {} |",
            case.name,
            t0.elapsed().as_secs_f64(),
            traj.samples.len()
        );
    }
    Ok(())
}
