//! The whole flight of model U, the full minute (or `--end S` seconds), by the coupled
//! model and by the rapier reference: the verdict at the default bars, the reference's
//! audit of every stage and separation, the agreement of the nutation angle θ and the spin
//! rate, and what each run cost per simulated second (one run each, same process: quote
//! the ratio). The gate runs the same comparison to 4 s, the thorough tier the minute
//! (`tests/reference_flight.rs`).
//!
//! `cargo run --release --example flight_reference [-- --end 60] [--ref-dt 1e-5]`
//!
//! **The bars of the long flight.** Over the minute the reference's own error grows with
//! time: its |ΔH|/|H0| reaches 1.95e-6 at the default step 1e-5 s, and the coupled model's
//! difference from it is e_ω 2.51e-6, F_d 2.40e-7, M_d 5.37e-6 NRMSE, max |Δα| 5.1e-8 rad
//! and θ 7.8e-5 (relative). Halving the reference's step divides every one of them by
//! 3.98–4.0 (6.30e-7, 6.02e-8, 1.35e-6, 1.28e-8 rad, 1.95e-5; its ΔH 4.85e-7): the
//! difference is the reference's O(h²) error, not the model's. The long flight is judged
//! at four times the default step's values — e_ω 1e-5, F_d 1e-6, M_d 2e-5 NRMSE, |Δα|
//! 1e-6 rad (the case bars' where they suffice) — and the exit status says whether it
//! passes them (0) or not (1). The 4 s flight in the gate keeps the case bars.

use std::time::Instant;

use spinsat_compare::{Bars, Measure, Subject, asymmetry, audit_flight, judge};
use spinsat_newton_euler::{Model, Settings, simulate, simulate_flight};
use spinsat_scenario::Scenario;

/// The bars of the minute of flight (see the module's documentation for why).
fn long_flight_bars() -> anyhow::Result<Bars> {
    let mut bars = Bars::default_for(spinsat_scenario::ModelKind::Unfold);
    bars.set(Measure::EOmega, 1e-5)?;
    bars.set(Measure::Md, 2e-5)?;
    Ok(bars)
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let s = Scenario::paper();
    let mut case = s
        .flights
        .iter()
        .find(|c| c.name == "flight-unfold")
        .ok_or_else(|| anyhow::anyhow!("the fixture has no flight `flight-unfold`"))?
        .clone();
    let seconds = |flag: &str| -> anyhow::Result<Option<f64>> {
        let Some(i) = args.iter().position(|a| a == flag) else {
            return Ok(None);
        };
        let v = args
            .get(i + 1)
            .ok_or_else(|| anyhow::anyhow!("{flag} needs a value in seconds"))?;
        match v.parse::<f64>() {
            Ok(x) if x.is_finite() && x > 0.0 => Ok(Some(x)),
            _ => anyhow::bail!("{flag}: `{v}` is not a positive number of seconds"),
        }
    };
    if let Some(end) = seconds("--end")? {
        case.end_s = end;
    }
    let mut reference = spinsat_rapier::ReferenceSettings::default();
    if let Some(dt) = seconds("--ref-dt")? {
        reference.dt_s = dt;
    }
    let t0 = Instant::now();
    let c = simulate_flight(&s, &case, Model::Coupled, &Settings::default())?;
    let t_coupled = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let r = spinsat_rapier::simulate_flight(&s, &case, &reference)?;
    let t_reference = t0.elapsed().as_secs_f64();
    let ff = simulate(&s, &case, Model::FreeFlight, &Settings::default())?;
    let v = judge(
        &s,
        &case,
        &Subject::new("coupled", &c.flight.trajectory),
        &Subject::new("reference", &r.trajectory),
        &ff,
        &long_flight_bars()?,
    )?;
    println!(
        "{} to {} s, reference step {:e} s\n\n{}",
        case.name,
        case.end_s,
        reference.dt_s,
        v.render_markdown()
    );
    let a = audit_flight(&s, &case, &r)?;
    println!("reference audit (stage: ΔP/scale, ΔH/|H0|, energy rise/E):");
    for st in &a.stages {
        println!(
            "  {:<28} {:.2e} {:.2e} {:.2e}",
            st.name, st.momentum_drift_rel, st.angular_momentum_drift_rel, st.energy_rise_rel
        );
    }
    for sep in &a.separations {
        println!(
            "  separation: energy jump against ½ μ ΔV², relative {:.2e}",
            sep.rel_error()
        );
    }
    let ac = asymmetry(&s, &case, &c.flight.trajectory, Some(&c.flight.covers))?;
    let ar = asymmetry(&s, &case, &r.trajectory, Some(&r.covers))?;
    let worst = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .map(|(a, b)| ((a - b) / a).abs())
            .fold(0.0, f64::max)
    };
    println!(
        "max relative difference: θ {:.2e}, spin rate {:.2e}",
        worst(&ac.nutation_rad, &ar.nutation_rad),
        worst(&ac.spin_rate_rad_s, &ar.spin_rate_rad_s)
    );
    println!(
        "cost per simulated second: coupled {:.2} ms, reference {:.0} ms ({:.0}× the coupled)",
        1e3 * t_coupled / case.end_s,
        1e3 * t_reference / case.end_s,
        t_reference / t_coupled
    );
    std::process::exit(if v.passed() { 0 } else { 1 });
}
