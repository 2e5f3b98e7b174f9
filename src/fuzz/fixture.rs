//! The fixture side: mutated fixtures through validation, `scenario show`, and a sample
//! run by every model over a horizon cut short.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use spinsat_newton_euler::{Model, Settings};
use spinsat_scenario::{CsvStream, PAPER_FIXTURE_TOML, Scenario, Trajectory};
use toml::{Table, Value};

use super::{Outcome, Plan, Tally, panic_text};

/// The values that break numeric code, and random ones across the decades.
pub(super) fn nasty(rng: &mut StdRng) -> f64 {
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
    let settings = spinsat_rapier::ReferenceSettings {
        budget: spinsat_rapier::RunBudget {
            // A 30 ms horizon takes ≈ 3e3 base steps and ≈ 1.4e5 per stop pulse.
            max_steps: 1_000_000,
            timeout: Some(plan.timeout),
        },
        ..Default::default()
    };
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
        Ok(Err(spinsat_rapier::ReferenceError::Budget { .. })) => {
            Outcome::Budget("reference".into())
        }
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
