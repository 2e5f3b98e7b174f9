//! The command line, run as a real process in a temporary directory: every command works
//! with the embedded fixture, bad input exits non-zero with a message naming the field and
//! writes no output file.

use std::path::Path;
use std::process::{Command, Output};

fn spinsat(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spinsat"))
        .args(args)
        .current_dir(dir)
        .env("CI", "true")
        .output()
        .expect("the spinsat binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn cli_scenario_show_prints_derived_quantities() {
    let dir = tempfile::tempdir().unwrap();
    let o = spinsat(dir.path(), &["scenario", "show"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    for needle in [
        "diag(27.000000, 49.625000, 49.625000)",
        "I_h (hinge line)     0.1670833",
        "U deployed",
        "minor axis",
        "expand-te0.08",
    ] {
        assert!(out.contains(needle), "`{needle}` missing from:\n{out}");
    }
}

#[test]
fn cli_help_on_every_subcommand() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        &["--help"][..],
        &["scenario", "show", "--help"],
        &["run", "--help"],
        &["report", "--help"],
    ] {
        let o = spinsat(dir.path(), args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        assert!(
            String::from_utf8_lossy(&o.stdout).contains("Usage"),
            "{args:?}"
        );
    }
}

#[test]
fn cli_bad_fixture_names_the_field_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let text =
        spinsat_scenario::PAPER_FIXTURE_TOML.replacen("interval_s = 0.4", "interval_s = -0.4", 1);
    std::fs::write(dir.path().join("bad.toml"), text).unwrap();
    let o = spinsat(
        dir.path(),
        &[
            "run",
            "--case",
            "unfold-te0.4",
            "--model",
            "coupled",
            "--csv",
            "out.csv",
            "--fixture",
            "bad.toml",
        ],
    );
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains("bad.toml") && err.contains("case[1].interval_s") && err.contains("-0.4"),
        "{err}"
    );
    assert!(!dir.path().join("out.csv").exists());
    let o = spinsat(
        dir.path(),
        &["scenario", "show", "--fixture", "missing.toml"],
    );
    assert!(!o.status.success() && stderr(&o).contains("missing.toml"));
}

#[test]
fn cli_run_writes_a_trajectory_that_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let o = spinsat(
        dir.path(),
        &[
            "run",
            "--case",
            "unfold-te0.4",
            "--model",
            "free-flight",
            "--csv",
            "ff.csv",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let t = spinsat_scenario::Trajectory::read_csv(dir.path().join("ff.csv")).unwrap();
    assert_eq!(t.samples.len(), 2001);
    assert_eq!(t.n_ips(), 3);
    assert!(t.has_hinges());
}

#[test]
fn cli_compare_exit_status_follows_the_tolerance() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    for model in ["coupled", "paper"] {
        let o = spinsat(
            p,
            &[
                "run",
                "--case",
                "unfold-te0.01",
                "--model",
                model,
                "--csv",
                &format!("{model}.csv"),
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let same = spinsat(p, &["compare", "coupled.csv", "coupled.csv"]);
    assert_eq!(same.status.code(), Some(0), "{}", stderr(&same));
    assert!(
        String::from_utf8_lossy(&same.stdout).contains("case `unfold-te0.01`"),
        "the case is inferred"
    );
    let differ = spinsat(
        p,
        &["compare", "coupled.csv", "paper.csv", "--tolerance", "0.01"],
    );
    assert_eq!(differ.status.code(), Some(1), "{}", stderr(&differ));
    assert!(stderr(&differ).contains("exceeds the tolerance"));
    std::fs::write(p.join("junk.csv"), "t,x\n0,1\n").unwrap();
    let junk = spinsat(p, &["compare", "junk.csv", "coupled.csv"]);
    assert_eq!(junk.status.code(), Some(2));
    assert!(
        stderr(&junk).contains("missing column"),
        "{}",
        stderr(&junk)
    );
}
