//! Benchmarks of the rapier reference per case at its default settings (a Richardson
//! pair), and of `spinsat report` end to end (every model on every case, the convergence
//! study, rendering). Slow: seconds per iteration. `cargo bench --bench reference`.

use criterion::{Criterion, criterion_group, criterion_main};
use spinsat_rapier::ReferenceSettings;
use spinsat_scenario::Scenario;

fn reference(c: &mut Criterion) {
    let s = Scenario::paper();
    let mut g = c.benchmark_group("reference");
    g.sample_size(10);
    for case in &s.cases {
        g.bench_function(case.name.as_str(), |b| {
            b.iter(|| {
                spinsat_rapier::simulate(&s, case, &ReferenceSettings::default())
                    .expect("the reference runs")
            })
        });
    }
    g.finish();
}

fn report(c: &mut Criterion) {
    let s = Scenario::paper();
    let mut g = c.benchmark_group("report");
    g.sample_size(10);
    g.bench_function("end-to-end", |b| {
        b.iter(|| {
            let runs: Vec<_> = spinsat::pipeline::run_all(&s, None, &|_, _| {})
                .expect("every model runs")
                .into_iter()
                .map(|(r, _)| r)
                .collect();
            let conv = spinsat::pipeline::convergence(&s).expect("the study runs");
            spinsat::pipeline::report_files(&s, &runs, &conv, None, "embedded fixtures/paper.toml")
                .expect("the report renders")
        })
    });
    g.finish();
}

criterion_group!(benches, reference, report);
criterion_main!(benches);
