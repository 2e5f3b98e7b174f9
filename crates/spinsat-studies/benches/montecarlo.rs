//! The cost of a Monte Carlo run beyond its integration: the draw, the fixture built and
//! validated with the drawn values, and the streamed metrics, against the integration
//! alone (`simulate_to_sink` into a sink that does nothing), per case.
//!
//!     cargo bench -p spinsat-studies --bench montecarlo

use criterion::{Criterion, criterion_group, criterion_main};
use spinsat_newton_euler::Model;
use spinsat_scenario::{PAPER_FIXTURE_NAME, PAPER_FIXTURE_TOML};
use spinsat_studies::montecarlo::Study;
use spinsat_studies::{Accumulator, Engine, Fixture, target_settings};

fn bench(c: &mut Criterion) {
    let f = Fixture::new(PAPER_FIXTURE_TOML, PAPER_FIXTURE_NAME, &[]).unwrap();
    for case in ["unfold-te0.01", "expand-te0.01"] {
        let study = Study::new(&f, case, Engine::analytic(Model::Coupled), 1, 1_000_000).unwrap();
        let (values, scenario) = study.scenario_of(3).unwrap();
        let cs = scenario.case(case).unwrap().clone();
        let settings = target_settings(cs.model);
        let mut g = c.benchmark_group(format!("montecarlo/{case}"));
        g.sample_size(10);
        g.bench_function("integration only", |b| {
            b.iter(|| {
                spinsat_newton_euler::simulate_to_sink(
                    &scenario,
                    &cs,
                    Model::Coupled,
                    &settings,
                    &mut |_| {},
                )
                .unwrap()
            })
        });
        g.bench_function("whole run", |b| b.iter(|| study.run_one(3)));
        g.bench_function("draw and validated fixture", |b| {
            b.iter(|| {
                let v = study.plan.draw(1, 3).unwrap();
                study.fixture.scenario(&study.plan.overrides(&v)).unwrap()
            })
        });
        let traj =
            spinsat_newton_euler::simulate(&scenario, &cs, Model::Coupled, &settings).unwrap();
        g.bench_function("metrics of the rows", |b| {
            b.iter(|| {
                let mut a = Accumulator::new(&scenario, &cs);
                a.push(&traj.samples);
                a.finish().unwrap()
            })
        });
        let _ = values;
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
