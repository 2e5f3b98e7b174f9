//! Model E's two integrators in one run, at equal measured accuracy
//! (docs/work-precision.md, `cargo run --release --example work_precision_e`): Dormand–
//! Prince 5(4) at rtol 1e-9 and Radau IIA 5 at rtol 1e-12 reach about the same verdict
//! errors against a tight solution (Radau's e_ω, pulse onsets and impulses equal or
//! smaller), on expand-te0.01 (0.5 s) and on model E's flight to 12 s (covers, deployment,
//! ten seconds of flight). Dormand–Prince at rtol 1e-12, the default of the deployment
//! cases, is the third row of the case. `cargo bench --bench integrators`; throughput is
//! simulated seconds, so `elem/s` reads as simulated seconds per wall-clock second.
//! Quote the ratios between rows of one run (the machines are noisy).

use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use spinsat_newton_euler::{Model, Settings, simulate, simulate_flight};
use spinsat_scenario::Scenario;

fn integrators(c: &mut Criterion) {
    let s = Scenario::paper();
    let mut g = c.benchmark_group("model-e-integrators");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    let case = s
        .case("expand-te0.01")
        .expect("a case of the default fixture");
    g.throughput(Throughput::Elements(1));
    for (label, settings) in [
        ("dopri5-rtol-1e-12", Settings::default()),
        ("dopri5-rtol-1e-9", Settings::adaptive(1e-9, 1e-10)),
        ("radau5-rtol-1e-12", Settings::implicit(1e-12, 1e-13)),
    ] {
        // Per simulated second: the case is 0.5 s, so two runs per iteration.
        g.bench_function(format!("expand-te0.01/{label}"), |b| {
            b.iter(|| {
                for _ in 0..2 {
                    simulate(&s, case, Model::Coupled, &settings).expect("the case runs");
                }
            })
        });
    }
    let mut flight = s.case("flight-expand").expect("a flight").clone();
    flight.end_s = 12.0;
    g.throughput(Throughput::Elements(12));
    for (label, settings) in [
        ("dopri5-rtol-1e-9", Settings::adaptive(1e-9, 1e-10)),
        ("radau5-rtol-1e-12", Settings::implicit(1e-12, 1e-13)),
    ] {
        g.bench_function(format!("flight-expand-12s/{label}"), |b| {
            b.iter(|| {
                simulate_flight(&s, &flight, Model::Coupled, &settings).expect("the flight runs")
            })
        });
    }
    g.finish();
}

criterion_group!(benches, integrators);
criterion_main!(benches);
