//! How long a study will take, known before it runs: one run of the nominal fixture timed
//! on this machine (the pilot), times the runs each thread will run one after another. A
//! study whose estimate exceeds the bound it was given is refused before anything is
//! written, naming the estimate, what it came from and how to confirm it.
//!
//! Why a bound to raise rather than a question to answer: studies run in array jobs and
//! pipelines where nobody can answer a prompt, and a bound written on the command line is
//! read by whoever reviews the job file. The default, [`DEFAULT_MAX_HOURS`], is an hour: a
//! study longer than that on one machine is a deliberate choice (or one for an array job,
//! whose shards each get their own estimate), not a typo in `--runs` or an axis's N.

use spinsat_scenario::{Case, Scenario};

use crate::montecarlo::StudyError;
use crate::run::{Engine, run_metrics};

/// The default bound on a study's estimated wall time, h.
pub const DEFAULT_MAX_HOURS: f64 = 1.0;

/// A study's estimated wall time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallEstimate {
    /// Runs of the study (or of this shard).
    pub runs: u64,
    /// Threads that run them.
    pub threads: usize,
    /// Wall time of the pilot run, s.
    pub pilot_s: f64,
    /// pilot_s × ⌈runs / threads⌉, s.
    pub wall_s: f64,
}

impl WallEstimate {
    /// `runs` runs on `threads` threads, each as long as the pilot (`pilot_s`).
    pub fn new(runs: u64, threads: usize, pilot_s: f64) -> WallEstimate {
        let threads = threads.max(1);
        let rounds = runs.div_ceil(threads as u64);
        WallEstimate {
            runs,
            threads,
            pilot_s,
            wall_s: pilot_s * rounds as f64,
        }
    }

    /// Refuse the study if its estimate exceeds `max_hours` (`what` names the study's size
    /// on the command line, e.g. `--runs 100000`).
    pub fn check(&self, max_hours: f64, what: &str) -> Result<(), StudyError> {
        check_max_hours(max_hours)?;
        if self.wall_s > max_hours * 3600.0 {
            return Err(StudyError::Invalid(format!(
                "{what}: {} runs of {} s each (the nominal run, timed) on {} thread(s) take ≈ {}, more than --max-hours {} allows; raise --max-hours above the estimate to run it, or shard it over an array job",
                self.runs,
                spinsat_scenario::fmt::num(round3(self.pilot_s)),
                self.threads,
                hours(self.wall_s),
                spinsat_scenario::fmt::num(max_hours)
            )));
        }
        Ok(())
    }
}

/// The wall time of one run of `case` of `scenario` (the nominal fixture) with `engine`, s:
/// the pilot of [`WallEstimate`]. A run that fails counts the time it took (a study of runs
/// that fail early is short).
pub fn pilot_s(scenario: &Scenario, case: &Case, engine: &Engine) -> f64 {
    let start = std::time::Instant::now();
    let _ = run_metrics(scenario, case, engine);
    start.elapsed().as_secs_f64()
}

/// `--max-hours` must be a finite number of hours > 0.
pub fn check_max_hours(max_hours: f64) -> Result<(), StudyError> {
    if !(max_hours.is_finite() && max_hours > 0.0) {
        return Err(StudyError::Invalid(format!(
            "--max-hours must be a finite number of hours > 0, got {max_hours}"
        )));
    }
    Ok(())
}

fn round3(x: f64) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let e = 10f64.powi(2 - x.abs().log10().floor() as i32);
    (x * e).round() / e
}

fn hours(s: f64) -> String {
    if s >= 3600.0 {
        format!("{:.1} h", s / 3600.0)
    } else if s >= 60.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{s:.1} s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ⌈runs / threads⌉ rounds of the pilot's time: 10 runs on 4 threads are 3 rounds.
    #[test]
    fn closed_form_rounds() {
        let e = WallEstimate::new(10, 4, 2.0);
        assert_eq!(e.wall_s, 6.0);
        assert_eq!(WallEstimate::new(8, 4, 2.0).wall_s, 4.0);
        assert_eq!(WallEstimate::new(1, 0, 2.0).wall_s, 2.0);
    }

    /// Under the bound passes, over it is refused naming the runs, the estimate and the
    /// flag; a bound that is not a positive number is refused naming it.
    #[test]
    fn the_bound_says_yes_and_no() {
        let e = WallEstimate::new(100_000, 2, 0.5);
        assert!(e.check(10.0, "--runs 100000").is_ok());
        let msg = e.check(1.0, "--runs 100000").unwrap_err().to_string();
        assert!(
            msg.contains("--runs 100000") && msg.contains("6.9 h") && msg.contains("--max-hours 1"),
            "{msg}"
        );
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let msg = e.check(bad, "--runs 1").unwrap_err().to_string();
            assert!(msg.contains("--max-hours"), "{msg}");
        }
    }
}
