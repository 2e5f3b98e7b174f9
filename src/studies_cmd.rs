//! `spinsat sweep` and the pieces the study commands share: the fixture as a study uses
//! it, the model choice, the output folders.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use spinsat_report::ReportFile;
use spinsat_studies::{Axis, Engine, Fixture, SweepSpec, out, sweep};

use crate::{FixtureArg, progress};

/// The model a study runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum StudyModel {
    /// The exact Newton–Euler model (the default).
    Coupled,
    /// The equations as published (paper eqs. 9 and 12).
    Paper,
    /// The rapier reference (seconds per run: for short sweeps).
    Reference,
}

/// The engine of `model`, with the analytic models at `rtol` (default: the accuracy-target
/// tolerance of the case's model, docs/performance.md) and `timeout` seconds per run.
pub fn engine(model: StudyModel, rtol: Option<f64>, timeout: f64) -> Result<Engine> {
    let model = match model {
        StudyModel::Coupled => Some(spinsat_newton_euler::Model::Coupled),
        StudyModel::Paper => Some(spinsat_newton_euler::Model::Paper),
        StudyModel::Reference => None,
    };
    spinsat::setup::study_engine(model, rtol, timeout)
}

/// The fixture of `arg` with its `--set` changes written in.
pub fn fixture(arg: &FixtureArg) -> Result<Fixture> {
    let f = spinsat::setup::Source::read(arg.fixture.as_deref(), &arg.set)?.study_fixture()?;
    for w in &f.scenario(&[])?.warnings {
        eprintln!("warning: {w}");
    }
    Ok(f)
}

#[derive(clap::Args)]
pub struct SweepArgs {
    /// Working condition run at every point, e.g. unfold-te0.01.
    #[arg(long, value_name = "NAME")]
    pub case: String,
    /// An axis: the field path (as validation messages name it), then FROM:TO:N — N
    /// evenly spaced values, both ends included. Once for a 1-D sweep, twice for a 2-D
    /// grid (first axis outermost). E.g. `--param case[unfold-te0.01].interval_s=0:0.5:51`,
    /// `--param unfold.damping_per_s=5:20:16`, `--param expand.stop.damping_n_s_per_m=…`,
    /// `--param case[expand-te0.01].ips[0].release_delay_s=…` (where the case has
    /// `[[case.ips]]` entries).
    #[arg(long = "param", value_name = "PATH=FROM:TO:N", required = true)]
    pub params: Vec<String>,
    /// Which model runs the points.
    #[arg(long, value_enum, default_value = "coupled")]
    pub model: StudyModel,
    /// Output folder: sweep.csv (one row per point: the axes, the metrics, status, error;
    /// the nominal fixture last), sweep.md and figures/ (each metric against the axis,
    /// or a heat map per metric for two axes). Replaced whole when complete; a folder
    /// holding anything but a previous sweep is refused.
    #[arg(long, value_name = "DIR", default_value = "sweep")]
    pub out: PathBuf,
    /// Relative tolerance of the analytic models (default: 1e-10 for model U, 1e-7 for
    /// model E, the loosest that keep the accuracy targets).
    #[arg(long, value_name = "TOL")]
    pub rtol: Option<f64>,
    /// Wall-clock limit of each run, s: a point that makes the integration crawl is
    /// recorded as failed, naming the time reached.
    #[arg(long, value_name = "S", default_value_t = 600.0)]
    pub timeout: f64,
    /// Bound on the sweep's estimated wall time, h: one run of the nominal fixture is
    /// timed first, and a sweep whose points would take longer than this on this machine's
    /// threads is refused before anything is written. Raise it to confirm a long sweep.
    #[arg(long, value_name = "H", default_value_t = spinsat_studies::size::DEFAULT_MAX_HOURS)]
    pub max_hours: f64,
    #[command(flatten)]
    pub fixture: FixtureArg,
}

/// The file name piece of a case or path.
pub fn slug(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                c
            } else {
                '-'
            }
        })
        .collect()
}

/// Run `spec`, with a progress bar.
pub fn run_sweep(spec: &SweepSpec, label: &str) -> Result<spinsat_studies::Sweep> {
    let bar = progress::bar(label);
    let result = sweep::run(spec, &|done, total| {
        progress::set(&bar, done as f64 / total as f64)
    });
    bar.finish_and_clear();
    Ok(result?)
}

