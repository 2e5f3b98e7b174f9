//! The size of a study, refused before anything is written: a Monte Carlo study of no
//! runs, and a study or sweep whose estimated wall time (one nominal run timed on this
//! machine, times the runs per thread) exceeds `--max-hours`. The same study under a bound
//! it fits runs and writes its folder.

use std::path::Path;
use std::process::Output;

use crate::studies::{spinsat, text};

/// A 0.3 s deployment keeps each run to milliseconds.
const SHORT: &str = "case[unfold-te0.01].end_s=0.3";

fn montecarlo(dir: &Path, runs: &str, max_hours: &str) -> Output {
    spinsat(
        dir,
        &[
            "montecarlo",
            "--case",
            "unfold-te0.01",
            "--runs",
            runs,
            "--max-hours",
            max_hours,
            "--set",
            SHORT,
            "--out",
            "mc",
        ],
    )
}

#[test]
fn a_study_of_no_runs_is_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let o = montecarlo(dir.path(), "0", "1");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("--runs 0"), "{}", text(&o.stderr));
    assert!(!dir.path().join("mc").exists());
}

/// A million runs of a few milliseconds each are minutes on two threads: over a bound of a
/// hundredth of a second they are refused, naming the runs, the estimate and the flag; a
/// bound that is not a positive number is refused; the same study of 4 runs under the
/// default bound writes its table.
#[test]
fn a_study_over_its_time_bound_is_refused_and_one_under_it_runs() {
    let dir = tempfile::tempdir().unwrap();
    let o = montecarlo(dir.path(), "1000000", "2.8e-6");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    let e = text(&o.stderr);
    assert!(
        e.contains("--runs 1000000") && e.contains("1000000 runs") && e.contains("--max-hours"),
        "{e}"
    );
    assert!(!dir.path().join("mc").exists());
    let o = montecarlo(dir.path(), "4", "0");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("--max-hours must be"),
        "{}",
        text(&o.stderr)
    );
    assert!(!dir.path().join("mc").exists());
    let o = montecarlo(dir.path(), "4", "1");
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(dir.path().join("mc/runs.parquet").exists());
}

/// A sweep of 1000 × 1000 points (each axis at its largest N), at least 0.1 ms each, is
/// refused over a bound of 36 s.
#[test]
fn a_sweep_over_its_time_bound_is_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let o = spinsat(
        dir.path(),
        &[
            "sweep",
            "--case",
            "unfold-te0.01",
            "--param",
            "unfold.damping_per_s=8:16:1000",
            "--param",
            "case[unfold-te0.01].interval_s=0:0.1:1000",
            "--max-hours",
            "0.01",
            "--out",
            "sw",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    let e = text(&o.stderr);
    assert!(
        e.contains("1000001 points") && e.contains("--max-hours 0.01"),
        "{e}"
    );
    assert!(!dir.path().join("sw").exists());
}
