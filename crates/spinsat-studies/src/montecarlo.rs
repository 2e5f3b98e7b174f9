//! A Monte Carlo study: runs whose draws depend only on (seed, run index), run in
//! parallel in chunks and streamed in run order into the run table, so memory does not
//! grow with the number of runs; a shard of the study writes its own table, and the
//! shards merge ([`crate::merge`]) into exactly the table of one unsharded run.

use std::path::Path;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use spinsat_scenario::{Law, Scenario, ScenarioError};

use crate::dispersion::{Plan, PlanError};
use crate::fixture::Fixture;
use crate::metrics::METRICS;
use crate::run::{Engine, run_metrics};
use crate::shard::Shard;
use crate::table::{Layout, RunRow, Status, TableError, TableWriter};

/// The metadata key of the study description in every table.
pub const STUDY_KEY: &str = "spinsat.study";
/// The metadata key of a shard's place in the study.
pub const SHARD_KEY: &str = "spinsat.shard";
/// The format of [`StudyInfo`].
pub const FORMAT: &str = "spinsat-montecarlo/1";

/// Runs in flight at once: big enough to keep every core busy, small enough that the
/// rows waiting to be written stay a few hundred.
const CHUNK: u64 = 256;

/// What a study is: written into every table it produces, compared by the merge.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyInfo {
    /// [`FORMAT`].
    pub format: String,
    /// The case.
    pub case: String,
    /// The model.
    pub model: String,
    /// Its settings, in words.
    pub settings: String,
    /// The seed.
    pub seed: u64,
    /// Number of runs.
    pub runs: u64,
    /// How the fixture was named.
    pub fixture: String,
    /// FNV-1a of the fixture text the runs start from.
    pub fixture_fingerprint: String,
    /// The declarations, `path: law`.
    pub dispersions: Vec<String>,
    /// The applied-value columns.
    pub columns: Vec<String>,
}

/// A shard's place in its study.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// Shard index.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
    /// First run.
    pub first_run: u64,
    /// One past the last run.
    pub end_run: u64,
}

/// Why a study cannot start or write.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The fixture or a draw at the nominal values does not validate.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The declared dispersions cannot be drawn.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// A table could not be written or read.
    #[error(transparent)]
    Table(#[from] TableError),
    /// Anything else, in words.
    #[error("{0}")]
    Invalid(String),
}

