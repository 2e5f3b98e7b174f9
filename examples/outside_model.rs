//! How another crate holds its own model to spinsat's reference from its `cargo test`:
//! write the trajectory CSV (docs/format.md), read it back, and ask the gate for the
//! verdict against the reference goldens. Here the "outside models" are spinsat's own two
//! formulations run as separate programs would be: the published ("paper") equations,
//! which omit terms and must fail, and the exact ("coupled") model, which must pass.
//!
//!     cargo run --release --example outside_model

use spinsat_compare::gate::{Goldens, verdict};
use spinsat_newton_euler::{Model, Settings, simulate};
use spinsat_scenario::{Scenario, Trajectory};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Scenario::paper();
    let goldens = Goldens::in_dir(Goldens::repository_dir());
    let dir = tempfile::tempdir()?;
    let mut all_as_expected = true;
    for case_name in ["unfold-te0.01", "expand-te0.01"] {
        let case = scenario.case(case_name)?;
        for (model, expect_pass) in [(Model::Paper, false), (Model::Coupled, true)] {
            // The outside program writes its CSV …
            let path = dir
                .path()
                .join(format!("{case_name}.{}.csv", model.as_str()));
            simulate(&scenario, case, model, &Settings::default())?.write_csv(&path)?;
            // … and the test reads it and asks for the verdict.
            let theirs = Trajectory::read_csv(&path)?;
            let v = verdict(&scenario, case, model.as_str(), &theirs, &goldens)?;
            println!("{}", v.render_markdown());
            all_as_expected &= v.passed() == expect_pass;
        }
    }
    if all_as_expected {
        println!("as expected: the paper form fails, the coupled model passes");
        Ok(())
    } else {
        Err("a verdict was not the expected one".into())
    }
}
