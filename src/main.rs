//! `spinsat` — the command line of the spinsat verification harness. Glue only: parse the
//! arguments, call the crates, print or write.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};

mod compare_cmd;
mod flight_cmd;
mod golden_cmd;
mod montecarlo_cmd;
mod progress;
mod report_cmd;
mod studies_cmd;

/// Verification harness for the dynamics of a spinning satellite deploying inflatable
/// protective structures (Shang et al., Aerospace 10 (2023) 971): analytic Newton–Euler
/// models, an independent rapier reference, and the comparison between them.
///
/// Every command works with no file at hand: the default fixture (paper Table 1 plus the
/// project's defaults and the paper's four working conditions) is built in; `--fixture F`
/// reads another.
#[derive(Parser)]
#[command(name = "spinsat", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Inspect the scenario.
    #[command(subcommand)]
    Scenario(ScenarioCommand),
    /// Simulate one working condition with one model and write its trajectory CSV. A whole
    /// flight (`[[flight]]`: covers separating, the deployment, the free flight after it)
    /// runs with the coupled model, free flight or the reference (both models), and its CSV has
    /// the covers' columns `cover<c>_*` besides (docs/format.md).
    Run(RunArgs),
    /// Write the validation report: every case run with the coupled, paper, free-flight and
    /// rapier reference models (cases in parallel), then DIR/validation.md with SVG
    /// figures (the paper's Figs 6–13 and Table 2, the paper's claims against ours, the
    /// conservation audit, the reference's convergence, the off-nominal deployments, the
    /// whole flights with the stability of the spin, the energy sink verified). Deterministic: the same inputs
    /// give byte-identical files. The new report replaces DIR only once it is complete.
    Report(report_cmd::ReportArgs),
    /// Judge trajectory A (the model under test) against trajectory B (the reference, e.g.
    /// a reference golden): Table-2-style RMS tables of F_d, M_d and of the deviations
    /// from free flight, then the verdict table — per measure its value, its bar and pass
    /// or FAIL. Model U: the NRMSE of e_ω, F_d, M_d and max |Δα|. Model E: the NRMSE of
    /// e_ω, every stop pulse's onset, impulse and peak, and the NRMSE of F_d and M_d
    /// outside the pulses. The files are compared on the rows of the coarser one. Both
    /// must belong to the case (span, model columns, release instants); a file with only
    /// t, the satellite's state, F_d and M_d is judged on what it holds. Exit status: 0
    /// pass, 1 a measure over its bar, 2 an error (a file that is not a trajectory of the
    /// case, an unknown case, a bad bar…).
    Compare(CompareArgs),
    /// Write the golden trajectories (default: fixtures/golden of the repository this
    /// binary was built from): the analytic models at tight accuracy (every case ×
    /// coupled, paper, free flight) and the rapier reference at its default settings,
    /// thinned.
    Golden(GoldenArgs),
    /// Hold the analytic models, at their default settings, to their goldens (the
    /// refactor check), and judge the coupled model against the reference goldens (the
    /// verdict of `compare`). Exit status 0 all pass, 1 any differs or fails, 2 an error
    /// (missing goldens…).
    Check(CheckArgs),
    /// Sweep one or two fixture fields over a grid and record, per point, the metrics
    /// studies use: peak ‖F_d‖ and ‖M_d‖, both impulses, the deployment duration, the
    /// final spin rate, the residual nutation (satellite x axis against H at the end) and
    /// the audit's ΔH. Every point is validated like a fixture before any runs (a bad path,
    /// range or resulting fixture is an error naming it); the points run in parallel. Writes
    /// DIR/sweep.csv, DIR/sweep.md (the smallest peaks, against the nominal fixture) and
    /// figures: each metric against the field, or a heat map per metric for two fields.
    /// A point whose run fails is recorded with its error (exit status 0).
    Sweep(studies_cmd::SweepArgs),
    /// Monte Carlo dispersion of one case: N runs drawing the fixture's [[dispersion]]
    /// fields (normal with σ and an optional clip, or uniform; per IPS for `ips[*].…`),
    /// run i's draws depending only on (seed, i). Writes DIR/runs.parquet — one row per
    /// run: index, seed, the values applied, the metrics, status, error (a run that fails
    /// is recorded, never dropped) — and its statistics (stats.json, stats.md: P50, P95,
    /// P99, P99.73, max per metric with the confidence that the max bounds each, figures:
    /// histogram and empirical CDF). Sharded for array jobs (--shard I/K, or Slurm,
    /// Kubernetes Indexed Jobs, AWS Batch from their environment): each shard writes its
    /// own file, `montecarlo merge` joins them. `--run I` runs one run again alone with
    /// its trajectory.
    Montecarlo(montecarlo_cmd::MontecarloArgs),
    /// Print the per-run metrics of a trajectory CSV — the numbers sweeps and Monte Carlo
    /// record: peak ‖F_d‖ and ‖M_d‖, the impulses (B0, the paper's figure, and in N),
    /// the deployment duration, the final spin rate, the residual nutation and the
    /// audit's ΔH — as a table or JSON. The case is the one the file fits, or --case.
    Summary(studies_cmd::SummaryArgs),
}

