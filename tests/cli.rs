//! The command line, run as a real process in a temporary directory (never the repository
//! root): every command works with the embedded fixture; the exit status is 0 done or pass,
//! 1 a verdict over its bar, 2 an error; bad input is an error naming the field and writes
//! no output file.

use std::path::Path;
use std::process::{Command, Output};

/// `spinsat` run in `dir`, its cache (of `report`) in `dir` too, never the user's.
fn spinsat(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spinsat"))
        .args(args)
        .current_dir(dir)
        .env("CI", "true")
        .env("SPINSAT_CACHE_DIR", dir.join(".cache"))
        .output()
        .expect("the spinsat binary runs")
}

/// `spinsat` with extra environment variables.
fn spinsat_env(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spinsat"))
        .args(args)
        .current_dir(dir)
        .env("CI", "true")
        .env("SPINSAT_CACHE_DIR", dir.join(".cache"))
        .envs(env.iter().copied())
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
        &["scenario", "--help"],
        &["scenario", "show", "--help"],
        &["run", "--help"],
        &["compare", "--help"],
        &["report", "--help"],
        &["golden", "--help"],
        &["check", "--help"],
    ] {
        let o = spinsat(dir.path(), args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(out.contains("Usage"), "{args:?}");
        assert!(
            !out.contains("SPEC"),
            "{args:?} cites a document users do not have"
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
    assert_eq!(o.status.code(), Some(2));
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
    assert!(o.status.code() == Some(2) && stderr(&o).contains("missing.toml"));
    let o = spinsat(
        dir.path(),
        &[
            "run", "--case", "nope", "--model", "coupled", "--csv", "out.csv",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("nope") && stderr(&o).contains("unfold-te0.01"));
    assert!(!dir.path().join("out.csv").exists());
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
fn cli_run_rk4_and_the_reference_at_a_coarser_step() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let args = |model: &str, out: &str, extra: &[&str]| -> Vec<String> {
        let mut a: Vec<String> = [
            "run",
            "--case",
            "unfold-te0.01",
            "--model",
            model,
            "--csv",
            out,
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let run = |a: Vec<String>| {
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        spinsat(p, &a)
    };
    let o = run(args("coupled", "rk4.csv", &["--rk4-step-s", "1e-3"]));
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(args("reference", "ref.csv", &["--ref-dt", "1e-4"]));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("reference"), "{}", stderr(&o));
    // Both are right models of the case, one at a coarser accuracy than the other: the
    // RK4 run is within the loosened bar of the coarse reference.
    let o = spinsat(
        p,
        &[
            "compare",
            "rk4.csv",
            "ref.csv",
            "--tolerance",
            "1e-3",
            "--bar",
            "hinge-angle=1e-4",
        ],
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let t = spinsat_scenario::Trajectory::read_csv(p.join("ref.csv")).unwrap();
    assert_eq!(t.samples.len(), 2001);
    for bad in [
        args("coupled", "x.csv", &["--rk4-step-s", "0"]),
        args("reference", "x.csv", &["--ref-dt", "-1"]),
        args("coupled", "x.csv", &["--rtol", "NaN"]),
    ] {
        let o = run(bad.clone());
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert!(!p.join("x.csv").exists());
    }
}

fn golden(case: &str) -> String {
    format!(
        "{}/fixtures/golden/reference/{case}.csv",
        env!("CARGO_MANIFEST_DIR")
    )
}

#[test]
fn cli_compare_passes_right_models_and_fails_wrong_ones_on_both_model_kinds() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    for case in ["unfold-te0.01", "expand-te0.01"] {
        for model in ["coupled", "paper"] {
            let out = format!("{case}.{model}.csv");
            let o = spinsat(p, &["run", "--case", case, "--model", model, "--csv", &out]);
            assert!(o.status.success(), "{}", stderr(&o));
        }
        let right = spinsat(
            p,
            &["compare", &format!("{case}.coupled.csv"), &golden(case)],
        );
        let stdout = String::from_utf8_lossy(&right.stdout);
        assert_eq!(
            right.status.code(),
            Some(0),
            "{case}: {stdout}{}",
            stderr(&right)
        );
        assert!(
            stdout.contains(&format!("case `{case}`")),
            "the case is inferred"
        );
        assert!(stdout.contains("Verdict: pass."), "{stdout}");
        let wrong = spinsat(p, &["compare", &format!("{case}.paper.csv"), &golden(case)]);
        assert_eq!(wrong.status.code(), Some(1), "{case}: {}", stderr(&wrong));
        assert!(stderr(&wrong).contains("e-omega"), "{}", stderr(&wrong));
        // The JSON verdict for another team's CI.
        let json = spinsat(
            p,
            &[
                "compare",
                &format!("{case}.paper.csv"),
                &golden(case),
                "--format",
                "json",
            ],
        );
        assert_eq!(json.status.code(), Some(1));
        let out = String::from_utf8_lossy(&json.stdout);
        assert!(
            out.contains("\"passed\": false") && out.contains("\"measure\": \"e-omega\""),
            "{out}"
        );
    }
}

/// Flight CSVs compared without `--case`: the flight they belong to is inferred (the
/// flights are candidates beside the cases) and judged with the flight's own lines — θ,
/// the spin rate and the departed covers — for both model kinds. A flight to 1.7 s (the
/// covers gone, the deployment and its stop pulses) keeps the runs short; the same `--set`
/// is given to every command so that the files fit the flight. The coupled model at rtol
/// 1e-12 against itself at 1e-10 passes (the reference's flights are judged in-process by
/// `reference_flight`); the same file with cover1's x velocity 1 mm/s off (2e-3 of its
/// ΔV, 400× the bar) fails, naming the covers' velocity.
#[test]
fn cli_compare_infers_a_flight_and_judges_its_covers() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    for flight in ["flight-unfold", "flight-expand"] {
        let set = format!("flight[{flight}].end_s=1.7");
        for (rtol, out) in [("1e-12", "a.csv"), ("1e-10", "b.csv")] {
            let o = spinsat(
                p,
                &[
                    "run", "--case", flight, "--model", "coupled", "--rtol", rtol, "--csv", out,
                    "--set", &set,
                ],
            );
            assert!(o.status.success(), "{flight}: {}", stderr(&o));
        }
        let o = spinsat(p, &["compare", "a.csv", "b.csv", "--set", &set]);
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(0), "{flight}: {stdout}{}", stderr(&o));
        assert!(
            stdout.contains(&format!("case `{flight}`")),
            "{flight} is not inferred: {stdout}"
        );
        for line in [
            "nutation θ",
            "spin rate",
            "cover CoM velocity",
            "cover rate",
        ] {
            assert!(
                stdout.contains(line),
                "{flight}: no `{line}` line: {stdout}"
            );
        }
        assert!(stdout.contains("Verdict: pass."), "{stdout}");
        let text = std::fs::read_to_string(p.join("a.csv")).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap();
        let col = header.split(',').position(|h| h == "cover1_vx").unwrap();
        let mut off = vec![header.to_string()];
        for l in lines {
            let mut f: Vec<String> = l.split(',').map(str::to_string).collect();
            f[col] = (f[col].parse::<f64>().unwrap() + 1e-3).to_string();
            off.push(f.join(","));
        }
        std::fs::write(p.join("off.csv"), off.join("\n") + "\n").unwrap();
        let o = spinsat(p, &["compare", "off.csv", "b.csv", "--set", &set]);
        assert_eq!(o.status.code(), Some(1), "{flight}: {}", stderr(&o));
        assert!(stderr(&o).contains("cover-velocity"), "{}", stderr(&o));
    }
}

#[test]
fn cli_compare_refuses_what_it_cannot_judge() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let o = spinsat(
        p,
        &[
            "run",
            "--case",
            "unfold-te0.01",
            "--model",
            "coupled",
            "--csv",
            "u.csv",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(p.join("u.csv")).unwrap();
    let cut: Vec<&str> = text.lines().take(100).collect();
    std::fs::write(p.join("cut.csv"), cut.join("\n") + "\n").unwrap();
    std::fs::write(p.join("junk.csv"), "t,x\n0,1\n").unwrap();
    for (args, needle) in [
        (
            vec!["compare", "cut.csv", &golden("unfold-te0.01")],
            "spans",
        ),
        (
            vec!["compare", "u.csv", &golden("expand-te0.01")],
            "hinge columns",
        ),
        (
            vec![
                "compare",
                "u.csv",
                &golden("unfold-te0.01"),
                "--case",
                "unfold-te0.4",
            ],
            "does not belong to case `unfold-te0.4`",
        ),
        (vec!["compare", "junk.csv", "u.csv"], "missing column"),
        (
            vec![
                "compare",
                "u.csv",
                &golden("unfold-te0.01"),
                "--tolerance",
                "NaN",
            ],
            "--tolerance",
        ),
        (
            vec![
                "compare",
                "u.csv",
                &golden("unfold-te0.01"),
                "--bar",
                "pulse-onset=1e-7",
            ],
            "does not apply to model unfold",
        ),
    ] {
        let o = spinsat(p, &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn cli_check_finds_the_goldens_from_any_directory() {
    let dir = tempfile::tempdir().unwrap();
    let o = spinsat(dir.path(), &["check"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{out}{}", stderr(&o));
    assert_eq!(
        out.lines().filter(|l| l.starts_with("pass ")).count(),
        // Every case by three analytic models and by the reference.
        4 * spinsat_scenario::Scenario::paper().cases.len(),
        "{out}"
    );
    // A folder without goldens: an error that says how to point at them, nothing written.
    let o = spinsat(dir.path(), &["check", "--dir", "."]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--dir"), "{}", stderr(&o));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn cli_golden_writes_the_analytic_goldens_where_it_is_told() {
    let dir = tempfile::tempdir().unwrap();
    let o = spinsat(dir.path(), &["golden", "--kind", "analytic", "--dir", "g"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let files = std::fs::read_dir(dir.path().join("g/analytic"))
        .unwrap()
        .count();
    assert_eq!(files, 3 * spinsat_scenario::Scenario::paper().cases.len());
    assert!(!dir.path().join("g/reference").exists());
    let o = spinsat(dir.path(), &["check", "--dir", "g"]);
    assert_eq!(o.status.code(), Some(2), "no reference goldens there");
}

/// The report is the same byte for byte on one thread and on two, and with the reference's
/// studies computed or read from the cache (the thorough tier's
/// `cli_the_whole_report_on_one_thread_is_the_committed_one` does it on the whole report).
#[test]
fn cli_report_writes_a_deterministic_report_into_out() {
    // A short fixture (one model-U case of 0.1 s) keeps the reference runs small.
    let dir = tempfile::tempdir().unwrap();
    let text = spinsat_scenario::PAPER_FIXTURE_TOML;
    let head = &text[..text.find("[[case]]").unwrap()];
    let fixture = format!(
        "{head}[[case]]\nname = \"short\"\nmodel = \"unfold\"\ninterval_s = 0.01\nend_s = 0.1\noutput_step_s = 1.0e-3\n"
    );
    std::fs::write(dir.path().join("short.toml"), fixture).unwrap();
    let cache = dir.path().join("cache");
    let cache = cache.to_str().unwrap();
    let mut bytes = Vec::new();
    for (out, threads, said) in [
        ("r1", "1", "computed and cached"),
        ("r2", "2", "from the cache"),
        ("r3", "2", ""),
    ] {
        let mut args = vec!["report", "--fixture", "short.toml", "--out", out];
        if said.is_empty() {
            args.push("--no-cache");
        }
        let env = [("RAYON_NUM_THREADS", threads), ("SPINSAT_CACHE_DIR", cache)];
        let o = spinsat_env(dir.path(), &args, &env);
        assert!(o.status.success(), "{}", stderr(&o));
        if said.is_empty() {
            assert!(!stderr(&o).contains("cache"), "{}", stderr(&o));
        } else {
            assert!(stderr(&o).contains(said), "{out}: {}", stderr(&o));
        }
        let md = std::fs::read(dir.path().join(out).join("validation.md")).unwrap();
        assert!(dir.path().join(out).join("figures/short-f_d.svg").exists());
        bytes.push(md);
    }
    assert_eq!(
        bytes[0], bytes[1],
        "one thread and two, computed and cached"
    );
    assert_eq!(bytes[0], bytes[2], "cached and recomputed (--no-cache)");
    // A fixture without off-nominal cases or flights says so instead of empty tables.
    let md = String::from_utf8_lossy(&bytes[0]);
    assert!(md.contains("no case with per-IPS changes"), "{md}");
    assert!(md.contains("no `[[flight]]`"), "{md}");
}

/// Start `spinsat` on `args` in `dir`, wait until `ready` holds (up to 20 s), send it
/// SIGTERM, and return its exit status.
fn interrupt(dir: &Path, args: &[&str], ready: impl Fn() -> bool) -> Option<i32> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_spinsat"))
        .args(args)
        .current_dir(dir)
        .env("CI", "true")
        .env("SPINSAT_CACHE_DIR", dir.join(".cache"))
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("the spinsat binary runs");
    let start = std::time::Instant::now();
    while !ready() && start.elapsed().as_secs() < 20 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(kill.success());
    child.wait().expect("the child ends").code()
}

fn temporaries(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.contains(".spinsat-") && name.ends_with(".tmp")
                || name.contains(".new-")
                || name.contains(".old-")
            {
                out.push(name.clone());
            }
            if e.path().is_dir() {
                stack.push(e.path());
            }
        }
    }
    out
}

#[test]
fn cli_an_interrupted_run_leaves_the_previous_output_and_no_temporary() {
    // A 1000 s horizon: the streamed CSV grows for seconds, so the signal lands mid-write.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let text = spinsat_scenario::PAPER_FIXTURE_TOML.replacen("end_s = 2.0", "end_s = 1000.0", 1);
    std::fs::write(p.join("long.toml"), text).unwrap();
    std::fs::write(p.join("out.csv"), "previous\n").unwrap();
    let writing = || {
        std::fs::read_dir(p)
            .unwrap()
            .flatten()
            .any(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
    };
    let code = interrupt(
        p,
        &[
            "run",
            "--case",
            "unfold-te0.01",
            "--model",
            "coupled",
            "--csv",
            "out.csv",
            "--fixture",
            "long.toml",
        ],
        writing,
    );
    assert_eq!(code, Some(2));
    assert_eq!(
        std::fs::read_to_string(p.join("out.csv")).unwrap(),
        "previous\n"
    );
    assert!(temporaries(p).is_empty(), "{:?}", temporaries(p));
}

#[test]
fn cli_an_interrupted_report_leaves_the_previous_report() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    std::fs::create_dir(p.join("rep")).unwrap();
    std::fs::write(p.join("rep/.spinsat-report"), "marker\n").unwrap();
    std::fs::write(p.join("rep/validation.md"), "previous\n").unwrap();
    let started = std::time::Instant::now();
    let code = interrupt(p, &["report", "--out", "rep"], || {
        started.elapsed().as_millis() > 1500
    });
    assert_eq!(code, Some(2));
    assert_eq!(
        std::fs::read_to_string(p.join("rep/validation.md")).unwrap(),
        "previous\n"
    );
    assert!(temporaries(p).is_empty(), "{:?}", temporaries(p));
}

#[test]
fn cli_report_and_golden_never_replace_a_folder_they_did_not_write() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    std::fs::create_dir(p.join("mine")).unwrap();
    std::fs::write(p.join("mine/thesis.tex"), "precious\n").unwrap();
    for args in [
        &["report", "--out", "mine"][..],
        &["golden", "--kind", "analytic", "--dir", "mine"],
    ] {
        let o = spinsat(p, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains("did not write"), "{}", stderr(&o));
        assert_eq!(
            std::fs::read_to_string(p.join("mine/thesis.tex")).unwrap(),
            "precious\n"
        );
        assert_eq!(std::fs::read_dir(p.join("mine")).unwrap().count(), 1);
    }
}

#[test]
fn cli_a_pathological_fixture_ends_with_the_time_and_the_body_never_a_hang() {
    // A stop stiffness of 1e300 N/m: valid, but no step can integrate the tightening.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let text = spinsat_scenario::PAPER_FIXTURE_TOML.replacen(
        "stiffness_n_per_m = 1.0e8",
        "stiffness_n_per_m = 1.0e300",
        1,
    );
    std::fs::write(p.join("stiff.toml"), text).unwrap();
    let start = std::time::Instant::now();
    for model in ["coupled", "paper", "reference"] {
        let o = spinsat(
            p,
            &[
                "run",
                "--case",
                "expand-te0.01",
                "--model",
                model,
                "--csv",
                "x.csv",
                "--fixture",
                "stiff.toml",
                "--timeout",
                "20",
            ],
        );
        assert_eq!(o.status.code(), Some(2), "{model}: {}", stderr(&o));
        let err = stderr(&o);
        // The four IPS tighten at the same instant: which one the message names is the
        // integrator's (Dormand–Prince's error estimate picks ips1, Radau IIA's ips3).
        assert!(
            ["ips1", "ips2", "ips3", "ips4"]
                .iter()
                .any(|b| err.contains(b))
                || err.contains("stability"),
            "{model}: {err}"
        );
        assert!(!p.join("x.csv").exists());
    }
    // The budget ends a run the fixture lets crawl: a step budget far below the case's need.
    let o = spinsat(
        p,
        &[
            "run",
            "--case",
            "expand-te0.01",
            "--model",
            "coupled",
            "--csv",
            "x.csv",
            "--max-steps",
            "500",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("budget") && stderr(&o).contains("t = "),
        "{}",
        stderr(&o)
    );
    assert!(
        start.elapsed().as_secs() < 60,
        "the runs took {:?}",
        start.elapsed()
    );
}

/// The whole report, on one thread and with the reference's studies recomputed, is the
/// committed `reports/` byte for byte (the thorough tier's `report_in_the_repository_is_fresh`
/// makes it in-process on every thread: the two together hold the report independent of the
/// number of threads).
#[test]
#[ignore = "thorough tier: the whole report regenerated on one thread"]
fn cli_the_whole_report_on_one_thread_is_the_committed_one() {
    let dir = tempfile::tempdir().unwrap();
    let o = spinsat_env(
        dir.path(),
        &["report", "--no-cache", "--out", "r"],
        &[("RAYON_NUM_THREADS", "1")],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let committed = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/reports"));
    let (ours, theirs) = (
        crate::shared::files_under(&dir.path().join("r")),
        crate::shared::files_under(committed),
    );
    let differing: Vec<&String> = ours
        .iter()
        .filter(|p| {
            std::fs::read(dir.path().join("r").join(p)).ok()
                != std::fs::read(committed.join(p)).ok()
        })
        .collect();
    assert!(
        ours == theirs && differing.is_empty(),
        "reports/ differs from a one-thread run: files {ours:?} against {theirs:?}, differing {differing:?}"
    );
}
