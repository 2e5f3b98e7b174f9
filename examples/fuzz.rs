//! The fuzzing harness of `spinsat::fuzz` at scale:
//!
//!     cargo run --release --example fuzz -- --cases 1000000 [--seed 1]
//!
//! N mutated fixtures (all parsed, validated and shown; a sample run by every analytic
//! model and by the reference over a horizon cut short, under the integration budget) and
//! N damaged trajectory CSVs (all read; a sample judged). Prints the outcome table, the
//! defects (panics, half-written files) with how to reproduce them, and the wall time; the
//! exit status is 1 when there is any defect.

use std::time::Instant;

use spinsat::fuzz::{Plan, Tally, fuzz_csvs, fuzz_fixtures};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str, default: u64| -> u64 {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .map_or(default, |v| {
                v.parse().unwrap_or_else(|_| {
                    eprintln!("{flag} needs a whole number, got `{v}`");
                    std::process::exit(2)
                })
            })
    };
    let n = value("--cases", 10_000) as usize;
    let plan = Plan::new(value("--seed", 1), n);
    println!(
        "seed {}: {} fixtures ({} run by each analytic model, {} by the reference, horizon {} s, budget {} steps or {} s per run), {} CSVs ({} judged)\n",
        plan.seed,
        plan.fixtures,
        plan.analytic_runs,
        plan.reference_runs,
        plan.horizon_s,
        plan.max_steps,
        plan.timeout.as_secs_f64(),
        plan.csvs,
        plan.csv_judged * 2
    );
    let quiet = |_: f64| {};
    for (what, run) in [
        (
            "fixtures",
            fuzz_fixtures as fn(&Plan, &mut Tally, &dyn Fn(f64)),
        ),
        ("trajectory CSVs", fuzz_csvs),
    ] {
        let start = Instant::now();
        let mut tally = Tally::default();
        run(&plan, &mut tally, &quiet);
        println!("## {what} ({:.1} s)\n", start.elapsed().as_secs_f64());
        println!("{}", tally.render());
        for d in &tally.defects {
            println!("defect: {d}");
        }
        if tally.defect_count() > 0 {
            std::process::exit(1);
        }
    }
}
