//! Benchmarks of the whole flights (stowed flight, cover separations, deployment, free
//! flight): each `[[flight]]` of the default fixture by the coupled model at the report's
//! flight settings and as free flight, and model U's flight by the rapier reference.
//! `cargo bench --bench flight`. Criterion's throughput is set to the simulated seconds
//! of a run, so `elem/s` reads as simulated seconds per wall-clock second; quote ratios
//! between rows of one run (the machines are noisy).
//!
//! The reference costs about a second per simulated second: it runs `flight-unfold`
//! to 10 s (the deployment and 8.5 s of free flight) instead of the full minute.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use spinsat::flight::flight_settings;
use spinsat_newton_euler::{Model, simulate_flight};
use spinsat_rapier::ReferenceSettings;
use spinsat_scenario::{ModelKind, Scenario};

fn flights(c: &mut Criterion) {
    let s = Scenario::paper();
    let mut g = c.benchmark_group("flight");
    g.sample_size(10);
    for case in &s.flights {
        g.throughput(Throughput::Elements(case.end_s.round() as u64));
        for model in [Model::Coupled, Model::FreeFlight] {
            let settings = flight_settings(case.model);
            g.bench_function(format!("{}/{}", case.name, model.as_str()), |b| {
                b.iter(|| simulate_flight(&s, case, model, &settings).expect("the flights run"))
            });
        }
        if case.model == ModelKind::Unfold {
            let mut short = case.clone();
            short.end_s = 10.0;
            g.throughput(Throughput::Elements(10));
            g.bench_function(format!("{}/reference-to-10s", case.name), |b| {
                b.iter(|| {
                    spinsat_rapier::simulate_flight(&s, &short, &ReferenceSettings::default())
                        .expect("the reference flies")
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, flights);
criterion_main!(benches);
