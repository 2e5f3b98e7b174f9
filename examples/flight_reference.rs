//! A whole flight of model U or E, by the coupled model and by the rapier reference: the
//! flight's verdict (the case's measures and θ, the spin rate, each departed cover's CoM
//! velocity and rate), the reference's audit of every stage and separation, and what each
//! run cost per simulated second (one run each, same process: quote the ratio). The gate
//! runs the same comparison on short flights and the thorough tier on long ones
//! (`tests/reference_flight.rs`).
//!
//! `cargo run --release --example flight_reference [-- --case flight-expand] [--end 60]
//! [--ref-dt 1e-5] [--halving] [--wrong]`
//!
//! * `--halving` runs the reference again at half its step and prints every measure at
//!   both steps and their ratio: a ratio near 4 says the difference is the reference's
//!   own O(h²) error (after its Richardson extrapolation), not the model's.
//! * `--wrong` judges the two wrong flight models as well: covers ejected with m_c ΔV
//!   instead of μ_c ΔV, and cover 1's mass 1 % heavy.
//!
//! The exit status says whether the coupled model passes the bars of the flight's length
//! ([`flight_bars`]: 0) or not (1).
//!
//! **The bars of the long flights.** The reference's own error grows with the flight's
//! length. Over the minute of model U its |ΔH|/|H0| reaches 1.95e-6 at the default step
//! 1e-5 s, and the coupled model's difference from it is (`--end 60 --halving`):
//!
//! | measure | step 1e-5 s | 5e-6 s | ratio |
//! |---|---:|---:|---:|
//! | e_ω NRMSE | 2.51e-6 | 6.30e-7 | 3.98 |
//! | F_d NRMSE | 2.41e-7 | 6.02e-8 | 4.00 |
//! | M_d NRMSE | 5.37e-6 | 1.35e-6 | 3.98 |
//! | max \|Δα\| (rad) | 5.10e-8 | 1.28e-8 | 3.98 |
//! | θ, max \|Δθ\| (rad) | 5.67e-7 | 1.43e-7 | 3.97 |
//! | spin rate | 1.02e-8 | 2.63e-9 | 3.87 |
//! | cover CoM velocity / ΔV | 9.93e-7 | 2.52e-7 | 3.94 |
//! | cover rate | 2.21e-6 | 5.45e-7 | 4.06 |
//!
//! Halving the step divides every one by 3.9–4.1: the difference is the reference's O(h²)
//! error, not the model's. The minute is judged at about four times the default step's
//! values where the flight's bars do not suffice — e_ω 1e-5, M_d 2e-5 NRMSE, θ 2.5e-6 rad,
//! the covers' rate 1e-5 ([`long_flight_bars`]). Model E to 12 s (`--case flight-expand
//! --end 12 --halving`; its reference 16.4 s of one core, 1.37 s per simulated second):
//!
//! | measure | step 1e-5 s | 5e-6 s | ratio |
//! |---|---:|---:|---:|
//! | e_ω NRMSE | 1.70e-7 | 3.84e-8 | 4.42 |
//! | pulse onset, max \|Δt\| (s) | 1.19e-8 | 3.85e-9 | 3.08 |
//! | pulse impulse | 3.26e-6 | 1.85e-6 | 1.76 |
//! | pulse peak | 7.50e-6 | 2.55e-6 | 2.94 |
//! | F_d NRMSE outside the pulses | 3.65e-6 | 1.61e-6 | 2.27 |
//! | M_d NRMSE outside the pulses | 1.28e-6 | 3.43e-7 | 3.74 |
//! | θ, max \|Δθ\| (rad) | 4.88e-8 | 1.18e-8 | 4.14 |
//! | spin rate | 2.27e-8 | 9.98e-9 | 2.27 |
//! | cover CoM velocity / ΔV | 9.92e-7 | 2.52e-7 | 3.93 |
//! | cover rate | 7.12e-8 | 1.54e-8 | 4.62 |
//!
//! θ, which grows with the nutation of model E's deployed composite, is over the flight's
//! default bar by 12 s (the thorough tier judges it there at 2e-7 rad, four times the
//! default step's value); every other measure is within the defaults. The pulse measures
//! converge more slowly (ratios 1.8–3.1: the pulse step is its own, a thousandth of the
//! base step, and the pulses are over by 2 s, so these are the values of the short flight
//! as well). The minute of model E (`--case flight-expand --end 60 --halving`): e_ω
//! 5.49e-6 → 1.36e-6 (ratio 4.04), M_d outside the pulses 1.28e-5 → 3.16e-6 (4.04), θ
//! 1.94e-6 → 4.80e-7 rad (4.05), the spin rate 3.89e-8 → 1.06e-8 (3.66), the covers'
//! velocity 9.92e-7 → 2.52e-7 (3.93) and rate 2.22e-6 → 5.45e-7 (4.08), the pulse
//! measures as at 12 s: the reference's O(h²) error again. Its long bars are e_ω 2e-5,
//! θ 8e-6 rad and the covers' rate 1e-5 (3.6–4.5× the default step's values).
//!
//! **What model E's minute costs.** The reference took 59.5–69.5 s of one core at its
//! default step (1.0–1.2 s per simulated second; 147 s at half the step), the coupled model
//! at rtol 1e-10 16–19 s. What bounds it is the taut stiff tie: the pair's coarse run must
//! stay below the explicit stop's stability limit (1.16e-4 s, so 1e-4 s with the fine run
//! at 1e-5 s), every simulated second is then ≈ 1.1e5 rapier steps of both runs, and each
//! is stepped twice (the run, then the replay that samples it on the rows its events
//! decide). The stop pulses are a fixed part: the flight to 2 s, its nine pulses stepped at
//! a thousandth of the step, took 4.6 s.

