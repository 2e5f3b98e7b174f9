//! Before integrating: will the output fit? A case's rows, the bytes of its CSV and the
//! memory of its trajectories, against the free space of the target disk and the machine's
//! available memory — refused with the numbers, before anything is written.

use std::path::Path;

use anyhow::{Result, bail};
use spinsat_scenario::fmt::num;
use spinsat_scenario::{Case, ModelKind, Scenario};

/// Bytes of one CSV number at most (ryu's shortest round trip, a sign and a comma).
const CSV_BYTES_PER_VALUE: f64 = 25.0;
/// Bytes of one sample in memory per body (13 f64 and the vector's share), and per row.
const MEM_BYTES_PER_BODY: f64 = 110.0;
const MEM_BYTES_PER_ROW: f64 = 120.0;

/// What a case's output will take.
#[derive(Clone, Copy, Debug)]
pub struct Estimate {
    /// Rows (base grid, plus the rows after every release; model E adds more after each
    /// tightening, which is counted as one more burst per IPS and per bounce allowed).
    pub rows: f64,
    /// Bytes of its CSV, at most.
    pub csv_bytes: f64,
    /// Bytes of one trajectory of it in memory.
    pub memory_bytes: f64,
}

/// The output of `case`.
pub fn estimate(s: &Scenario, case: &Case) -> Estimate {
    let n = s.ips.count as f64;
    let burst = case
        .event_step_s
        .map_or(1.0, |h| case.event_window_s / h + 1.0);
    // Releases, and for model E a few tightenings per IPS (the default fixture has 3).
    let bursts = match case.model {
        ModelKind::Unfold => n,
        ModelKind::Expand => n * 5.0,
    };
    let rows = case.end_s / case.output_step_s + 1.0 + bursts * burst;
    let hinges = if case.model == ModelKind::Unfold {
        2.0 * n
    } else {
        0.0
    };
    let columns = 1.0 + 13.0 * (n + 1.0) + hinges + 7.0;
    Estimate {
        rows,
        csv_bytes: rows * columns * CSV_BYTES_PER_VALUE,
        memory_bytes: rows * (MEM_BYTES_PER_ROW + MEM_BYTES_PER_BODY * (n + 1.0)),
    }
}

pub use spinsat_scenario::fmt::bytes as human;

fn case_path(s: &Scenario, case: &Case) -> String {
    let i = s
        .cases
        .iter()
        .position(|c| c.name == case.name)
        .unwrap_or(0);
    format!("case[{i}] (`{}`)", case.name)
}

/// The free space of the disk that will hold `target` (its nearest existing ancestor).
fn free_space(target: &Path) -> Option<u64> {
    let mut dir = if target.is_dir() {
        Some(target)
    } else {
        target.parent()
    };
    while let Some(d) = dir {
        let d = if d.as_os_str().is_empty() {
            Path::new(".")
        } else {
            d
        };
        if d.exists() {
            return fs4::available_space(d).ok();
        }
        dir = d.parent();
    }
    None
}

/// The machine's available memory (Linux `MemAvailable`), if known.
fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// Refuse `case` if its CSV would be larger than `max_bytes`.
pub fn check_size(s: &Scenario, case: &Case, max_bytes: f64) -> Result<()> {
    let e = estimate(s, case);
    if e.csv_bytes > max_bytes {
        bail!(
            "{}: output_step_s = {} s gives ≈ {:.3e} rows (≈ {} of CSV), more than the {} allowed",
            case_path(s, case),
            num(case.output_step_s),
            e.rows,
            human(e.csv_bytes),
            human(max_bytes)
        );
    }
    Ok(())
}

/// Refuse `case` if its CSV would not fit on the disk of `target`.
pub fn check_disk(s: &Scenario, case: &Case, target: &Path, copies: f64) -> Result<()> {
    let e = estimate(s, case);
    let need = e.csv_bytes * copies;
    if let Some(free) = free_space(target)
        && need > free as f64
    {
        bail!(
            "{}: output_step_s = {} s gives ≈ {:.3e} rows (≈ {} of CSV), more than the {} free on the disk of {}",
            case_path(s, case),
            num(case.output_step_s),
            e.rows,
            human(need),
            human(free as f64),
            target.display()
        );
    }
    Ok(())
}

/// Refuse `cases` if `copies` trajectories of each held at once would not fit in memory.
pub fn check_memory(s: &Scenario, cases: &[Case], copies: f64) -> Result<()> {
    let Some(avail) = available_memory() else {
        return Ok(());
    };
    let total: f64 = cases
        .iter()
        .map(|c| estimate(s, c).memory_bytes * copies)
        .sum();
    if total > 0.8 * avail {
        let worst = cases
            .iter()
            .max_by(|a, b| estimate(s, a).rows.total_cmp(&estimate(s, b).rows))
            .unwrap_or(&cases[0]);
        let e = estimate(s, worst);
        bail!(
            "{}: output_step_s = {} s gives ≈ {:.3e} rows; the {copies} trajectories of every case held at once take ≈ {}, more than the {} of memory available",
            case_path(s, worst),
            num(worst.output_step_s),
            e.rows,
            human(total),
            human(avail)
        );
    }
    Ok(())
}
