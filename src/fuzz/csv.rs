//! The trajectory side: damaged CSVs through the reader, and a sample through the verdict.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use spinsat_compare::{Bars, Subject, judge};
use spinsat_newton_euler::{Model, Settings};
use spinsat_scenario::{Scenario, Trajectory};

use super::fixture::nasty;
use super::{Outcome, Plan, Tally, panic_text};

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