/// `spinsat sweep`: validate every point, run them in parallel, write the folder.
pub fn sweep_cmd(args: SweepArgs) -> Result<()> {
    let fixture = fixture(&args.fixture)?;
    let axes = args
        .params
        .iter()
        .map(|p| Axis::parse(p))
        .collect::<Result<Vec<_>, _>>()?;
    let nominal = axes
        .iter()
        .map(|a| fixture.number(&a.path))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| anyhow::anyhow!("--param {e}"))?;
    spinsat::pipeline::check_output_dir(&args.out, out::SWEEP_MARKER, "a sweep", "--out")?;
    let spec = SweepSpec {
        fixture,
        case: args.case.clone(),
        axes,
        engine: engine(args.model, args.rtol, args.timeout)?,
        extra: vec![("nominal".into(), nominal)],
    };
    let points: usize = spec.axes.iter().map(|a| a.n).product::<usize>() + spec.extra.len();
    let what = args
        .params
        .iter()
        .map(|p| format!("--param {p}"))
        .collect::<Vec<_>>()
        .join(" ");
    spinsat::setup::check_wall(
        &spec.fixture,
        &spec.case,
        &spec.engine,
        points as u64,
        args.max_hours,
        &format!("{what} ({points} points)"),
    )?;
    let start = std::time::Instant::now();
    let result = run_sweep(&spec, "sweep")?;
    for w in result.warnings.iter().take(3) {
        eprintln!("warning: {w}");
    }
    let title = format!("{}, {}", result.case, result.model);
    let view = result.view(&title, &format!("sweep-{}", slug(&result.case)));
    let figures = spinsat_report::sweep_section::sweep_figures(&view)?;
    let body = spinsat_report::sweep_section::sweep_markdown(&view, &figures);
    let md = format!(
        "# Sweep of `{}`\n\nFixture: {}. Table: sweep.csv (the nominal fixture is its last row).\n\n{body}",
        result.case, spec.fixture.label
    );
    let mut files = vec![
        ReportFile {
            path: "sweep.csv".into(),
            bytes: result.to_csv(),
        },
        ReportFile {
            path: "sweep.md".into(),
            bytes: md.clone().into_bytes(),
        },
        ReportFile {
            path: out::SWEEP_MARKER.into(),
            bytes: b"This folder is a spinsat sweep: `spinsat sweep --out` replaces it whole.\n"
                .to_vec(),
        },
    ];
    files.extend(figures);
    out::replace_folder(&args.out, &files)
        .with_context(|| format!("writing {}", args.out.display()))?;
    for line in md.lines().filter(|l| l.starts_with("* ")) {
        println!("{line}");
    }
    let failed = result.points.iter().filter(|p| p.outcome.is_err()).count();
    eprintln!(
        "wrote {} ({} points, {failed} failed) in {:.1} s",
        Path::new(&args.out).join("sweep.md").display(),
        result.points.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The model and settings of an analytic engine for a case of `kind`.
pub fn analytic(
    e: &Engine,
    kind: spinsat_scenario::ModelKind,
) -> (spinsat_newton_euler::Model, spinsat_newton_euler::Settings) {
    match e {
        Engine::Analytic {
            model,
            settings,
            budget,
        } => {
            let mut s = settings.unwrap_or_else(|| spinsat_studies::target_settings(kind));
            if let Some(b) = budget {
                s.budget = *b;
            }
            (*model, s)
        }
        Engine::Reference(_) => unreachable!("only called for analytic engines"),
    }
}

/// The per-run metrics as a table: metric, value, unit.
pub fn summary_table(m: &spinsat_studies::RunMetrics) -> String {
    let mut out = String::new();
    for (d, v) in spinsat_studies::METRICS.iter().zip(m.values()) {
        let v = v.map_or("—".to_string(), |x| format!("{x:.6e}"));
        out += &format!("{:<32} {:>14} {}\n", d.key, v, d.unit);
    }
    out
}

/// The per-run metrics as JSON (keys as the table columns; a duration that never settles
/// is null).
pub fn summary_json(m: &spinsat_studies::RunMetrics) -> String {
    let map: serde_json::Map<String, serde_json::Value> = spinsat_studies::METRICS
        .iter()
        .zip(m.values())
        .map(|(d, v)| (d.key.to_string(), serde_json::json!(v)))
        .collect();
    serde_json::to_string_pretty(&serde_json::Value::Object(map)).expect("numbers serialize")
}

/// How `spinsat summary` prints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SummaryFormat {
    /// One line per metric: key, value, unit.
    Table,
    /// A JSON object keyed by the metric (a duration that never settles is null).
    Json,
}

/// `spinsat summary`.
#[derive(clap::Args)]
pub struct SummaryArgs {
    /// Trajectory CSV (docs/format.md) of a run of a case of the fixture.
    pub csv: PathBuf,
    /// Case the file belongs to (default: the one case it fits).
    #[arg(long, value_name = "NAME")]
    pub case: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: SummaryFormat,
    #[command(flatten)]
    pub fixture: FixtureArg,
}

