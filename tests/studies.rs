//! The study commands as real processes: every one answers --help, a bad --param names
//! itself and writes nothing, a sweep and a small Monte Carlo study write their folders,
//! and `summary` prints what `run --summary` prints.

use std::path::Path;
use std::process::{Command, Output};

/// `spinsat` run in `dir` as a batch job would, outside any array job (shared with
/// `study_size`).
pub(crate) fn spinsat(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spinsat"))
        .args(args)
        .current_dir(dir)
        .env("CI", "true")
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .env_remove("AWS_BATCH_JOB_ARRAY_INDEX")
        .output()
        .expect("the spinsat binary runs")
}

pub(crate) fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn study_commands_answer_help() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        &["sweep", "--help"][..],
        &["montecarlo", "--help"],
        &["montecarlo", "merge", "--help"],
        &["summary", "--help"],
        &["scenario", "dump", "--help"],
    ] {
        let o = spinsat(dir.path(), args);
        assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
        assert!(text(&o.stdout).contains("Usage"), "{args:?}");
    }
}

#[test]
fn a_bad_param_is_an_error_naming_it_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    for (param, needle) in [
        (
            "case[unfold-te0.01].interval=0:0.5:51",
            "no `interval` in the fixture",
        ),
        (
            "case[unfold-te0.01].interval_s=-0.1:0.5:7",
            "case[0].interval_s",
        ),
        ("case[unfold-te0.01].interval_s=0:0.5", "not FROM:TO:N"),
    ] {
        let o = spinsat(
            dir.path(),
            &[
                "sweep",
                "--case",
                "unfold-te0.01",
                "--param",
                param,
                "--out",
                "sw",
            ],
        );
        assert_eq!(o.status.code(), Some(2), "{param}");
        let e = text(&o.stderr);
        assert!(
            e.contains(param.split('=').next().unwrap()) && e.contains(needle),
            "{param}: {e}"
        );
        assert!(!dir.path().join("sw").exists());
    }
}

#[test]
fn a_sweep_and_a_study_write_their_folders_and_summary_matches_run() {
    let dir = tempfile::tempdir().unwrap();
    let short = "case[unfold-te0.01].end_s=0.2";
    let o = spinsat(
        dir.path(),
        &[
            "sweep",
            "--case",
            "unfold-te0.01",
            "--param",
            "unfold.damping_per_s=8:16:3",
            "--set",
            short,
            "--out",
            "sw",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join("sw/sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3 + 1, "{csv}");
    assert!(
        dir.path()
            .join("sw/figures/sweep-unfold-te0.01-loads.svg")
            .exists()
    );
    let o = spinsat(
        dir.path(),
        &[
            "montecarlo",
            "--case",
            "unfold-te0.01",
            "--runs",
            "6",
            "--set",
            short,
            "--out",
            "mc",
            "--csv",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    for f in [
        "runs.parquet",
        "runs.csv",
        "stats.json",
        "stats.md",
        ".spinsat-montecarlo",
    ] {
        assert!(dir.path().join("mc").join(f).exists(), "{f}");
    }
    assert!(
        text(&o.stdout).contains("| peak ‖F_d‖ | N | 6 |"),
        "{}",
        text(&o.stdout)
    );
    // A folder of the user's is refused.
    std::fs::create_dir(dir.path().join("mine")).unwrap();
    std::fs::write(dir.path().join("mine/notes.txt"), "x").unwrap();
    let o = spinsat(
        dir.path(),
        &[
            "montecarlo",
            "--case",
            "unfold-te0.01",
            "--runs",
            "2",
            "--out",
            "mine",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    let o = spinsat(
        dir.path(),
        &[
            "run",
            "--case",
            "unfold-te0.01",
            "--model",
            "coupled",
            "--csv",
            "r.csv",
            "--set",
            short,
            "--summary",
            "--format",
            "json",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let s = spinsat(
        dir.path(),
        &["summary", "r.csv", "--set", short, "--format", "json"],
    );
    assert!(s.status.success(), "{}", text(&s.stderr));
    assert_eq!(text(&o.stdout), text(&s.stdout));
    assert!(text(&s.stdout).contains("\"peak_fd_n\""));
}