use std::time::Instant;

use spinsat_compare::{Bars, FlightSubject, Measure, VerdictTable, audit_flight, judge_flight};
use spinsat_newton_euler::{FlightRun, Model, Settings, simulate, simulate_flight};
use spinsat_scenario::{Case, FlightTrajectory, ModelKind, Scenario};

/// The coupled model's settings for a flight compared with the reference: model U at the
/// default tolerance, model E at rtol 1e-10 (its global error 10–100× below the tolerance,
/// docs/physics.md §8, far below the reference's).
pub fn coupled_settings(model: ModelKind) -> Settings {
    match model {
        ModelKind::Unfold => Settings::default(),
        ModelKind::Expand => Settings::adaptive(1e-10, 1e-11),
    }
}

/// The bars of a flight of `end_s` seconds: the flight's defaults up to 10 s, the long
/// flight's beyond.
pub fn flight_bars(model: ModelKind, end_s: f64) -> anyhow::Result<Bars> {
    if end_s <= 10.0 {
        Ok(Bars::default_for_flight(model))
    } else {
        long_flight_bars(model)
    }
}

/// The bars of a flight longer than 10 s (see the module's documentation for why).
pub fn long_flight_bars(model: ModelKind) -> anyhow::Result<Bars> {
    let mut bars = Bars::default_for_flight(model);
    match model {
        ModelKind::Unfold => {
            bars.set(Measure::EOmega, 1e-5)?;
            bars.set(Measure::Md, 2e-5)?;
            bars.set(Measure::Nutation, 2.5e-6)?;
            bars.set(Measure::CoverRate, 1e-5)?;
        }
        ModelKind::Expand => {
            bars.set(Measure::EOmega, 2e-5)?;
            bars.set(Measure::Nutation, 8e-6)?;
            bars.set(Measure::CoverRate, 1e-5)?;
        }
    }
    Ok(bars)
}

/// The two wrong flight models, each the coupled model with one error: `m_c-impulse`
/// ejects each cover with J = m_c ΔV (the reduced mass μ_c of docs/physics.md §11
/// forgotten), `cover-mass` carries cover 1 with a mass 1 % heavy.
pub fn wrong_flights(
    s: &Scenario,
    case: &Case,
    right: &FlightRun,
) -> anyhow::Result<Vec<(&'static str, FlightRun)>> {
    let mut impulse = s.clone();
    for sep in &right.separations {
        let c = &mut impulse.covers[sep.cover];
        c.separation_speed_m_s *= c.mass_kg / sep.effective_mass_kg;
    }
    let mut heavy = s.clone();
    heavy.covers[0].mass_kg *= 1.01;
    let mut out = Vec::new();
    for (name, w) in [("m_c-impulse", impulse), ("cover-mass", heavy)] {
        out.push((
            name,
            simulate_flight(&w, case, Model::Coupled, &coupled_settings(case.model))?,
        ));
    }
    Ok(out)
}