/// FNV-1a, 64 bit: a fingerprint of the fixture text in the study description (a
/// content check between shards, not security; ten lines instead of a hashing crate).
pub fn fingerprint(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// A Monte Carlo study of one case.
#[derive(Clone, Debug)]
pub struct Study {
    /// The fixture the runs start from (with `[[case.ips]]` entries when drawn per IPS).
    pub fixture: Fixture,
    /// The case.
    pub case: String,
    /// The model.
    pub engine: Engine,
    /// What is drawn.
    pub plan: Plan,
    /// The seed.
    pub seed: u64,
    /// Number of runs.
    pub runs: u64,
    /// The description written into the tables.
    pub info: StudyInfo,
}

impl Study {
    /// A study of `runs` runs (at least one) of `case` with the dispersions `fixture`
    /// declares. Every declared field is checked to exist and be a number, and the fixture with every
    /// field at its law's centre must validate, before anything runs.
    pub fn new(
        fixture: &Fixture,
        case: &str,
        engine: Engine,
        seed: u64,
        runs: u64,
    ) -> Result<Study, StudyError> {
        if runs == 0 {
            return Err(StudyError::Invalid(
                "--runs 0: a study needs at least one run".into(),
            ));
        }
        let base = fixture.scenario(&[])?;
        let c = base.case(case)?.clone();
        if base.dispersions.is_empty() {
            return Err(StudyError::Invalid(format!(
                "{}: the fixture declares no [[dispersion]] (see fixtures/paper.toml for the form)",
                fixture.label
            )));
        }
        let (plan, prepared) = Plan::new(fixture, &base, &c, &base.dispersions)?;
        let centre: Vec<f64> = plan
            .columns
            .iter()
            .map(|col| match col.law {
                Law::Normal { .. } => col.nominal,
                Law::Uniform { low, high } => 0.5 * (low + high),
            })
            .collect();
        prepared.scenario(&plan.overrides(&centre)).map_err(|e| {
            StudyError::Invalid(format!(
                "the fixture with every dispersed field at its law's centre does not validate: {e}"
            ))
        })?;
        let info = StudyInfo {
            format: FORMAT.into(),
            case: case.into(),
            model: engine.name().into(),
            settings: engine.settings_text(c.model),
            seed,
            runs,
            fixture: fixture.label.clone(),
            fixture_fingerprint: fingerprint(&prepared.text),
            dispersions: plan
                .dispersions
                .iter()
                .map(|d| format!("{}: {}", d.path, Plan::law_text(&d.law)))
                .collect(),
            columns: plan.columns.iter().map(|c| c.name.clone()).collect(),
        };
        Ok(Study {
            fixture: prepared,
            case: case.into(),
            engine,
            plan,
            seed,
            runs,
            info,
        })
    }

    /// The table layout.
    pub fn layout(&self) -> Layout {
        Layout {
            applied: self.info.columns.clone(),
        }
    }

    /// The values run `run` applies and its validated scenario, or the row recording why
    /// it has none.
    pub fn scenario_of(&self, run: u64) -> Result<(Vec<f64>, Scenario), Box<RunRow>> {
        let fail = |applied: Vec<Option<f64>>, status, error: String| {
            Box::new(RunRow {
                run,
                seed: self.seed,
                applied,
                metrics: vec![None; METRICS.len()],
                status,
                error: Some(error),
            })
        };
        let values = self
            .plan
            .draw(self.seed, run)
            .map_err(|e| fail(vec![None; self.plan.columns.len()], Status::Invalid, e))?;
        let applied: Vec<Option<f64>> = values.iter().map(|v| Some(*v)).collect();
        match self.fixture.scenario(&self.plan.overrides(&values)) {
            Ok(s) => Ok((values, s)),
            Err(e) => Err(fail(applied, Status::Invalid, e.to_string())),
        }
    }

    /// Run `run` alone.
    pub fn run_one(&self, run: u64) -> RunRow {
        let (values, scenario) = match self.scenario_of(run) {
            Ok(x) => x,
            Err(row) => return *row,
        };
        let applied = values.iter().map(|v| Some(*v)).collect();
        let case = scenario
            .case(&self.case)
            .expect("the case is in every run's scenario: its name is not drawn");
        let (metrics, status, error) = match run_metrics(&scenario, case, &self.engine) {
            Ok(m) => (m.values().to_vec(), Status::Ok, None),
            Err(e) => (
                vec![None; METRICS.len()],
                Status::Failed,
                Some(e.to_string()),
            ),
        };
        RunRow {
            run,
            seed: self.seed,
            applied,
            metrics,
            status,
            error,
        }
    }

    /// Run `lo..hi` in parallel chunks and hand the rows to `sink` in run order;
    /// `progress(done)` after each run.
    pub fn run_range(
        &self,
        lo: u64,
        hi: u64,
        sink: &mut dyn FnMut(RunRow) -> Result<(), TableError>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<(), TableError> {
        let done = std::sync::atomic::AtomicU64::new(0);
        let mut start = lo;
        while start < hi {
            let end = (start + CHUNK).min(hi);
            let rows: Vec<RunRow> = (start..end)
                .into_par_iter()
                .map(|i| {
                    let r = self.run_one(i);
                    progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                    r
                })
                .collect();
            for r in rows {
                sink(r)?;
            }
            start = end;
        }
        Ok(())
    }

    /// The metadata of a table of this study (`shard`: of a shard file).
    pub fn metadata(&self, shard: Option<Shard>) -> Vec<(String, String)> {
        let mut m = vec![(
            STUDY_KEY.to_string(),
            serde_json::to_string(&self.info).expect("the description serializes"),
        )];
        if let Some(s) = shard {
            let (first_run, end_run) = s.range(self.runs);
            let info = ShardInfo {
                index: s.index,
                count: s.count,
                first_run,
                end_run,
            };
            m.push((
                SHARD_KEY.to_string(),
                serde_json::to_string(&info).expect("the shard serializes"),
            ));
        }
        m
    }

    /// Run the runs of `shard` and write their table to `path` atomically (a temporary
    /// beside it, renamed into place when complete): a shard file when `shard` is given,
    /// else the study's whole table. Returns the number of runs per status.
    pub fn write_table(
        &self,
        path: &Path,
        shard: Option<Shard>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<[u64; 3], StudyError> {
        let (lo, hi) = shard.unwrap_or(Shard::ALL).range(self.runs);
        let name = path.display().to_string();
        let io = |e: std::io::Error| TableError {
            path: name.clone(),
            message: e.to_string(),
        };
        let tmp = spinsat_scenario::io::temp_beside(path).map_err(io)?;
        let file = std::io::BufWriter::new(tmp.reopen().map_err(io)?);
        let mut w = TableWriter::new(file, &name, &self.layout(), self.metadata(shard))?;
        let mut counts = [0u64; 3];
        self.run_range(
            lo,
            hi,
            &mut |row| {
                counts[row.status as usize] += 1;
                w.push(row)
            },
            progress,
        )?;
        let mut file = w.finish()?;
        std::io::Write::flush(&mut file).map_err(io)?;
        drop(file);
        spinsat_scenario::io::persist(tmp, path).map_err(io)?;
        Ok(counts)
    }
}
