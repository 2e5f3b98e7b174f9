//! `spinsat report`: every model on every case, the reference's convergence study and the
//! flights run side by side with progress bars, the report rendered and written atomically
//! (with the study sections on request).

use std::path::PathBuf;

use anyhow::Result;

use crate::{FixtureArg, load, progress, studies_cmd};

#[derive(clap::Args)]
pub(crate) struct ReportArgs {
    #[command(flatten)]
    fixture: FixtureArg,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "reports")]
    out: PathBuf,
    /// Add section 10: the release interval of the first U and E case swept (U 0–0.5 s,
    /// E 0–0.2 s, 51 points) against the paper's two choices (a few seconds).
    #[arg(long)]
    sweep: bool,
    /// Add section 11: N Monte Carlo runs of the first U and E case with the fixture's
    /// dispersions (U about 4 ms, E about 30 ms per run).
    #[arg(long, value_name = "N")]
    montecarlo: Option<u64>,
    /// Recompute the reference runs (every case's, and the reference's own studies of
    /// sections 4 and 5) instead of reading them from the cache. The cache is
    /// `$SPINSAT_CACHE_DIR`, else `$XDG_CACHE_HOME/spinsat`, else `~/.cache/spinsat`; an
    /// entry is keyed by the fixture as parsed, the case, the reference's settings and the
    /// binary itself, so any change to the code is a miss. The report is the same either
    /// way, byte for byte.
    #[arg(long)]
    no_cache: bool,
}

pub(crate) fn report(args: ReportArgs) -> Result<()> {
    // A folder the report may not replace is refused before any run (and again when the
    // report is put in place, in case it changed meanwhile).
    spinsat::pipeline::check_output_dir(
        &args.out,
        spinsat::pipeline::REPORT_MARKER,
        "a report",
        "--out",
    )?;
    let s = load(&args.fixture)?;
    let label = match &args.fixture.fixture {
        Some(p) => p.display().to_string(),
        None => "embedded fixtures/paper.toml".to_string(),
    };
    // Every case's coupled, paper, free-flight and reference runs (and the pair behind
    // the reference) are held at once.
    spinsat::preflight::check_memory(&s, &s.cases, 6.0)?;
    let start = std::time::Instant::now();
    let multi = indicatif::MultiProgress::new();
    let bars: Vec<_> = s
        .cases
        .iter()
        .map(|c| multi.add(progress::bar(&c.name)))
        .collect();
    let conv_bar = multi.add(progress::bar("convergence"));
    let flight_bar = multi.add(progress::bar("flights"));
    let dir = (!args.no_cache).then(spinsat::cache::default_dir).flatten();
    let ((results, convergence), flight) = rayon::join(
        || {
            rayon::join(
                || {
                    spinsat::pipeline::run_all(&s, dir.as_deref(), &|i, f| {
                        progress::set(&bars[i], f)
                    })
                },
                || {
                    let t = spinsat::cache::reference_studies(&s, dir.as_deref());
                    conv_bar.finish_and_clear();
                    t
                },
            )
        },
        || {
            let f = spinsat::flight::flight_study(&s);
            flight_bar.finish_and_clear();
            f
        },
    );
    let (results, (convergence, cached), flight) = (results?, convergence?, flight?);
    let (results, case_outcomes): (Vec<_>, Vec<_>) = results.into_iter().unzip();
    for b in &bars {
        b.finish_and_clear();
    }
    let mut files =
        spinsat::pipeline::report_files(&s, &results, &convergence, Some(&flight), &label)?;
    if args.sweep || args.montecarlo.is_some() {
        let (md, figures) =
            studies_cmd::report_sections(&args.fixture, args.sweep, args.montecarlo)?;
        files[0]
            .bytes
            .extend_from_slice(format!("\n{md}").as_bytes());
        files.extend(figures);
    }
    spinsat::pipeline::write_report(&args.out, &files)?;
    match cached {
        spinsat::cache::Outcome::Hit(p) => eprintln!(
            "sections 4–5 (the reference's own studies) from the cache: {} (--no-cache recomputes them)",
            p.display()
        ),
        spinsat::cache::Outcome::Stored(p) => {
            eprintln!("sections 4–5 computed and cached in {}", p.display())
        }
        spinsat::cache::Outcome::Computed(Some(why)) => {
            eprintln!("sections 4–5 computed; not cached: {why}")
        }
        spinsat::cache::Outcome::Computed(None) => {}
    }
    let hits = case_outcomes
        .iter()
        .filter(|o| matches!(o, spinsat::cache::Outcome::Hit(_)))
        .count();
    let stored = case_outcomes
        .iter()
        .filter(|o| matches!(o, spinsat::cache::Outcome::Stored(_)))
        .count();
    let n = case_outcomes.len();
    if hits > 0 {
        eprintln!(
            "the reference runs of {hits} of {n} cases from the cache (--no-cache recomputes them)"
        );
    }
    if stored > 0 {
        eprintln!("the reference runs of {stored} of {n} cases computed and cached");
    }
    for o in &case_outcomes {
        if let spinsat::cache::Outcome::Computed(Some(why)) = o {
            eprintln!("a case's reference run computed; not cached: {why}");
        }
    }
    let bytes: usize = files.iter().map(|f| f.bytes.len()).sum();
    eprintln!(
        "wrote {} ({} files, {:.2} MB) in {:.1} s",
        args.out.join("validation.md").display(),
        files.len(),
        bytes as f64 / 1e6,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