#[derive(clap::Args)]
struct CompareArgs {
    /// Trajectory CSV of the model under test.
    a: PathBuf,
    /// Trajectory CSV of the reference.
    b: PathBuf,
    /// Set every NRMSE bar of the case's model to X (default: the model's bars — U 1e-6;
    /// E e_ω 1e-6 and the loads outside the pulses 1e-4).
    #[arg(long, value_name = "X")]
    tolerance: Option<f64>,
    /// Set one measure's bar, e.g. `--bar pulse-onset=2e-7` (repeatable). Measures:
    /// e-omega, fd, md, hinge-angle (U); e-omega, pulse-count, pulse-onset (s),
    /// pulse-impulse, pulse-peak, fd-outside-pulses, md-outside-pulses (E); and for a
    /// flight besides its model's: nutation (rad), spin-rate, cover-velocity, cover-rate.
    #[arg(long = "bar", value_name = "KEY=VALUE")]
    bars: Vec<String>,
    /// Case the files belong to (default: the one case of the fixture both files fit —
    /// span, model columns and release instants; refused, with the candidates, when none
    /// or several fit). Given, both files must fit it.
    #[arg(long, value_name = "NAME")]
    case: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value = "markdown")]
    format: compare_cmd::Format,
    #[command(flatten)]
    fixture: FixtureArg,
}

#[derive(clap::Args)]
struct GoldenArgs {
    /// Directory of the golden files (default: fixtures/golden of the repository this
    /// binary was built from). A directory that holds anything but goldens is refused.
    #[arg(long, value_name = "DIR")]
    dir: Option<PathBuf>,
    /// Which goldens to write.
    #[arg(long, value_enum, default_value = "all")]
    kind: GoldenKind,
    #[command(flatten)]
    fixture: FixtureArg,
}

#[derive(Clone, Copy, ValueEnum)]
enum GoldenKind {
    /// Analytic models (seconds).
    Analytic,
    /// The rapier reference (minutes).
    Reference,
    /// Both.
    All,
}

#[derive(clap::Args)]
struct CheckArgs {
    /// Directory of the golden files (default: fixtures/golden of the repository this
    /// binary was built from).
    #[arg(long, value_name = "DIR")]
    dir: Option<PathBuf>,
    /// Largest relative difference that passes (per column group, relative to the
    /// group's largest magnitude in the golden).
    #[arg(long, value_name = "X", default_value = "1e-9")]
    tolerance: f64,
    #[command(flatten)]
    fixture: FixtureArg,
}

#[derive(Subcommand)]
enum ScenarioCommand {
    /// Print the validated scenario with its derived quantities: inertias, I_h, total
    /// mass, composite inertia stowed and deployed for U and E, and the spin-axis ratio.
    Show(FixtureArg),
    /// Write the embedded fixture (fixtures/paper.toml, with its comments) as a template
    /// to edit, to stdout or to FILE; then use it with `--fixture FILE`.
    Dump(DumpArgs),
}

#[derive(clap::Args)]
struct DumpArgs {
    /// Write to this file instead of stdout (refused if it exists, unless --force).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Replace FILE if it exists.
    #[arg(long)]
    force: bool,
}

