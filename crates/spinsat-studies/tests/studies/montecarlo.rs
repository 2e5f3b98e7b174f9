//! Monte Carlo studies: shards merge into exactly the unsharded table and statistics, a
//! shard re-run reproduces its file, a run re-run alone reproduces its row, missing and
//! duplicated runs are refused by name, failing runs are recorded with their error.

use std::path::{Path, PathBuf};

use spinsat_newton_euler::{Budget, Model};
use spinsat_scenario::{Override, PAPER_FIXTURE_NAME, PAPER_FIXTURE_TOML};
use spinsat_studies::merge::{self, TABLE};
use spinsat_studies::montecarlo::Study;
use spinsat_studies::shard::Shard;
use spinsat_studies::table::{Status, TableReader};
use spinsat_studies::{Engine, Fixture, metrics};

const CASE: &str = "unfold-te0.01";

/// The paper fixture with its dispersions, case unfold-te0.01 cut to 0.15 s.
fn fixture(extra: &str) -> Fixture {
    let text = format!("{PAPER_FIXTURE_TOML}{extra}");
    Fixture::new(
        &text,
        PAPER_FIXTURE_NAME,
        &[Override::number(format!("case[{CASE}].end_s"), 0.15)],
    )
    .unwrap()
}

fn study(runs: u64) -> Study {
    Study::new(
        &fixture(""),
        CASE,
        Engine::analytic(Model::Coupled),
        11,
        runs,
    )
    .unwrap()
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn whole(dir: &Path, s: &Study) {
    s.write_table(&dir.join(TABLE), None, &|_| {}).unwrap();
    merge::finish(dir, true).unwrap();
}

#[test]
fn shards_merge_into_the_unsharded_table_and_statistics_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let s = study(23);
    let one = tmp.path().join("one");
    whole(&one, &s);
    let shards = tmp.path().join("shards");
    for i in 0..3 {
        let shard = Shard { index: i, count: 3 };
        s.write_table(&shards.join(shard.file_name()), Some(shard), &|_| {})
            .unwrap();
    }
    // Re-running a shard reproduces its file.
    let again = tmp.path().join("again");
    let shard = Shard { index: 1, count: 3 };
    s.write_table(&again.join(shard.file_name()), Some(shard), &|_| {})
        .unwrap();
    assert_eq!(
        bytes(&again.join(shard.file_name())),
        bytes(&shards.join(shard.file_name()))
    );
    let merged = tmp.path().join("merged");
    merge::merge(std::slice::from_ref(&shards), &merged.join(TABLE)).unwrap();
    merge::finish(&merged, true).unwrap();
    for f in [
        "runs.parquet",
        "runs.csv",
        "stats.json",
        "stats.md",
        "figures/mc-unfold-te0.01-peak_fd_n.svg",
    ] {
        assert_eq!(bytes(&one.join(f)), bytes(&merged.join(f)), "{f} differs");
    }
    // And the table holds every run once, in order, each with its draws.
    let rows: Vec<_> = TableReader::open(&one.join(TABLE))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(
        rows.iter().map(|r| r.run).collect::<Vec<_>>(),
        (0..23).collect::<Vec<_>>()
    );
    assert!(
        rows.iter()
            .all(|r| r.status == Status::Ok && r.applied.iter().all(Option::is_some))
    );
    assert_ne!(rows[0].applied, rows[1].applied);
}

#[test]
fn a_run_rerun_alone_reproduces_its_row_and_its_trajectory_its_metrics() {
    let tmp = tempfile::tempdir().unwrap();
    let s = study(9);
    whole(tmp.path(), &s);
    let rows: Vec<_> = TableReader::open(&tmp.path().join(TABLE))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    // A study of another size draws run 6 the same.
    let other = study(1000);
    assert_eq!(other.run_one(6), rows[6]);
    // Its trajectory, simulated alone and written out, gives the recorded metrics.
    let (_, scenario) = other.scenario_of(6).unwrap();
    let case = scenario.case(CASE).unwrap();
    let traj = spinsat_newton_euler::simulate(
        &scenario,
        case,
        Model::Coupled,
        &spinsat_studies::target_settings(case.model),
    )
    .unwrap();
    let csv = tmp.path().join("run-6.csv");
    traj.write_csv(&csv).unwrap();
    let back = spinsat_scenario::Trajectory::read_csv(&csv).unwrap();
    let m = metrics::of_samples(&scenario, case, &back.samples).unwrap();
    assert_eq!(m.values().to_vec(), rows[6].metrics);
}