/// Print `m` in `format`.
pub fn print_summary(m: &spinsat_studies::RunMetrics, format: SummaryFormat) {
    match format {
        SummaryFormat::Table => print!("{}", summary_table(m)),
        SummaryFormat::Json => println!("{}", summary_json(m)),
    }
}

/// `spinsat summary CSV`: the per-run metrics of a trajectory file.
pub fn summary_cmd(args: SummaryArgs) -> Result<()> {
    let scenario = crate::load(&args.fixture)?;
    let traj = spinsat_scenario::Trajectory::read_csv(&args.csv)
        .with_context(|| format!("reading {}", args.csv.display()))?;
    let name = args.csv.display().to_string();
    let case = match &args.case {
        Some(c) => scenario.case(c)?,
        None => {
            spinsat_compare::infer_case(&scenario, &[spinsat_compare::Subject::new(&name, &traj)])?
        }
    };
    let m = spinsat_studies::metrics::of_samples(&scenario, case, &traj.samples)
        .with_context(|| format!("{name}, case `{}`", case.name))?;
    print_summary(&m, args.format);
    Ok(())
}

/// The report's study sections (`report --sweep`, `--montecarlo N`): the release interval
/// of the first U and E case swept (U 0–0.5 s, E 0–0.2 s, 51 points) against the fixture's
/// other cases of the same model (the paper's choices), and N Monte Carlo runs of each
/// with the fixture's dispersions. Returns the markdown to append and the figures.
pub fn report_sections(
    arg: &FixtureArg,
    sweep: bool,
    montecarlo: Option<u64>,
) -> Result<(String, Vec<ReportFile>)> {
    let f = fixture(arg)?;
    let s = f.scenario(&[])?;
    let firsts: Vec<&spinsat_scenario::Case> = [
        spinsat_scenario::ModelKind::Unfold,
        spinsat_scenario::ModelKind::Expand,
    ]
    .iter()
    .filter_map(|m| s.cases.iter().find(|c| c.model == *m))
    .collect();
    let (mut md, mut files) = (String::new(), Vec::new());
    if sweep {
        md += "## 10. Design study: the release interval\n\nThe interval between releases swept over its range with every other parameter nominal (coupled model at the accuracy-target tolerances), set against the fixture's cases of the same model — the paper's two choices.\n\n";
        for c in &firsts {
            let to = match c.model {
                spinsat_scenario::ModelKind::Unfold => 0.5,
                spinsat_scenario::ModelKind::Expand => 0.2,
            };
            let path = format!("case[{}].interval_s", c.name);
            let extra = s
                .cases
                .iter()
                .filter(|d| d.model == c.model)
                .map(|d| (format!("paper te = {} s", d.interval_s), vec![d.interval_s]))
                .collect();
            let spec = SweepSpec {
                fixture: f.clone(),
                case: c.name.clone(),
                axes: vec![Axis::parse(&format!("{path}=0:{to}:51"))?],
                engine: Engine::analytic(spinsat_newton_euler::Model::Coupled),
                extra,
            };
            let result = run_sweep(&spec, &format!("sweep {}", c.name))?;
            let view = result.view(
                &format!("{}, coupled", c.name),
                &format!("sweep-{}", slug(&c.name)),
            );
            let figs = spinsat_report::sweep_section::sweep_figures(&view)?;
            md += &spinsat_report::sweep_section::sweep_markdown(&view, &figs);
            files.extend(figs);
        }
    }
    if let Some(n) = montecarlo {
        md += &format!(
            "## 11. Monte Carlo dispersion\n\n{n} runs of the first U and E case with the fixture's `[[dispersion]]` set (coupled model at the accuracy-target tolerances, seed 1). The table and the figures are those `spinsat montecarlo` writes.\n\n"
        );
        for c in &firsts {
            let study = spinsat_studies::montecarlo::Study::new(
                &f,
                &c.name,
                Engine::analytic(spinsat_newton_euler::Model::Coupled),
                1,
                n,
            )?;
            let tmp = tempfile::tempdir()?;
            let bar = progress::bar(&format!("mc {}", c.name));
            study.write_table(
                &tmp.path().join(spinsat_studies::merge::TABLE),
                None,
                &|d| progress::set(&bar, d as f64 / n.max(1) as f64),
            )?;
            bar.finish_and_clear();
            let stats =
                spinsat_studies::stats::of_table(&tmp.path().join(spinsat_studies::merge::TABLE))?;
            let view = spinsat_studies::merge::view(&stats, &format!("mc-{}", slug(&c.name)), None);
            let figs = spinsat_report::montecarlo_section::mc_figures(&view)?;
            md += &spinsat_report::montecarlo_section::mc_markdown(&view, &figs);
            files.extend(figs);
        }
    }
    Ok((md, files))
}
