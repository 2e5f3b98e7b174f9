//! Runs that several gate tests need, made once per test binary and shared: the analytic
//! models at their default settings on every case of the default fixture (audit, goldens,
//! verdicts and the CLI's expectations all use the same runs) and the committed reference
//! goldens. Each run is made the first time a test asks for it, so tests running in
//! parallel compute different runs at once.

use std::collections::HashMap;
use std::path::Path;
use std::sync::OnceLock;

use spinsat_compare::golden::reference_path;
use spinsat_newton_euler::{Model, Settings, simulate};
use spinsat_scenario::{Case, Scenario, Trajectory};

/// The default fixture.
pub(crate) fn paper() -> &'static Scenario {
    static S: OnceLock<Scenario> = OnceLock::new();
    S.get_or_init(Scenario::paper)
}

/// The committed goldens (fixtures/golden/).
pub(crate) fn golden_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/golden"))
}

type Slots = HashMap<(String, &'static str), OnceLock<Trajectory>>;

/// One slot per case of the default fixture and analytic model.
fn slots() -> &'static Slots {
    static SLOTS: OnceLock<Slots> = OnceLock::new();
    SLOTS.get_or_init(|| {
        let mut m = HashMap::new();
        for c in &paper().cases {
            for model in [Model::Coupled, Model::Paper, Model::FreeFlight] {
                m.insert((c.name.clone(), model.as_str()), OnceLock::new());
            }
        }
        m
    })
}

/// `model` on `case` of the default fixture at the default settings, made once.
pub(crate) fn analytic(case: &Case, model: Model) -> &'static Trajectory {
    let slot = slots()
        .get(&(case.name.clone(), model.as_str()))
        .unwrap_or_else(|| panic!("`{}` is not a case of the default fixture", case.name));
    slot.get_or_init(|| {
        simulate(paper(), case, model, &Settings::default())
            .unwrap_or_else(|e| panic!("{} {}: {e}", case.name, model.as_str()))
    })
}

/// The committed reference golden of `case`, read once.
pub(crate) fn reference_golden(case: &Case) -> &'static Trajectory {
    static GOLDENS: OnceLock<HashMap<String, OnceLock<Trajectory>>> = OnceLock::new();
    let all = GOLDENS.get_or_init(|| {
        paper()
            .cases
            .iter()
            .map(|c| (c.name.clone(), OnceLock::new()))
            .collect()
    });
    all.get(&case.name)
        .unwrap_or_else(|| panic!("`{}` is not a case of the default fixture", case.name))
        .get_or_init(|| {
            Trajectory::read_csv(reference_path(golden_dir(), case))
                .unwrap_or_else(|e| panic!("{e} (make it with `spinsat golden`)"))
        })
}

/// The files under `dir`, relative, sorted.
pub(crate) fn files_under(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if let Ok(rel) = p.strip_prefix(dir) {
                out.push(rel.display().to_string());
            }
        }
    }
    out.sort();
    out
}