fn verdict(
    s: &Scenario,
    case: &Case,
    name: &str,
    model: &FlightTrajectory,
    reference: &FlightTrajectory,
    bars: &Bars,
) -> anyhow::Result<VerdictTable> {
    let ff = simulate(s, case, Model::FreeFlight, &Settings::default())?;
    Ok(judge_flight(
        s,
        case,
        &FlightSubject::new(name, model),
        &FlightSubject::new("reference", reference),
        &ff,
        bars,
    )?)
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| args.iter().position(|a| a == flag).map(|i| args.get(i + 1));
    let seconds = |flag: &str| -> anyhow::Result<Option<f64>> {
        match value(flag) {
            None => Ok(None),
            Some(None) => anyhow::bail!("{flag} needs a value in seconds"),
            Some(Some(v)) => match v.parse::<f64>() {
                Ok(x) if x.is_finite() && x > 0.0 => Ok(Some(x)),
                _ => anyhow::bail!("{flag}: `{v}` is not a positive number of seconds"),
            },
        }
    };
    let name = match value("--case") {
        None => "flight-unfold".to_string(),
        Some(Some(v)) => v.clone(),
        Some(None) => anyhow::bail!("--case needs a flight's name"),
    };
    let s = Scenario::paper();
    let mut case = s
        .flights
        .iter()
        .find(|c| c.name == name)
        .ok_or_else(|| anyhow::anyhow!("--case {name}: the fixture has no such [[flight]]"))?
        .clone();
    if let Some(end) = seconds("--end")? {
        case.end_s = end;
    }
    let mut reference = spinsat_rapier::ReferenceSettings::default();
    if let Some(dt) = seconds("--ref-dt")? {
        reference.dt_s = dt;
        reference.expand_dt_s = dt;
    }
    let bars = flight_bars(case.model, case.end_s)?;
    let t0 = Instant::now();
    let c = simulate_flight(&s, &case, Model::Coupled, &coupled_settings(case.model))?;
    let t_coupled = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let r = spinsat_rapier::simulate_flight(&s, &case, &reference)?;
    let t_reference = t0.elapsed().as_secs_f64();
    let step = match case.model {
        ModelKind::Unfold => reference.dt_s,
        ModelKind::Expand => reference.expand_dt_s,
    };
    let v = verdict(&s, &case, "coupled", &c.flight, &r, &bars)?;
    println!(
        "{} to {} s, reference step {step:e} s\n\n{}",
        case.name,
        case.end_s,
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
    println!(
        "cost per simulated second: coupled {:.2} ms, reference {:.0} ms ({:.0}× the coupled); reference wall time {:.1} s",
        1e3 * t_coupled / case.end_s,
        1e3 * t_reference / case.end_s,
        t_reference / t_coupled,
        t_reference
    );
    if args.iter().any(|a| a == "--halving") {
        let half = reference.refined(2.0);
        let t0 = Instant::now();
        let r2 = spinsat_rapier::simulate_flight(&s, &case, &half)?;
        let t_half = t0.elapsed().as_secs_f64();
        let v2 = verdict(&s, &case, "coupled", &c.flight, &r2, &bars)?;
        println!(
            "\nthe coupled model against the reference at step {step:e} s and {:e} s ({t_half:.1} s):\n",
            step / 2.0
        );
        println!("| measure | step h | step h/2 | ratio |\n|---|---:|---:|---:|");
        for l in &v.lines {
            let (Some(x), Some(y)) = (l.value, v2.value(l.measure)) else {
                continue;
            };
            let ratio = if y != 0.0 { x / y } else { f64::NAN };
            println!("| {} | {x:.3e} | {y:.3e} | {ratio:.2} |", l.measure.label());
        }
    }
    if args.iter().any(|a| a == "--wrong") {
        for (name, w) in wrong_flights(&s, &case, &c)? {
            let vw = verdict(&s, &case, name, &w.flight, &r, &bars)?;
            println!("\n{name}:\n\n{}", vw.render_markdown());
        }
    }
    std::process::exit(if v.passed() { 0 } else { 1 });
}
