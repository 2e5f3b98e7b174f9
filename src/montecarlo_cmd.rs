//! `spinsat montecarlo` (a study, a shard of one, or one run again alone) and `spinsat
//! montecarlo merge`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use spinsat_studies::montecarlo::Study;
use spinsat_studies::shard::Shard;
use spinsat_studies::{Engine, merge, out};

use crate::studies_cmd::{StudyModel, engine, fixture};
use crate::{FixtureArg, progress};

/// `spinsat montecarlo`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct MontecarloArgs {
    #[command(subcommand)]
    pub command: Option<MontecarloCommand>,
    #[command(flatten)]
    pub run: RunArgs,
}

/// The subcommands of `spinsat montecarlo`.
#[derive(clap::Subcommand)]
pub enum MontecarloCommand {
    /// Join the shard files (shard-*.parquet) of one or more folders into the study's
    /// table and statistics — byte for byte what one unsharded run writes. Missing or
    /// duplicated runs, or shards of different studies, are refused by name.
    Merge(MergeArgs),
}

/// `spinsat montecarlo merge`.
#[derive(clap::Args)]
pub struct MergeArgs {
    /// Folders holding shard files (the --out of the array job's tasks).
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Where the merged runs.parquet, stats.json, stats.md and figures go (default: the
    /// first DIR).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also write runs.csv.
    #[arg(long)]
    pub csv: bool,
}

/// The arguments of a study run.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Working condition, e.g. unfold-te0.01.
    #[arg(long, value_name = "NAME", required = true)]
    pub case: Option<String>,
    /// Number of runs of the whole study (all shards together).
    #[arg(long, value_name = "N", required_unless_present = "run")]
    pub runs: Option<u64>,
    /// Seed of the study. Run i's draws depend only on (seed, i): ChaCha8 seeded with S,
    /// stream i.
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
    /// Run shard I of K (runs ⌊I·N/K⌋ to ⌊(I+1)·N/K⌋ − 1) and write
    /// DIR/shard-IIIII-of-KKKKK.parquet. Without it, the shard comes from the array job's
    /// environment: SLURM_ARRAY_TASK_ID (− SLURM_ARRAY_TASK_MIN) of
    /// SLURM_ARRAY_TASK_COUNT; Kubernetes Indexed Jobs' JOB_COMPLETION_INDEX with
    /// --shards K; AWS_BATCH_JOB_ARRAY_INDEX of AWS_BATCH_JOB_ARRAY_SIZE (or --shards).
    /// Outside an array job: the whole study, written as DIR/runs.parquet with its
    /// statistics.
    #[arg(long, value_name = "I/K")]
    pub shard: Option<String>,
    /// Number of shards, where the environment gives only the index (Kubernetes).
    #[arg(long, value_name = "K")]
    pub shards: Option<u64>,
    /// Run only run I again, alone, and write its trajectory to DIR/run-I.csv (and what
    /// it applied and measured to DIR/run-I.json).
    #[arg(long, value_name = "I", conflicts_with_all = ["shard", "shards"])]
    pub run: Option<u64>,
    /// Output folder (shared by every shard; a folder holding anything but Monte Carlo
    /// output is refused).
    #[arg(long, value_name = "DIR", required = true)]
    pub out: Option<PathBuf>,
    /// Which model runs.
    #[arg(long, value_enum, default_value = "coupled")]
    pub model: StudyModel,
    /// Relative tolerance of the analytic models (default: 1e-10 for model U, 1e-7 for
    /// model E).
    #[arg(long, value_name = "TOL")]
    pub rtol: Option<f64>,
    /// Wall-clock limit of each run, s (a run over it is recorded as failed).
    #[arg(long, value_name = "S", default_value_t = 600.0)]
    pub timeout: f64,
    /// Bound on the study's estimated wall time, h: one run of the nominal fixture is
    /// timed first, and a study (or shard) whose runs would take longer than this on this
    /// machine's threads is refused before anything is written. Raise it to confirm a
    /// long study.
    #[arg(long, value_name = "H", default_value_t = spinsat_studies::size::DEFAULT_MAX_HOURS)]
    pub max_hours: f64,
    /// Also write the table as runs.csv (the whole study and merge only).
    #[arg(long)]
    pub csv: bool,
    #[command(flatten)]
    pub fixture: FixtureArg,
}

fn prepare(dir: &Path) -> Result<()> {
    spinsat::pipeline::check_output_dir(
        dir,
        out::MONTECARLO_MARKER,
        "Monte Carlo output",
        "--out",
    )?;
    out::ensure_folder(
        dir,
        out::MONTECARLO_MARKER,
        "This folder holds spinsat Monte Carlo output: shard files, runs.parquet and its statistics.\n",
    )
    .with_context(|| format!("creating {}", dir.display()))
}

fn print_table(dir: &Path) -> Result<()> {
    let md = std::fs::read_to_string(dir.join("stats.md"))?;
    for l in md.lines().filter(|l| l.starts_with('|')) {
        println!("{l}");
    }
    Ok(())
}

