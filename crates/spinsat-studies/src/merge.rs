//! Shards into one study: the shard files of one or more folders joined, in run order,
//! into exactly the run table one unsharded run writes, refusing missing or duplicated
//! runs by naming them; then the study's outputs (statistics, figures) from that table,
//! by the same code as an unsharded run.

use std::path::{Path, PathBuf};

use spinsat_report::ReportFile;
use spinsat_report::montecarlo_section::{McMetricView, McView, mc_figures, mc_markdown};

use crate::montecarlo::{SHARD_KEY, STUDY_KEY, ShardInfo, StudyError, StudyInfo};
use crate::stats::{Stats, of_table};
use crate::table::{Layout, RunRow, TableError, TableReader, TableWriter, write_csv};

/// The run table of a study in its folder.
pub const TABLE: &str = "runs.parquet";

/// A shard file found.
struct ShardFile {
    path: PathBuf,
    info: ShardInfo,
    study: StudyInfo,
    layout: Layout,
}

fn invalid(m: String) -> StudyError {
    StudyError::Invalid(m)
}

fn runs_text(a: u64, b: u64) -> String {
    if b == a + 1 {
        format!("run {a}")
    } else {
        format!("runs {a}–{}", b - 1)
    }
}

/// Every `shard-*.parquet` in `dirs`, checked to belong to one study and to cover each
/// run exactly once.
fn shards(dirs: &[PathBuf]) -> Result<Vec<ShardFile>, StudyError> {
    let mut found = Vec::new();
    for d in dirs {
        let entries = std::fs::read_dir(d).map_err(|e| invalid(format!("{}: {e}", d.display())))?;
        let mut names: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name().is_some_and(|n| {
                    let n = n.to_string_lossy();
                    n.starts_with("shard-") && n.ends_with(".parquet")
                })
            })
            .collect();
        names.sort();
        for path in names {
            let r = TableReader::open(&path)?;
            let name = path.display().to_string();
            let parse = |key: &str| -> Result<&str, StudyError> {
                r.meta(key).ok_or_else(|| {
                    invalid(format!(
                        "{name}: no `{key}` metadata: not a shard spinsat wrote"
                    ))
                })
            };
            let study: StudyInfo = serde_json::from_str(parse(STUDY_KEY)?)
                .map_err(|e| invalid(format!("{name}: study description: {e}")))?;
            let info: ShardInfo = serde_json::from_str(parse(SHARD_KEY)?)
                .map_err(|e| invalid(format!("{name}: shard description: {e}")))?;
            found.push(ShardFile {
                path,
                info,
                study,
                layout: r.layout.clone(),
            });
        }
    }
    found.sort_by_key(|s| (s.info.first_run, s.info.end_run));
    let first = found.first().ok_or_else(|| {
        invalid(format!(
            "no shard files (shard-*.parquet) in {}",
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })?;
    for s in &found[1..] {
        let (a, b) = (&first.study, &s.study);
        let same = StudyInfo {
            fixture: a.fixture.clone(),
            ..b.clone()
        } == *a;
        if !same || s.layout != first.layout {
            return Err(invalid(format!(
                "{} and {} are shards of different studies (case, model, settings, seed, runs, fixture or dispersions differ)",
                first.path.display(),
                s.path.display()
            )));
        }
    }
    let n = first.study.runs;
    let mut next = 0u64;
    let mut last: Option<&ShardFile> = None;
    let mut missing = Vec::new();
    for s in &found {
        if s.info.first_run > next {
            missing.push(runs_text(next, s.info.first_run));
        } else if s.info.first_run < next && s.info.end_run > s.info.first_run {
            let other = last.map_or("another shard".into(), |l| l.path.display().to_string());
            return Err(invalid(format!(
                "{} are duplicated: in {other} and in {}",
                runs_text(s.info.first_run, next.min(s.info.end_run)),
                s.path.display()
            )));
        }
        if s.info.end_run >= next {
            next = s.info.end_run;
            last = Some(s);
        }
    }
    if next < n {
        missing.push(runs_text(next, n));
    }
    if !missing.is_empty() {
        return Err(invalid(format!(
            "{} of the {n} runs are missing (no shard holds them)",
            missing.join(", ")
        )));
    }
    Ok(found)
}

/// Join the shards of `dirs` into the study's table at `out` (written atomically). The
/// rows must be those the shard files announce; returns the study.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<StudyInfo, StudyError> {
    let found = shards(dirs)?;
    let study = found[0].study.clone();
    let name = out.display().to_string();
    let io = |e: std::io::Error| TableError {
        path: name.clone(),
        message: e.to_string(),
    };
    let tmp = spinsat_scenario::io::temp_beside(out).map_err(io)?;
    let file = std::io::BufWriter::new(tmp.reopen().map_err(io)?);
    let metadata = vec![(
        STUDY_KEY.to_string(),
        serde_json::to_string(&study).expect("the description serializes"),
    )];
    let mut w = TableWriter::new(file, &name, &found[0].layout, metadata)?;
    for s in &found {
        let mut expect = s.info.first_run;
        for row in TableReader::open(&s.path)? {
            let row: RunRow = row?;
            if row.run != expect || row.run >= s.info.end_run {
                return Err(invalid(format!(
                    "{}: holds run {} where its range {} expects {}",
                    s.path.display(),
                    row.run,
                    runs_text(s.info.first_run, s.info.end_run),
                    runs_text(expect, expect + 1)
                )));
            }
            expect += 1;
            w.push(row)?;
        }
        if expect != s.info.end_run {
            return Err(invalid(format!(
                "{}: ends at run {expect}, its range is {}",
                s.path.display(),
                runs_text(s.info.first_run, s.info.end_run)
            )));
        }
    }
    let mut file = w.finish()?;
    std::io::Write::flush(&mut file).map_err(io)?;
    drop(file);
    spinsat_scenario::io::persist(tmp, out).map_err(io)?;
    Ok(study)
}

