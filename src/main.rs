//! `spinsat` — the command line of the spinsat verification harness. Glue only: parse the
//! arguments, call the crates, print or write.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};

mod show;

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
    /// Simulate one working condition with one model and write its trajectory CSV.
    Run(RunArgs),
    /// Write the validation report (markdown + SVG figures) of every case.
    Report(ReportArgs),
}

#[derive(Subcommand)]
enum ScenarioCommand {
    /// Print the validated scenario with its derived quantities: inertias, I_h, total
    /// mass, composite inertia stowed and deployed for U and E, and the spin-axis ratio.
    Show(FixtureArg),
}

#[derive(clap::Args)]
struct FixtureArg {
    /// Scenario fixture (TOML). Default: the embedded fixtures/paper.toml.
    #[arg(long, value_name = "F")]
    fixture: Option<PathBuf>,
}

#[derive(Clone, Copy, ValueEnum)]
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
    /// Working condition, e.g. unfold-te0.01 (see `spinsat scenario show`).
    #[arg(long, value_name = "NAME")]
    case: String,
    /// Which model to run.
    #[arg(long, value_enum)]
    model: ModelArg,
    /// Output trajectory CSV (SPEC §6 format). Written atomically: on failure no file is
    /// created and an existing one is left untouched.
    #[arg(long, value_name = "OUT")]
    csv: PathBuf,
    /// Relative tolerance of the adaptive Dormand–Prince integrator (analytic models;
    /// the absolute tolerance is a tenth of it).
    #[arg(long, value_name = "TOL", default_value_t = 1e-12)]
    rtol: f64,
    /// Integrate with fixed-step RK4 at this step (s) instead of the adaptive method.
    #[arg(long, value_name = "S")]
    rk4_step_s: Option<f64>,
    #[command(flatten)]
    fixture: FixtureArg,
}

#[derive(clap::Args)]
struct ReportArgs {
    #[command(flatten)]
    fixture: FixtureArg,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "reports")]
    out: PathBuf,
}

fn load(fixture: &FixtureArg) -> Result<spinsat_scenario::Scenario> {
    Ok(match &fixture.fixture {
        Some(path) => spinsat_scenario::Scenario::from_toml_file(path)?,
        None => spinsat_scenario::Scenario::paper(),
    })
}

fn run(args: RunArgs) -> Result<()> {
    let scenario = load(&args.fixture)?;
    let case = scenario.case(&args.case)?;
    let model = match args.model {
        ModelArg::Coupled => spinsat_newton_euler::Model::Coupled,
        ModelArg::Paper => spinsat_newton_euler::Model::Paper,
        ModelArg::FreeFlight => spinsat_newton_euler::Model::FreeFlight,
        ModelArg::Reference => anyhow::bail!(
            "model `reference` is not implemented yet (case `{}`); nothing was written to {}",
            case.name,
            args.csv.display()
        ),
    };
    let settings = match args.rk4_step_s {
        Some(h) => spinsat_newton_euler::Settings::rk4(h),
        None => spinsat_newton_euler::Settings::adaptive(args.rtol, args.rtol * 0.1),
    };
    let (traj, stats) =
        spinsat_newton_euler::simulate_with_stats(&scenario, case, model, &settings)
            .with_context(|| format!("{} model, case `{}`", model.as_str(), case.name))?;
    traj.write_csv(&args.csv)
        .with_context(|| format!("writing {}", args.csv.display()))?;
    eprintln!(
        "{} {}: {} rows to {} ({} steps, {} rejected, {} derivative evaluations, {} events, max ||q|-1| {:.1e})",
        case.name,
        model.as_str(),
        traj.samples.len(),
        args.csv.display(),
        stats.steps,
        stats.rejected,
        stats.evals,
        stats.events,
        stats.max_quaternion_drift
    );
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Scenario(ScenarioCommand::Show(f)) => {
            load(&f).map(|s| print!("{}", show::render(&s)))
        }
        Command::Run(args) => run(args),
        Command::Report(args) => load(&args.fixture).and_then(|_| {
            anyhow::bail!(
                "the validation report is not implemented yet (it will be written to {})",
                args.out.display()
            )
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