/// `spinsat montecarlo …`.
pub fn montecarlo_cmd(args: MontecarloArgs) -> Result<()> {
    if let Some(MontecarloCommand::Merge(m)) = args.command {
        return merge_cmd(m);
    }
    let a = args.run;
    let (case, dir) = (
        a.case.clone().expect("clap requires --case"),
        a.out.clone().expect("clap requires --out"),
    );
    let f = fixture(&a.fixture)?;
    let engine = engine(a.model, a.rtol, a.timeout)?;
    if let Some(i) = a.run {
        let study = Study::new(&f, &case, engine, a.seed, i + 1)?;
        prepare(&dir)?;
        return one_run(&study, i, &dir);
    }
    let runs = a.runs.expect("clap requires --runs");
    let study = Study::new(&f, &case, engine, a.seed, runs)?;
    let (shard, source) = Shard::resolve(a.shard.as_deref(), a.shards, &|k| std::env::var(k).ok())?;
    let (lo, hi) = shard.range(runs);
    spinsat::setup::check_wall(
        &f,
        &case,
        &study.engine,
        hi - lo,
        a.max_hours,
        &format!("--runs {runs}"),
    )?;
    prepare(&dir)?;
    let bar = progress::bar(&format!("runs {lo}–{hi}"));
    let total = (hi - lo).max(1) as f64;
    let start = std::time::Instant::now();
    let sharded = shard != Shard::ALL;
    let table = if sharded {
        dir.join(shard.file_name())
    } else {
        dir.join(merge::TABLE)
    };
    let counts = study.write_table(&table, sharded.then_some(shard), &|d| {
        progress::set(&bar, d as f64 / total)
    })?;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    eprintln!(
        "{case}: runs {lo}–{} of {runs} ({source}) in {wall:.1} s: {} ok, {} invalid, {} failed; wrote {}",
        hi.saturating_sub(1),
        counts[0],
        counts[1],
        counts[2],
        table.display()
    );
    if !sharded {
        merge::finish(&dir, a.csv)?;
        print_table(&dir)?;
        eprintln!("statistics in {}", dir.join("stats.md").display());
    }
    Ok(())
}

fn merge_cmd(m: MergeArgs) -> Result<()> {
    let dir = m.out.clone().unwrap_or_else(|| m.dirs[0].clone());
    prepare(&dir)?;
    let study = merge::merge(&m.dirs, &dir.join(merge::TABLE))?;
    merge::finish(&dir, m.csv)?;
    print_table(&dir)?;
    eprintln!(
        "merged {} runs of {} into {}",
        study.runs,
        study.case,
        dir.join(merge::TABLE).display()
    );
    Ok(())
}

/// Run `i` again alone: its trajectory to DIR/run-I.csv, its values and metrics to
/// DIR/run-I.json and stdout.
fn one_run(study: &Study, i: u64, dir: &Path) -> Result<()> {
    let (values, scenario) = match study.scenario_of(i) {
        Ok(x) => x,
        Err(row) => anyhow::bail!(
            "run {i} draws a fixture that does not validate: {}",
            row.error.unwrap_or_default()
        ),
    };
    let case = scenario.case(&study.case)?;
    let csv = dir.join(format!("run-{i}.csv"));
    let metrics = match &study.engine {
        Engine::Analytic { .. } => {
            let (model, settings) = crate::studies_cmd::analytic(&study.engine, case.model);
            let mut stream = spinsat_scenario::CsvStream::create(&csv)?;
            let mut acc = spinsat_studies::Accumulator::new(&scenario, case);
            let mut written = Ok(());
            spinsat_newton_euler::simulate_to_sink(
                &scenario,
                case,
                model,
                &settings,
                &mut |rows| {
                    acc.push(rows);
                    if written.is_ok() {
                        written = stream.push(rows);
                    }
                },
            )
            .with_context(|| format!("run {i}"))?;
            written?;
            stream.finish()?;
            acc.finish()?
        }
        Engine::Reference(r) => {
            let traj = spinsat_rapier::simulate(&scenario, case, r)?;
            traj.write_csv(&csv)?;
            spinsat_studies::metrics::of_samples(&scenario, case, &traj.samples)?
        }
    };
    let applied: serde_json::Map<String, serde_json::Value> = study
        .plan
        .columns
        .iter()
        .zip(&values)
        .map(|(c, v)| (c.name.clone(), serde_json::json!(v)))
        .collect();
    let json = serde_json::json!({ "run": i, "seed": study.seed, "case": study.case, "applied": applied, "metrics": metrics });
    spinsat_scenario::io::write_atomic(
        &dir.join(format!("run-{i}.json")),
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )?;
    for (c, v) in study.plan.columns.iter().zip(&values) {
        println!("{} = {v}", c.name);
    }
    print!("{}", crate::studies_cmd::summary_table(&metrics));
    eprintln!("wrote {} and run-{i}.json", csv.display());
    Ok(())
}
