//! The cache of the report's reference runs: the reference's own studies (sections 4 and 5:
//! the convergence study and the default reference against a finer one, about half of the
//! report's work) and the reference run of every case (another third). They are the slowest
//! parts of `spinsat report` and the ones that change least.
//!
//! An entry is keyed by everything its result depends on: the scenario as parsed (every
//! field of the fixture, overrides applied), the step sizes and reference settings of the
//! studies, and the code — the running binary itself, hashed whole, so any change to any
//! crate (or to a dependency's version) is a miss. The key is 128 bits of xxHash64 (two
//! seeds). Entries are TOML files written atomically; an unreadable, foreign or damaged
//! entry is a miss, never an error, and a failure to store one is reported and ignored.
//! The report is byte for byte the same from the cache or computed (a gate test holds it).

use std::hash::Hasher;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use spinsat_rapier::{ConvergenceTable, ReferenceAccuracy, ReferenceSettings};
use spinsat_scenario::{Case, ModelKind, Scenario, Trajectory};

use crate::pipeline::{ReferenceStudies, convergence_steps};

/// The environment variable naming the cache folder.
pub const CACHE_DIR_VAR: &str = "SPINSAT_CACHE_DIR";

/// Where entries live: `$SPINSAT_CACHE_DIR`, else `$XDG_CACHE_HOME/spinsat`, else
/// `$HOME/.cache/spinsat`; `None` if none of them is set.
pub fn default_dir() -> Option<PathBuf> {
    let var = |k: &str| {
        std::env::var_os(k)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    var(CACHE_DIR_VAR)
        .or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("spinsat")))
        .or_else(|| var("HOME").map(|d| d.join(".cache").join("spinsat")))
}

/// 128 bits of xxHash64 (seeds 0 and 1) of the running binary and `parts`, as hex; `None`
/// if the binary cannot be read.
fn key(parts: &[String]) -> Option<String> {
    let exe = std::fs::read(std::env::current_exe().ok()?).ok()?;
    let hash = |seed: u64| {
        let mut h = twox_hash::XxHash64::with_seed(seed);
        h.write(&exe);
        for p in parts {
            h.write_u64(p.len() as u64);
            h.write(p.as_bytes());
        }
        h.finish()
    };
    Some(format!("{:016x}{:016x}", hash(0), hash(1)))
}

#[derive(Serialize, Deserialize)]
struct Entry {
    key: String,
    convergence: Vec<ConvergenceTable>,
    accuracy: Vec<ReferenceAccuracy>,
}

/// What [`reference_studies`] did, for the user.
pub enum Outcome {
    /// Read from this entry.
    Hit(PathBuf),
    /// Computed and stored in this entry.
    Stored(PathBuf),
    /// Computed; not stored (no cache folder, or `--no-cache`), or storing failed (why).
    Computed(Option<String>),
}

/// The key of `scenario`'s reference studies.
fn studies_key(scenario: &Scenario) -> Option<String> {
    key(&[
        "reference studies v1".into(),
        format!("{scenario:?}"),
        format!(
            "{:?} {:?}",
            convergence_steps(ModelKind::Unfold),
            convergence_steps(ModelKind::Expand)
        ),
        format!("{:?}", ReferenceSettings::default()),
        format!("{:?}", spinsat_rapier::finer_settings()),
    ])
}

/// The reference studies of `scenario` ([`crate::pipeline::convergence`]), from the cache in
/// `dir` when an entry of the same key is there, else computed (and stored in `dir`).
pub fn reference_studies(
    scenario: &Scenario,
    dir: Option<&Path>,
) -> anyhow::Result<(ReferenceStudies, Outcome)> {
    let found = dir.and_then(|d| studies_key(scenario).map(|k| (d, k)));
    if let Some((d, k)) = &found {
        let path = d.join(format!("reference-studies-{k}.toml"));
        if let Some(e) = std::fs::read_to_string(&path)
            .ok()
            .and_then(|t| toml::from_str::<Entry>(&t).ok())
            .filter(|e| &e.key == k)
        {
            let studies = ReferenceStudies {
                convergence: e.convergence,
                accuracy: e.accuracy,
            };
            return Ok((studies, Outcome::Hit(path)));
        }
    }
    let studies = crate::pipeline::convergence(scenario)?;
    let Some((d, k)) = found else {
        return Ok((studies, Outcome::Computed(None)));
    };
    let path = d.join(format!("reference-studies-{k}.toml"));
    let entry = Entry {
        key: k,
        convergence: studies.convergence.clone(),
        accuracy: studies.accuracy.clone(),
    };
    let stored = toml::to_string(&entry)
        .map_err(|e| e.to_string())
        .and_then(|text| {
            std::fs::create_dir_all(d).map_err(|e| format!("creating {}: {e}", d.display()))?;
            spinsat_scenario::io::write_atomic(&path, text.as_bytes())
                .map_err(|e| format!("writing {}: {e}", path.display()))
        });
    let outcome = match stored {
        Ok(()) => Outcome::Stored(path),
        Err(why) => Outcome::Computed(Some(why)),
    };
    Ok((studies, outcome))
}

/// The key of `case`'s reference run at the default settings.
fn case_key(scenario: &Scenario, case: &Case) -> Option<String> {
    key(&[
        "reference case v1".into(),
        format!("{scenario:?}"),
        format!("{case:?}"),
        format!("{:?}", ReferenceSettings::default()),
    ])
}

/// The reference run of `case` at the default settings, from the cache in `dir` when an
/// entry of the same key is there (a trajectory CSV: its numbers are written as the
/// shortest decimals that read back to the same `f64`, so a hit is the computed run bit
/// for bit), else `compute`d (and stored in `dir`).
pub fn reference_case(
    scenario: &Scenario,
    case: &Case,
    dir: Option<&Path>,
    compute: impl FnOnce() -> anyhow::Result<Trajectory>,
) -> anyhow::Result<(Trajectory, Outcome)> {
    let found = dir.and_then(|d| case_key(scenario, case).map(|k| (d, k)));
    let path = found
        .as_ref()
        .map(|(d, k)| d.join(format!("reference-{}-{k}.csv", case.name)));
    if let Some(p) = &path
        && let Ok(t) = Trajectory::read_csv(p)
    {
        return Ok((t, Outcome::Hit(p.clone())));
    }
    let t = compute()?;
    let (Some((d, _)), Some(p)) = (found, path) else {
        return Ok((t, Outcome::Computed(None)));
    };
    let stored = std::fs::create_dir_all(d)
        .map_err(|e| format!("creating {}: {e}", d.display()))
        .and_then(|()| t.write_csv(&p).map_err(|e| e.to_string()));
    let outcome = match stored {
        Ok(()) => Outcome::Stored(p),
        Err(why) => Outcome::Computed(Some(why)),
    };
    Ok((t, outcome))
}
