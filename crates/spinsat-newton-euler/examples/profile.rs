//! One simulation, nothing else: the unit to profile or to count instructions of.
//!
//! `cargo build --release -p spinsat-newton-euler --example profile`, then e.g.
//! `valgrind --tool=callgrind target/release/examples/profile expand-te0.01 coupled target`
//!
//! Arguments: case, model (coupled | paper | free-flight), setting (adaptive: the default
//! rtol 1e-12 | target: the accuracy-target tolerance of the benchmarks, rtol 1e-10 for
//! model U and 1e-7 for model E | rk4: 1e-3 s for U, 1e-5 s for E), the same rows as
//! `cargo bench --bench models`.

use spinsat_newton_euler::{Model, Settings, simulate_with_stats};
use spinsat_scenario::{ModelKind, Scenario};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [case, model, setting] = args.as_slice() else {
        eprintln!("usage: profile <case> <coupled|paper|free-flight> <adaptive|target|rk4>");
        std::process::exit(2);
    };
    let s = Scenario::paper();
    let case = s.cases.iter().find(|c| c.name == *case).unwrap_or_else(|| {
        eprintln!("no case `{case}`");
        std::process::exit(2)
    });
    let model = match model.as_str() {
        "coupled" => Model::Coupled,
        "paper" => Model::Paper,
        "free-flight" => Model::FreeFlight,
        other => {
            eprintln!("unknown model `{other}`");
            std::process::exit(2)
        }
    };
    let unfold = case.model == ModelKind::Unfold;
    let settings = match setting.as_str() {
        "adaptive" => Settings::default(),
        "target" if unfold => Settings::adaptive(1e-10, 1e-11),
        "target" => Settings::adaptive(1e-7, 1e-8),
        "rk4" => Settings::rk4(if unfold { 1e-3 } else { 1e-5 }),
        other => {
            eprintln!("unknown setting `{other}`");
            std::process::exit(2)
        }
    };
    let (traj, stats) = simulate_with_stats(&s, case, model, &settings).expect("the case runs");
    println!(
        "{} rows, {} steps, {} evaluations",
        traj.samples.len(),
        stats.steps,
        stats.evals
    );
}
