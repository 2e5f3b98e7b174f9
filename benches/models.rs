//! Benchmarks of the analytic models: every case × {coupled, paper, free flight} ×
//! {RK4, adaptive Dormand–Prince}. `cargo bench --bench models`; ratios between rows of
//! one run are the numbers to quote (the machines are noisy).
//!
//! Settings per row:
//! * `adaptive`: the default, Dormand–Prince 5(4) at rtol 1e-12 (goldens, report);
//! * `target`: the loosest tolerance that meets the accuracy of the performance targets on
//!   the final state — 1e-10 for model U (rtol 1e-10), 1e-8 for model E (rtol 1e-7) —
//!   measured by `cargo run --release -p spinsat-newton-euler --example work_precision`;
//! * `rk4`: 1e-3 s for model U and 1e-5 s for model E (the E step is bound by the stiff
//!   stop; RK4 is unstable beyond ≈ 4e-4 s and inaccurate well before).

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use spinsat_newton_euler::{Model, Settings, simulate};
use spinsat_scenario::{ModelKind, Scenario};

fn models(c: &mut Criterion) {
    let s = Scenario::paper();
    let mut g = c.benchmark_group("analytic");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    for case in &s.cases {
        let (rk4, target_rtol) = match case.model {
            ModelKind::Unfold => (1e-3, 1e-10),
            ModelKind::Expand => (1e-5, 1e-7),
        };
        for model in [Model::Coupled, Model::Paper, Model::FreeFlight] {
            for (label, settings) in [
                ("adaptive", Settings::default()),
                (
                    "target",
                    Settings::adaptive(target_rtol, target_rtol / 10.0),
                ),
                ("rk4", Settings::rk4(rk4)),
            ] {
                let id = format!("{}/{}/{}", case.name, model.as_str(), label);
                g.bench_function(id, |b| {
                    b.iter(|| simulate(&s, case, model, &settings).expect("the paper cases run"))
                });
            }
        }
    }
    g.finish();
}

criterion_group!(benches, models);
criterion_main!(benches);