/// The statistics as the report's Monte Carlo section renders them.
pub fn view(stats: &Stats, slug: &str, wall_s: Option<f64>) -> McView {
    McView {
        slug: slug.into(),
        title: format!("{}, {}", stats.study.case, stats.study.model),
        settings: stats.study.settings.clone(),
        seed: stats.study.seed,
        runs: [stats.runs, stats.ok, stats.invalid, stats.failed],
        dispersions: stats.study.dispersions.clone(),
        metrics: stats
            .metrics
            .iter()
            .map(|m| McMetricView {
                key: m.key.clone(),
                label: m.label.clone(),
                unit: m.unit.clone(),
                n: m.n,
                missing: m.missing,
                quantiles: m
                    .quantiles
                    .iter()
                    .map(|q| (q.p, q.value, q.max_bound_confidence))
                    .collect(),
                min: m.min,
                max: m.max,
                histogram: (m.histogram_edges.clone(), m.histogram_counts.clone()),
                ecdf: (m.ecdf_x.clone(), m.ecdf_p.clone()),
            })
            .collect(),
        wall_s,
    }
}

/// The outputs of the study whose table is `dir/runs.parquet`: stats.json, stats.md and
/// figures/ (and runs.csv when `csv`), each written atomically. The same for an
/// unsharded run and a merge: byte for byte the same files from the same table.
pub fn finish(dir: &Path, csv: bool) -> Result<Stats, StudyError> {
    let table = dir.join(TABLE);
    let stats = of_table(&table)?;
    let slug = format!("mc-{}", stats.study.case);
    let v = view(&stats, &slug, None);
    let figures = mc_figures(&v).map_err(|e| invalid(e.to_string()))?;
    let md = format!(
        "# Monte Carlo study of `{}`\n\nFixture: {}. Table: {TABLE} (one row per run: index, seed, the values applied, the metrics, status, error).\n\n{}",
        stats.study.case,
        stats.study.fixture,
        mc_markdown(&v, &figures)
    );
    let mut files = vec![
        ReportFile {
            path: "stats.json".into(),
            bytes: serde_json::to_vec_pretty(&stats).expect("the statistics serialize"),
        },
        ReportFile {
            path: "stats.md".into(),
            bytes: md.into_bytes(),
        },
    ];
    files.extend(figures);
    if csv {
        let mut out = Vec::new();
        let r = TableReader::open(&table)?;
        let layout = r.layout.clone();
        write_csv(&layout, r, &mut out)?;
        files.push(ReportFile {
            path: "runs.csv".into(),
            bytes: out,
        });
    }
    for f in &files {
        let p = dir.join(&f.path);
        spinsat_scenario::io::write_atomic(&p, &f.bytes)
            .map_err(|e| invalid(format!("writing {}: {e}", p.display())))?;
    }
    Ok(stats)
}
