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

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::time::Duration;

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use spinsat_compare::{Bars, Subject, judge};
use spinsat_newton_euler::{Model, Settings};
use spinsat_scenario::{CsvStream, PAPER_FIXTURE_TOML, Scenario, Trajectory};
use toml::{Table, Value};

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

/// The values that break numeric code, and random ones across the decades.
fn nasty(rng: &mut StdRng) -> f64 {
    const SPECIAL: [f64; 11] = [
        0.0,
        -0.0,
        1e-300,
        -1e-300,
        1e300,
        -1e300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MIN_POSITIVE,
        f64::MAX,
    ];
    if rng.random_bool(0.5) {
        SPECIAL[rng.random_range(0..SPECIAL.len())]
    } else {
        let decade: f64 = rng.random_range(-12.0..12.0);
        let sign = if rng.random_bool(0.2) { -1.0 } else { 1.0 };
        sign * 10f64.powf(decade)
    }
}

/// Every numeric leaf of a TOML value, as a path of keys and indices.
fn numeric_paths(v: &Value, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        Value::Float(_) | Value::Integer(_) => out.push(path.clone()),
        Value::Table(t) => {
            for (k, x) in t {
                path.push(k.clone());
                numeric_paths(x, path, out);
                path.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(format!("#{i}"));
                numeric_paths(x, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

fn every_path(v: &Value, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    out.push(path.clone());
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                path.push(k.clone());
                every_path(x, path, out);
                path.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(format!("#{i}"));
                every_path(x, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(v: &'a mut Value, path: &[String]) -> Option<&'a mut Value> {
    let mut cur = v;
    for p in path {
        cur = match (cur, p.strip_prefix('#')) {
            (Value::Array(a), Some(i)) => a.get_mut(i.parse::<usize>().ok()?)?,
            (Value::Table(t), None) => t.get_mut(p)?,
            _ => return None,
        };
    }
    Some(cur)
}

/// One mutated fixture text, and a description of the mutation.
pub fn fixture_case(rng: &mut StdRng) -> (String, String) {
    let base: Table = PAPER_FIXTURE_TOML
        .parse()
        .expect("the embedded fixture parses");
    let mut doc = Value::Table(base);
    let kind = rng.random_range(0..10);
    if kind < 6 {
        // One to three numeric fields set to a nasty value.
        let mut paths = Vec::new();
        numeric_paths(&doc, &mut Vec::new(), &mut paths);
        let mut what = Vec::new();
        for _ in 0..rng.random_range(1..=3) {
            let p = &paths[rng.random_range(0..paths.len())];
            let x = nasty(rng);
            if let Some(slot) = get_mut(&mut doc, p) {
                *slot =
                    if matches!(slot, Value::Integer(_)) && x.is_finite() && rng.random_bool(0.5) {
                        Value::Integer(x.clamp(-9e18, 9e18) as i64)
                    } else {
                        Value::Float(x)
                    };
            }
            what.push(format!("{}={x:e}", p.join(".")));
        }
        return (to_text(&doc), what.join(" "));
    }
    if kind < 9 {
        // A table or array reshaped: a key removed, an array element removed or doubled,
        // a scalar turned into an array or a string, an array into a scalar.
        let mut paths = Vec::new();
        every_path(&doc, &mut Vec::new(), &mut paths);
        let p = paths[rng.random_range(1..paths.len())].clone();
        let (parent, last) = p.split_at(p.len() - 1);
        let op = rng.random_range(0..4);
        let what = format!("reshape {} op {op}", p.join("."));
        if let Some(par) = get_mut(&mut doc, parent) {
            match (par, last[0].strip_prefix('#')) {
                (Value::Table(t), None) => match op {
                    0 => {
                        t.remove(&last[0]);
                    }
                    1 => {
                        let v = t[&last[0]].clone();
                        t.insert(last[0].clone(), Value::Array(vec![v.clone(), v]));
                    }
                    2 => {
                        t.insert(last[0].clone(), Value::String("x".into()));
                    }
                    _ => {
                        t.insert(format!("{}_extra", last[0]), Value::Float(1.0));
                    }
                },
                (Value::Array(a), Some(i)) if !a.is_empty() => {
                    let i = i.parse::<usize>().unwrap_or(0).min(a.len() - 1);
                    match op {
                        0 => {
                            a.remove(i);
                        }
                        1 => {
                            let v = a[i].clone();
                            a.push(v);
                        }
                        2 => a.clear(),
                        _ => a[i] = Value::Boolean(true),
                    }
                }
                _ => {}
            }
        }
        return (to_text(&doc), what);
    }
    // Byte-level corruption of the text.
    let mut bytes = PAPER_FIXTURE_TOML.as_bytes().to_vec();
    let n = rng.random_range(1..=8);
    for _ in 0..n {
        let i = rng.random_range(0..bytes.len());
        match rng.random_range(0..3) {
            0 => bytes[i] = rng.random(),
            1 => {
                bytes.remove(i);
            }
            _ => bytes.insert(i, rng.random()),
        }
    }
    if rng.random_bool(0.1) {
        let cut = rng.random_range(0..bytes.len());
        bytes.truncate(cut);
    }
    (
        String::from_utf8_lossy(&bytes).into_owned(),
        format!("{n} byte edits"),
    )
}

fn to_text(doc: &Value) -> String {
    match doc {
        Value::Table(t) => toml::to_string(t).unwrap_or_default(),
        _ => String::new(),
    }
}

fn field_of(message: &str) -> String {
    // "<file>: <path>: <message>" or "<file>:line:col: TOML syntax error".
    if message.contains("TOML syntax error") {
        return "TOML syntax".into();
    }
    for (needle, label) in [
        ("unknown field", "unknown key"),
        ("missing field", "missing key"),
        ("invalid type", "wrong type"),
        ("invalid length", "wrong array length"),
        ("unknown variant", "unknown name"),
    ] {
        if message.contains(needle) {
            return label.into();
        }
    }
    let rest = message.split_once(": ").map_or(message, |x| x.1);
    let path = rest.split_once(": ").map_or(rest, |x| x.0);
    // Index-free: case[3].end_s → case[].end_s.
    let mut out = String::new();
    let mut skip = false;
    for c in path.chars() {
        match c {
            '[' => {
                out.push('[');
                skip = true;
            }
            ']' => {
                out.push(']');
                skip = false;
            }
            _ if skip => {}
            _ => out.push(c),
        }
    }
    out
}

/// An error message without its numbers and times: the kind of error, for the table.
fn kind_of(message: &str) -> String {
    let tail = message.rsplit(": ").next().unwrap_or(message);
    tail.split_whitespace()
        .map(|w| {
            let core = w.trim_matches(|c: char| !c.is_ascii_alphanumeric() && c != '.' && c != '-');
            if !core.is_empty() && core.parse::<f64>().is_ok() {
                w.replace(core, "#")
            } else {
                w.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Run the analytic `model` on a shortened `case` into a CSV in `dir`: the file must be
/// complete or absent, with no temporary left.
fn run_analytic(s: &Scenario, case_index: usize, model: Model, plan: &Plan, dir: &Path) -> Outcome {
    let mut case = s.cases[case_index].clone();
    case.end_s = case.end_s.min(
        plan.horizon_s
            .max((s.ips.count as f64 - 1.0) * case.interval_s + plan.horizon_s / 3.0),
    );
    let mut settings = Settings::default();
    settings.budget.max_steps = plan.max_steps;
    settings.budget.timeout = Some(plan.timeout);
    // What `spinsat run` refuses before integrating (there against the free disk space).
    if let Err(e) = crate::preflight::check_size(s, &case, plan.max_csv_bytes) {
        return Outcome::RunError(format!(
            "{} (refused before integrating: {})",
            model.as_str(),
            if e.to_string().contains("rows") {
                "output too large"
            } else {
                "preflight"
            }
        ));
    }
    let path = dir.join("out.csv");
    let _ = std::fs::remove_file(&path);
    let result = catch_unwind(AssertUnwindSafe(|| {
        let mut csv = CsvStream::create(&path).map_err(|e| e.to_string())?;
        let mut write_error = None;
        let r = spinsat_newton_euler::simulate_to_sink(s, &case, model, &settings, &mut |rows| {
            if write_error.is_none()
                && let Err(e) = csv.push(rows)
            {
                write_error = Some(e.to_string());
            }
        });
        match (r, write_error) {
            (Ok((rows, _)), None) => csv.finish().map(|_| rows).map_err(|e| e.to_string()),
            (Err(e), _) => Err(e.to_string()),
            (Ok(_), Some(e)) => Err(e),
        }
    }));
    let leftovers = std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
                .count()
        })
        .unwrap_or(0);
    if leftovers > 0 {
        return Outcome::HalfWritten(format!("{leftovers} temporary file(s) left"));
    }
    match result {
        Err(e) => Outcome::Panic(panic_text(e.as_ref())),
        Ok(Ok(rows)) => match Trajectory::read_csv(&path) {
            Ok(t) if t.samples.len() == rows => Outcome::Ran(model.as_str().into()),
            Ok(t) => Outcome::HalfWritten(format!("{} rows of {rows}", t.samples.len())),
            Err(e) => Outcome::HalfWritten(e.to_string()),
        },
        Ok(Err(e)) => {
            if path.exists() {
                return Outcome::HalfWritten(format!("a file after the error: {e}"));
            }
            if e.contains("budget") || e.contains("step size fell") {
                Outcome::Budget(model.as_str().into())
            } else {
                Outcome::RunError(format!("{} ({})", model.as_str(), kind_of(&e)))
            }
        }
    }
}

fn run_reference(s: &Scenario, case_index: usize, plan: &Plan) -> Outcome {
    let mut case = s.cases[case_index].clone();
    case.end_s = case.end_s.min(
        plan.horizon_s
            .max((s.ips.count as f64 - 1.0) * case.interval_s + plan.horizon_s / 3.0),
    );
    let settings = spinsat_rapier::ReferenceSettings::default();
    if crate::preflight::check_size(s, &case, plan.max_csv_bytes).is_err() {
        return Outcome::RunError(
            "reference (refused before integrating: output too large)".into(),
        );
    }
    match catch_unwind(AssertUnwindSafe(|| {
        spinsat_rapier::simulate(s, &case, &settings)
    })) {
        Err(e) => Outcome::Panic(panic_text(e.as_ref())),
        Ok(Ok(_)) => Outcome::Ran("reference".into()),
        Ok(Err(e)) => Outcome::RunError(format!("reference ({})", kind_of(&e.to_string()))),
    }
}

/// Run the fixture side of `plan`, tallying into `tally`; `progress` is told the fraction
/// done.
pub fn fuzz_fixtures(plan: &Plan, tally: &mut Tally, progress: &dyn Fn(f64)) {
    let mut rng = StdRng::seed_from_u64(plan.seed);
    let dir = tempfile::tempdir().expect("a temporary folder");
    let (mut analytic, mut reference) = (0usize, 0usize);
    // Sample the runs evenly over the accepted fixtures (the acceptance rate is not known
    // in advance; this one is measured on the default fixture's mutations).
    for i in 0..plan.fixtures {
        let (text, what) = fixture_case(&mut rng);
        let parsed = catch_unwind(AssertUnwindSafe(|| {
            Scenario::from_toml_str(&text, "fuzz.toml")
        }));
        let s = match parsed {
            Err(e) => {
                let o = Outcome::Panic(panic_text(e.as_ref()));
                tally.add(&o, || format!("fixture {i} (seed {}): {what}", plan.seed));
                continue;
            }
            Ok(Err(e)) => {
                tally.add(&Outcome::Rejected(field_of(&e.to_string())), String::new);
                continue;
            }
            Ok(Ok(s)) => s,
        };
        let shown = catch_unwind(AssertUnwindSafe(|| crate::show::render(&s)));
        if let Err(e) = shown {
            tally.add(&Outcome::Panic(panic_text(e.as_ref())), || {
                format!("scenario show of fixture {i}: {what}")
            });
            continue;
        }
        tally.add(&Outcome::Accepted, String::new);
        let c = i % s.cases.len();
        if analytic < plan.analytic_runs {
            analytic += 1;
            for model in [Model::Coupled, Model::Paper, Model::FreeFlight] {
                let o = run_analytic(&s, c, model, plan, dir.path());
                tally.add(&o, || {
                    format!(
                        "run {} of fixture {i} (seed {}): {what}",
                        model.as_str(),
                        plan.seed
                    )
                });
            }
        }
        if reference < plan.reference_runs {
            reference += 1;
            let o = run_reference(&s, c, plan);
            tally.add(&o, || {
                format!("reference of fixture {i} (seed {}): {what}", plan.seed)
            });
        }
        if i % 1000 == 0 {
            progress(i as f64 / plan.fixtures as f64);
        }
    }
}

/// One damaged CSV: a real trajectory's text with rows, cells or bytes damaged.
pub fn csv_case(rng: &mut StdRng, text: &str) -> (String, String) {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let what;
    match rng.random_range(0..9) {
        0 => {
            let keep = rng.random_range(0..lines.len());
            lines.truncate(keep);
            what = format!("truncated to {keep} lines");
        }
        1 => {
            let i = rng.random_range(1..lines.len());
            let mut cells: Vec<String> = lines[i].split(',').map(str::to_string).collect();
            let j = rng.random_range(0..cells.len());
            cells[j] = [
                "NaN", "inf", "-inf", "1e400", "", "x", "1e-400", "0x10", "-0",
            ][rng.random_range(0..9)]
            .into();
            lines[i] = cells.join(",");
            what = format!("cell {j} of line {i}");
        }
        2 => {
            let i = rng.random_range(1..lines.len());
            let cells: Vec<&str> = lines[i].split(',').collect();
            let k = rng.random_range(0..cells.len());
            lines[i] = cells[..k].join(",");
            what = format!("ragged line {i}");
        }
        3 => {
            let (i, j) = (
                rng.random_range(1..lines.len()),
                rng.random_range(1..lines.len()),
            );
            lines.swap(i, j);
            what = format!("lines {i} and {j} swapped");
        }
        4 => {
            lines[0] = format!("\u{feff}{}", lines[0]);
            what = "byte-order mark".into();
        }
        5 => {
            let cols: Vec<String> = lines[0].split(',').map(str::to_string).collect();
            let j = rng.random_range(0..cols.len());
            for l in &mut lines {
                let mut cells: Vec<&str> = l.split(',').collect();
                if j < cells.len() {
                    cells.remove(j);
                }
                *l = cells.join(",");
            }
            what = format!("column {} dropped", cols[j]);
        }
        6 => {
            let i = rng.random_range(1..lines.len());
            let line = lines[i].clone();
            lines.insert(i, line);
            what = format!("line {i} doubled");
        }
        7 => {
            let i = rng.random_range(1..lines.len());
            let mut cells: Vec<String> = lines[i].split(',').map(str::to_string).collect();
            let j = rng.random_range(0..cells.len());
            cells[j] = format!("{:e}", nasty(rng));
            lines[i] = cells.join(",");
            what = format!("cell {j} of line {i} nasty");
        }
        _ => {
            let mut bytes = lines.join("\n").into_bytes();
            for _ in 0..rng.random_range(1..=4) {
                let i = rng.random_range(0..bytes.len());
                bytes[i] = rng.random();
            }
            return (
                String::from_utf8_lossy(&bytes).into_owned(),
                "byte edits".into(),
            );
        }
    }
    let sep = if rng.random_bool(0.2) { "\r\n" } else { "\n" };
    (lines.join(sep) + sep, what)
}

/// Run the CSV side of `plan`: damaged copies of short runs of the default fixture, read
/// (every one) and judged against the undamaged reference run (a sample).
pub fn fuzz_csvs(plan: &Plan, tally: &mut Tally, progress: &dyn Fn(f64)) {
    let mut rng = StdRng::seed_from_u64(plan.seed ^ 0x05ee_dc5f);
    let s = Scenario::paper();
    let mut cases = Vec::new();
    for name in ["unfold-te0.01", "expand-te0.01"] {
        let mut case = s.case(name).expect("a case of the default fixture").clone();
        case.end_s = 0.05;
        let traj = spinsat_newton_euler::simulate(&s, &case, Model::Coupled, &Settings::default())
            .expect("the default fixture runs");
        let ff = spinsat_newton_euler::simulate(&s, &case, Model::FreeFlight, &Settings::default())
            .expect("the default fixture runs");
        let mut text = Vec::new();
        traj.write_csv_to(&mut text).expect("a trajectory writes");
        cases.push((
            case,
            traj,
            ff,
            String::from_utf8(text).expect("CSV is text"),
        ));
    }
    for i in 0..plan.csvs {
        let (case, reference, ff, text) = &cases[i % cases.len()];
        let (damaged, what) = csv_case(&mut rng, text);
        let read = catch_unwind(AssertUnwindSafe(|| {
            Trajectory::read_csv_partial_from(damaged.as_bytes(), Path::new("fuzz.csv"))
        }));
        let (t, cols) = match read {
            Err(e) => {
                tally.add(&Outcome::Panic(panic_text(e.as_ref())), || {
                    format!("CSV {i}: {what}")
                });
                continue;
            }
            Ok(Err(e)) => {
                let kind = format!("{e:?}")
                    .split([' ', '{', '('])
                    .next()
                    .unwrap_or("")
                    .to_string();
                tally.add(&Outcome::CsvRejected(kind), String::new);
                continue;
            }
            Ok(Ok(x)) => x,
        };
        if i < plan.csv_judged * cases.len() {
            let judged = catch_unwind(AssertUnwindSafe(|| {
                judge(
                    &s,
                    case,
                    &Subject::with_columns("fuzz.csv", &t, cols),
                    &Subject::new("reference", reference),
                    ff,
                    &Bars::default_for(case.model),
                )
            }));
            let o = match judged {
                Err(e) => Outcome::Panic(panic_text(e.as_ref())),
                Ok(Ok(v)) => Outcome::Judged(if v.passed() {
                    "pass".into()
                } else {
                    "fail".into()
                }),
                Ok(Err(e)) => {
                    let kind = format!("{e:?}")
                        .split([' ', '{', '('])
                        .next()
                        .unwrap_or("")
                        .to_string();
                    Outcome::Judged(format!("refused ({kind})"))
                }
            };
            tally.add(&o, || format!("judging CSV {i}: {what}"));
        } else {
            tally.add(&Outcome::Judged("read".into()), String::new);
        }
        if i % 1000 == 0 {
            progress(i as f64 / plan.csvs as f64);
        }
    }
}