#[test]
fn missing_and_duplicated_runs_are_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let s = study(12);
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    for i in [0, 2, 3] {
        let shard = Shard { index: i, count: 4 };
        s.write_table(&a.join(shard.file_name()), Some(shard), &|_| {})
            .unwrap();
    }
    let e = merge::merge(std::slice::from_ref(&a), &tmp.path().join("m.parquet")).unwrap_err();
    assert!(
        e.to_string()
            .contains("runs 3–5 of the 12 runs are missing"),
        "{e}"
    );
    let shard = Shard { index: 1, count: 4 };
    s.write_table(&a.join(shard.file_name()), Some(shard), &|_| {})
        .unwrap();
    std::fs::create_dir_all(&b).unwrap();
    let dup = Shard { index: 2, count: 4 }.file_name();
    std::fs::copy(a.join(&dup), b.join(&dup)).unwrap();
    let e = merge::merge(&[a.clone(), b.clone()], &tmp.path().join("m.parquet"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("runs 6–8 are duplicated") && e.contains(&dup),
        "{e}"
    );
    assert!(
        !tmp.path().join("m.parquet").exists(),
        "nothing is written on failure"
    );
    // Without the duplicate, the merge goes through.
    merge::merge(std::slice::from_ref(&a), &tmp.path().join("m.parquet")).unwrap();
    // A shard of another study (another seed) is refused.
    let c = tmp.path().join("c");
    let other = Study::new(&fixture(""), CASE, Engine::analytic(Model::Coupled), 12, 12).unwrap();
    let shard = Shard { index: 0, count: 1 };
    other
        .write_table(&c.join(shard.file_name()), Some(shard), &|_| {})
        .unwrap();
    let e = merge::merge(&[a, PathBuf::from(&c)], &tmp.path().join("n.parquet"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("shards of different studies"), "{e}");
}

#[test]
fn invalid_draws_and_failed_runs_are_recorded_with_their_error() {
    let tmp = tempfile::tempdir().unwrap();
    // Half the draws give a negative bus mass; the model's budget ends every other run.
    let bare = spinsat_scenario::paper_fixture_without_dispersions();
    let text = format!(
        "{bare}\n[[dispersion]]\npath = \"satellite.mass_kg\"\nuniform = [-100.0, 200.0]\n"
    );
    let f = Fixture::new(
        &text,
        "t",
        &[Override::number(format!("case[{CASE}].end_s"), 0.15)],
    )
    .unwrap();
    let engine = Engine::Analytic {
        model: Model::Coupled,
        settings: None,
        budget: Some(Budget {
            max_steps: 5,
            ..Budget::default()
        }),
    };
    let s = Study::new(&f, CASE, engine, 3, 16).unwrap();
    s.write_table(&tmp.path().join(TABLE), None, &|_| {})
        .unwrap();
    let rows: Vec<_> = TableReader::open(&tmp.path().join(TABLE))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(rows.len(), 16);
    let invalid: Vec<_> = rows
        .iter()
        .filter(|r| r.status == Status::Invalid)
        .collect();
    let failed: Vec<_> = rows.iter().filter(|r| r.status == Status::Failed).collect();
    assert!(!invalid.is_empty() && !failed.is_empty());
    for r in &invalid {
        assert!(r.applied[0].unwrap() <= 0.0);
        assert!(
            r.error.as_ref().unwrap().contains("satellite.mass_kg"),
            "{:?}",
            r.error
        );
    }
    for r in &failed {
        assert!(r.error.as_ref().unwrap().contains("steps"), "{:?}", r.error);
        assert!(r.metrics.iter().all(Option::is_none));
    }
    let stats = spinsat_studies::stats::of_table(&tmp.path().join(TABLE)).unwrap();
    assert_eq!((stats.invalid + stats.failed, stats.ok), (16, 0));
}
