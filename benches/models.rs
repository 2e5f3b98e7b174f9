//! Benchmarks of the analytic models: every case × {coupled, paper, free flight} ×
//! {RK4, adaptive Dormand–Prince}. `cargo bench --bench models`; ratios between rows of
//! one run are the numbers to quote (the machines are noisy).
//!
//! RK4 steps: 1e-3 s for model U and 1e-5 s for model E (the E step is bound by the stiff
//! stop; RK4 is unstable beyond ≈ 4e-4 s and inaccurate well before).

use criterion::{Criterion, criterion_group, criterion_main};
use spinsat_newton_euler::{Model, Settings, simulate};
use spinsat_scenario::{ModelKind, Scenario};

fn models(c: &mut Criterion) {
    let s = Scenario::paper();
    let mut g = c.benchmark_group("analytic");
    g.sample_size(10);
    for case in &s.cases {
        let rk4 = match case.model {
            ModelKind::Unfold => 1e-3,
            ModelKind::Expand => 1e-5,
        };
        for model in [Model::Coupled, Model::Paper, Model::FreeFlight] {
            for (label, settings) in [
                ("adaptive", Settings::default()),
                ("adaptive-1e-8", Settings::adaptive(1e-8, 1e-9)),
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
