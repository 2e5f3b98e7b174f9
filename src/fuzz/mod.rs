//! Structure-aware fuzzing of everything a user hands spinsat: the fixture (every numeric
//! field set to the values that break code — 0, −0, ±tiny, ±huge, NaN, ±∞ — or to random
//! values across its decades; tables and arrays reshaped; the text corrupted byte by byte)
//! and the trajectory CSV (rows and cells damaged, files truncated, a byte-order mark,
//! CRLF, huge numbers). Each case goes through what the commands do with it — parsing and
//! validation, `scenario show`, `run` of every model over a horizon cut short with the
//! integration budget as its time limit, `compare` — and its outcome is tallied. The
//! contract: every outcome is a result or an error with a message; never a panic, a hang
//! or a half-written file.
//!
//! `cargo run --release --example fuzz -- --cases N` runs N of each kind and prints the
//! table; the gate runs a few thousand with a fixed seed. Written here rather than with
//! cargo-fuzz, which needs a nightly toolchain; the cases are drawn from a seeded
//! generator, so a failing case is reproduced by its seed and index.

mod csv;
mod fixture;

use std::collections::BTreeMap;
use std::time::Duration;

pub use csv::{csv_case, fuzz_csvs};
pub use fixture::{fixture_case, fuzz_fixtures};

/// How one case ended.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    /// Refused by parsing or validation, with the field path of the message (or
    /// `syntax`).
    Rejected(String),
    /// Accepted (and, where sampled, run) without error.
    Accepted,
    /// A model ran to the end.
    Ran(String),
    /// A model stopped with an error (its kind).
    RunError(String),
    /// The integration budget ended the run.
    Budget(String),
    /// The CSV reader refused the file (its error kind).
    CsvRejected(String),
    /// The CSV was read and judged (or refused by the verdict with a message).
    Judged(String),
    /// A panic: a defect.
    Panic(String),
    /// An output file left half-written, or a temporary left behind: a defect.
    HalfWritten(String),
}

impl Outcome {
    /// Whether the outcome breaks the contract.
    pub fn is_defect(&self) -> bool {
        matches!(self, Outcome::Panic(_) | Outcome::HalfWritten(_))
    }

    /// The row of the outcome table.
    pub fn label(&self) -> String {
        match self {
            Outcome::Rejected(f) => format!("fixture rejected: {f}"),
            Outcome::Accepted => "fixture accepted".into(),
            Outcome::Ran(m) => format!("ran: {m}"),
            Outcome::RunError(k) => format!("run error: {k}"),
            Outcome::Budget(m) => format!("ended by the budget: {m}"),
            Outcome::CsvRejected(k) => format!("CSV rejected: {k}"),
            Outcome::Judged(k) => format!("CSV judged: {k}"),
            Outcome::Panic(m) => format!("PANIC: {m}"),
            Outcome::HalfWritten(m) => format!("HALF-WRITTEN: {m}"),
        }
    }
}

/// Counts of outcomes by label.
#[derive(Clone, Debug, Default)]
pub struct Tally {
    /// Count per outcome label.
    pub counts: BTreeMap<String, u64>,
    /// The first few defects, with how to reproduce them.
    pub defects: Vec<String>,
}

impl Tally {
    fn add(&mut self, o: &Outcome, repro: impl FnOnce() -> String) {
        *self.counts.entry(o.label()).or_default() += 1;
        if o.is_defect() && self.defects.len() < 20 {
            self.defects.push(format!("{}: {}", o.label(), repro()));
        }
    }

    /// Number of defects.
    pub fn defect_count(&self) -> u64 {
        self.counts
            .iter()
            .filter(|(k, _)| k.starts_with("PANIC") || k.starts_with("HALF"))
            .map(|(_, v)| v)
            .sum()
    }

    /// The table as markdown.
    pub fn render(&self) -> String {
        let mut o = String::from("| outcome | cases |\n|---|---:|\n");
        for (k, v) in &self.counts {
            o += &format!("| {k} | {v} |\n");
        }
        o
    }
}

/// What a fuzzing session runs.
#[derive(Clone, Copy, Debug)]
pub struct Plan {
    /// Seed of the generator.
    pub seed: u64,
    /// Fixture cases (all parsed and validated).
    pub fixtures: usize,
    /// Of the fixtures that validate, how many are run by each analytic model.
    pub analytic_runs: usize,
    /// … and by the reference.
    pub reference_runs: usize,
    /// CSV cases (all read; a sample judged).
    pub csvs: usize,
    /// How many of the CSV cases are judged by the verdict.
    pub csv_judged: usize,
    /// Horizon of the sampled runs, s.
    pub horizon_s: f64,
    /// Step budget of each sampled analytic run.
    pub max_steps: u64,
    /// Wall-clock limit of each sampled run.
    pub timeout: Duration,
    /// Largest CSV a sampled run may write (larger ones are refused before integrating,
    /// as `spinsat run` refuses what does not fit on its disk), bytes.
    pub max_csv_bytes: f64,
}

impl Plan {
    /// A plan for `n` cases of each kind with the harness's sampling.
    pub fn new(seed: u64, n: usize) -> Plan {
        Plan {
            seed,
            fixtures: n,
            analytic_runs: (n / 100).max(n.min(50)),
            reference_runs: (n / 1000).max(n.min(5)),
            csvs: n,
            csv_judged: (n / 100).max(n.min(20)),
            horizon_s: 0.03,
            // A 30 ms horizon takes tens to hundreds of steps at the defaults.
            max_steps: 20_000,
            timeout: Duration::from_secs(1),
            max_csv_bytes: 50e6,
        }
    }
}

fn panic_text(e: &(dyn std::any::Any + Send)) -> String {
    e.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| e.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(non-text panic)".into())
}