fn dump(args: DumpArgs) -> Result<()> {
    let text = spinsat_scenario::PAPER_FIXTURE_TOML;
    match args.out {
        None => print!("{text}"),
        Some(p) => {
            if p.exists() && !args.force {
                anyhow::bail!("{} exists: give --force to replace it", p.display());
            }
            spinsat_scenario::io::write_atomic(&p, text.as_bytes())
                .with_context(|| format!("writing {}", p.display()))?;
            eprintln!(
                "wrote {}: edit it, then run with --fixture {}",
                p.display(),
                p.display()
            );
        }
    }
    Ok(())
}

#[derive(clap::Args)]
struct FixtureArg {
    /// Scenario fixture (TOML). Default: the embedded fixtures/paper.toml.
    #[arg(long, value_name = "F")]
    fixture: Option<PathBuf>,
    /// Change a fixture field without editing the file, by the path validation messages
    /// use, e.g. `--set unfold.damping_per_s=6.5` or `--set
    /// case[unfold-te0.01].interval_s=0.05` (repeatable; validated like the file).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    /// Dormand–Prince 5(4), explicit, in inertial coordinates.
    Dopri5,
    /// Radau IIA of order 5, implicit, model E in the satellite's frame (the stiff tie).
    Radau5,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ModelArg {
    /// The exact Newton–Euler model (hinge or spring connections, constraint forces
    /// eliminated).
    Coupled,
    /// The equations as published (paper eqs. 9 and 12), kept to show what they cost.
    Paper,
    /// Every IPS locked for the whole run: the rigid composite, the deviation baseline.
    FreeFlight,
    /// The independent rapier reference.
    Reference,
}

#[derive(clap::Args)]
struct RunArgs {
    /// Working condition or flight, e.g. unfold-te0.01 or flight-unfold (see `spinsat
    /// scenario show`).
    #[arg(long, value_name = "NAME")]
    case: String,
    /// Which model to run.
    #[arg(long, value_enum)]
    model: ModelArg,
    /// Output trajectory CSV (the format of docs/format.md). Written atomically: on
    /// failure no file is created and an existing one is left untouched.
    #[arg(long, value_name = "OUT")]
    csv: PathBuf,
    /// Integrator of the analytic models. Default: radau5 for a model-E flight, dopri5
    /// for every other case (docs/performance.md, "Model E's integrator").
    #[arg(long, value_enum, value_name = "METHOD")]
    method: Option<MethodArg>,
    /// Relative tolerance of the adaptive integrator (analytic models; the absolute
    /// tolerance is a tenth of it). [default: 1e-12]
    #[arg(long, value_name = "TOL")]
    rtol: Option<f64>,
    /// Integrate with fixed-step RK4 at this step (s) instead of the adaptive method.
    #[arg(long, value_name = "S")]
    rk4_step_s: Option<f64>,
    /// Most integration steps before the run is ended with an error (analytic models:
    /// accepted plus rejected; reference: rapier steps of all runs).
    #[arg(long, value_name = "N", default_value_t = 100_000_000)]
    max_steps: u64,
    /// Wall-clock limit of the run, s: a fixture that makes the integration crawl ends
    /// with an error naming the time reached and the fastest body, never a hang.
    #[arg(long, value_name = "S", default_value_t = 600.0)]
    timeout: f64,
    /// Reference only: the finer rapier step (s) of the Richardson pair, model U (default
    /// 1e-5) or model E (default 1e-5); the pair's ratio and the other settings keep their
    /// defaults.
    #[arg(long, value_name = "S")]
    ref_dt: Option<f64>,
    /// Also print the run's metrics (as `spinsat summary` does) on stdout.
    #[arg(long)]
    summary: bool,
    /// Format of --summary.
    #[arg(long, value_enum, default_value = "table", requires = "summary")]
    format: studies_cmd::SummaryFormat,
    #[command(flatten)]
    fixture: FixtureArg,
}

fn load(fixture: &FixtureArg) -> Result<spinsat_scenario::Scenario> {
    let s = spinsat::setup::Source::read(fixture.fixture.as_deref(), &fixture.set)?.scenario()?;
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    Ok(s)
}

fn run(args: RunArgs) -> Result<()> {
    let scenario = load(&args.fixture)?;
    let case = scenario.case(&args.case)?;
    let model = match args.model {
        ModelArg::Coupled => spinsat_newton_euler::Model::Coupled,
        ModelArg::Paper => spinsat_newton_euler::Model::Paper,
        ModelArg::FreeFlight => spinsat_newton_euler::Model::FreeFlight,
        ModelArg::Reference => return run_reference(&scenario, case, &args),
    };
    if case.is_flight() {
        return flight_cmd::run(&scenario, case, model, &args.csv, settings_of(&args, case)?);
    }
    let settings = settings_of(&args, case)?;
    spinsat::preflight::check_disk(&scenario, case, &args.csv, 1.0)?;
    let writing = || format!("writing {}", args.csv.display());
    let mut csv = spinsat_scenario::CsvStream::create(&args.csv).with_context(writing)?;
    let mut acc = args
        .summary
        .then(|| spinsat_studies::Accumulator::new(&scenario, case));
    // The rows are formatted and written on a second thread while the integrator runs
    // (for model U, formatting the CSV is as much work as integrating it); the file
    // appears only when both are done and well.
    let (simulated, written) = std::thread::scope(|scope| {
        // Bounded: when the writer falls behind, the integrator waits, and memory stays
        // bounded whatever the horizon.
        let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<spinsat_scenario::Sample>>(16);
        let writer = scope.spawn(move || {
            for rows in rx {
                csv.push(&rows)?;
            }
            Ok::<_, spinsat_scenario::TrajectoryError>(csv)
        });
        // A send fails only once the writer has stopped on an error, reported below.
        let simulated = spinsat_newton_euler::simulate_to_sink(
            &scenario,
            case,
            model,
            &settings,
            &mut |rows| {
                if let Some(acc) = acc.as_mut() {
                    acc.push(rows);
                }
                let _ = tx.send(rows.to_vec());
            },
        );
        drop(tx);
        let written = writer.join().expect("the CSV writer does not panic");
        (simulated, written)
    });
    let (rows, stats) =
        simulated.with_context(|| format!("{} model, case `{}`", model.as_str(), case.name))?;
    written.and_then(|csv| csv.finish()).with_context(writing)?;
    eprintln!(
        "{} {}: {} rows to {} ({} steps, {} rejected, {} derivative evaluations, {} events, max ||q|-1| {:.1e})",
        case.name,
        model.as_str(),
        rows,
        args.csv.display(),
        stats.steps,
        stats.rejected,
        stats.evals,
        stats.events,
        stats.max_quaternion_drift
    );
    if let Some(acc) = acc {
        studies_cmd::print_summary(&acc.finish()?, args.format);
    }
    Ok(())
}

/// The analytic models' settings from `run`'s options.
fn settings_of(
    args: &RunArgs,
    case: &spinsat_scenario::Case,
) -> Result<spinsat_newton_euler::Settings> {
    let method = args.method.map(|m| match m {
        MethodArg::Dopri5 => spinsat::setup::Integrator::Dopri5,
        MethodArg::Radau5 => spinsat::setup::Integrator::Radau5,
    });
    spinsat::setup::analytic_settings(
        case,
        method,
        args.rtol,
        args.rk4_step_s,
        args.max_steps,
        args.timeout,
    )
}

fn run_reference(
    scenario: &spinsat_scenario::Scenario,
    case: &spinsat_scenario::Case,
    args: &RunArgs,
) -> Result<()> {
    spinsat::preflight::check_disk(scenario, case, &args.csv, 1.0)?;
    // The reference holds its runs (a Richardson pair and the result) in memory.
    spinsat::preflight::check_memory(scenario, std::slice::from_ref(case), 3.0)?;
    let settings =
        spinsat::setup::reference_settings(case, args.max_steps, args.timeout, args.ref_dt)?;
    if case.is_flight() {
        return flight_cmd::run_reference(scenario, case, &args.csv, &settings);
    }
    let bar = progress::bar(&case.name);
    let start = std::time::Instant::now();
    let traj = spinsat_rapier::simulate_with_progress(scenario, case, &settings, &|f| {
        progress::set(&bar, f)
    })
    .with_context(|| format!("reference model, case `{}`", case.name))?;
    bar.finish_and_clear();
    traj.write_csv(&args.csv)
        .with_context(|| format!("writing {}", args.csv.display()))?;
    if args.summary {
        let m = spinsat_studies::metrics::of_samples(scenario, case, &traj.samples)?;
        studies_cmd::print_summary(&m, args.format);
    }
    eprintln!(
        "{} reference: {} rows to {} in {:.1} s",
        case.name,
        traj.samples.len(),
        args.csv.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn golden(args: GoldenArgs) -> Result<()> {
    let s = load(&args.fixture)?;
    spinsat::preflight::check_memory(&s, &s.cases, 3.0)?;
    golden_cmd::prepare_dir(&golden_dir(&args.dir))?;
    if matches!(args.kind, GoldenKind::Analytic | GoldenKind::All) {
        golden_cmd::write_analytic(&s, &golden_dir(&args.dir))?;
    }
    if matches!(args.kind, GoldenKind::Reference | GoldenKind::All) {
        let settings = spinsat_rapier::ReferenceSettings::default();
        for case in &s.cases {
            let bar = progress::bar(&case.name);
            let traj = spinsat_rapier::simulate_with_progress(&s, case, &settings, &|f| {
                progress::set(&bar, f)
            })
            .with_context(|| format!("reference model, case `{}`", case.name))?;
            bar.finish_and_clear();
            golden_cmd::write_reference(&s, case, &traj, &golden_dir(&args.dir))?;
        }
    }
    Ok(())
}

fn check(args: CheckArgs) -> Result<bool> {
    let s = load(&args.fixture)?;
    let dir = golden_dir(&args.dir);
    golden_cmd::require_dir(&dir)?;
    let mut ok = true;
    for (what, d) in golden_cmd::check_analytic(&s, &dir)? {
        let pass = d.max_rel <= args.tolerance;
        ok &= pass;
        println!("{} {what}: {d}", if pass { "pass" } else { "FAIL" });
    }
    for (what, v) in golden_cmd::check_reference(&s, &dir)? {
        ok &= v.passed();
        let worst: Vec<String> = v
            .lines
            .iter()
            .filter(|l| l.bar.is_some())
            .map(|l| {
                format!(
                    "{} {}",
                    l.measure.key(),
                    l.value.map_or("—".into(), |x| format!("{x:.2e}"))
                )
            })
            .collect();
        println!(
            "{} {what}: {}",
            if v.passed() { "pass" } else { "FAIL" },
            worst.join(", ")
        );
    }
    Ok(ok)
}

/// Where the goldens live unless `--dir` says otherwise: the repository this binary was
/// built from.
fn golden_dir(dir: &Option<PathBuf>) -> PathBuf {
    dir.clone()
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/golden"))
}

/// Exit status of every command: 0 done (or pass), 1 a verdict over its bar, 2 an error.
const EXIT_OVER_BAR: u8 = 1;
const EXIT_ERROR: u8 = 2;

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Ctrl-C, SIGTERM, SIGHUP: remove the temporaries (waiting for an output being put in
    // place), so every output is the previous one or the complete new one.
    let _ = ctrlc::set_handler(|| {
        spinsat_scenario::io::remove_temporaries();
        eprintln!("interrupted: nothing was written; earlier outputs are intact");
        std::process::exit(i32::from(EXIT_ERROR));
    });
    let result: Result<bool> = match cli.command {
        Command::Compare(args) => load(&args.fixture).and_then(|s| {
            let req = compare_cmd::Request {
                a: &args.a,
                b: &args.b,
                case: args.case.as_deref(),
                tolerance: args.tolerance,
                bars: &args.bars,
                format: args.format,
            };
            let v = compare_cmd::run(&s, &req)?;
            if !v.passed() {
                eprintln!("{}", spinsat::judge::failure_line(&v));
            }
            Ok(v.passed())
        }),
        Command::Golden(args) => golden(args).map(|()| true),
        Command::Check(args) => check(args).inspect(|ok| {
            if !ok {
                eprintln!("some models differ from their goldens or fail their verdict");
            }
        }),
        Command::Scenario(ScenarioCommand::Dump(a)) => dump(a).map(|()| true),
        Command::Summary(args) => studies_cmd::summary_cmd(args).map(|()| true),
        Command::Scenario(ScenarioCommand::Show(f)) => load(&f)
            .map(|s| print!("{}", spinsat::show::render(&s)))
            .map(|()| true),
        Command::Run(args) => run(args).map(|()| true),
        Command::Report(args) => report_cmd::report(args).map(|()| true),
        Command::Sweep(args) => studies_cmd::sweep_cmd(args).map(|()| true),
        Command::Montecarlo(args) => montecarlo_cmd::montecarlo_cmd(args).map(|()| true),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(EXIT_OVER_BAR),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(EXIT_ERROR)
        }
    }
}
