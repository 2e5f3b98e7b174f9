//! The fuzzing harness (`spinsat::fuzz`): mutated fixtures and damaged trajectory CSVs with
//! a fixed seed. Every outcome must be a result or an error with a message — no panic, no
//! hang (each sampled run is bounded by the integration budget), no half-written file or
//! leftover temporary. The gate runs a thousand inputs; the thorough tier twenty thousand
//! with ten times the sampled runs; `cargo run --release --example fuzz -- --cases 1000000`
//! runs the same at any scale.

use spinsat::fuzz::{Plan, Tally, fuzz_csvs, fuzz_fixtures};

fn fuzz(plan: &Plan) {
    let mut tally = Tally::default();
    fuzz_fixtures(plan, &mut tally, &|_| {});
    fuzz_csvs(plan, &mut tally, &|_| {});
    println!("{}", tally.render());
    assert_eq!(tally.defect_count(), 0, "{:#?}", tally.defects);
    // The harness reaches every stage: validation refuses and accepts, models run and are
    // ended by the budget, the reader refuses and the verdict judges.
    let has = |prefix: &str| tally.counts.keys().any(|k| k.starts_with(prefix));
    for stage in [
        "fixture rejected",
        "fixture accepted",
        "ran: coupled",
        "ran: reference",
        "CSV rejected",
        "CSV judged: pass",
    ] {
        assert!(has(stage), "no `{stage}` outcome:\n{}", tally.render());
    }
}

// The step budget bounds every run deterministically; the wall-clock limit only guards
// against a hang (it must not decide outcomes on a loaded machine).

#[test]
fn fuzz_every_input_ends_in_a_result_or_a_clear_error() {
    fuzz(&Plan {
        analytic_runs: 12,
        reference_runs: 2,
        csv_judged: 12,
        timeout: std::time::Duration::from_secs(60),
        ..Plan::new(7, 1000)
    });
}

#[test]
#[ignore = "thorough tier: fuzzing at scale"]
fn fuzz_at_scale_every_input_ends_in_a_result_or_a_clear_error() {
    fuzz(&Plan {
        analytic_runs: 400,
        reference_runs: 40,
        csv_judged: 400,
        timeout: std::time::Duration::from_secs(60),
        ..Plan::new(11, 30000)
    });
}
