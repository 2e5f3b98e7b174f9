//! The coupled analytic models against the independent rapier reference (Richardson
//! extrapolation of two first-order runs, default settings), on all four cases, and the
//! committed validation report against a fresh one. The runs are made once per test
//! binary and shared.
//!
//! Bars: model U — vector NRMSE of e_ω (the rate deviation from free flight, not the
//! 10 rad/s spin, which would hide errors), F_d and M_d ≤ 1e-5 (the bar is 1e-3;
//! the reference's own error is ~1e-7 here); model E — e_ω ≤ 1e-3, the impulse of every
//! tightening within 1 %, its peak within 5 % (the stop force is compared by impulse and
//! peak: a pulse shifted by a few µs makes pointwise NRMSE meaningless).

use std::path::Path;
use std::sync::OnceLock;

use spinsat::pipeline::{self, CaseResult};
use spinsat_compare::{self as compare, Loads};
use spinsat_rapier::ConvergenceTable;
use spinsat_scenario::{ModelKind, Scenario};

struct Runs {
    scenario: Scenario,
    results: Vec<CaseResult>,
    convergence: Vec<ConvergenceTable>,
}

fn runs() -> &'static Runs {
    static RUNS: OnceLock<Runs> = OnceLock::new();
    RUNS.get_or_init(|| {
        let scenario = Scenario::paper();
        let results = pipeline::run_all(&scenario, &|_, _| {}).expect("every model runs");
        let convergence = pipeline::convergence(&scenario).expect("the convergence study runs");
        Runs {
            scenario,
            results,
            convergence,
        }
    })
}

fn vector_nrmse(t: &compare::Table, q: &str) -> f64 {
    t.group(q)
        .and_then(|g| g.vector_nrmse)
        .expect("a non-zero reference")
}

#[test]
fn reference_coupled_unfold_matches_rapier() {
    let r = runs();
    for c in r
        .results
        .iter()
        .filter(|c| c.case.model == ModelKind::Unfold)
    {
        let s = &r.scenario;
        let e_w = compare::e_omega_nrmse(&c.coupled, &c.reference, &c.free_flight).unwrap();
        let lc = Loads::from_case(s, &c.case, &c.coupled).unwrap();
        let lr = Loads::from_case(s, &c.case, &c.reference).unwrap();
        let t = compare::disturbance_table_loads(&lc, &lr).unwrap();
        let (f, m) = (vector_nrmse(&t, "F_d"), vector_nrmse(&t, "M_d"));
        // Hinge angles and spin over the first second, pointwise.
        let (mut da, mut dw): (f64, f64) = (0.0, 0.0);
        for (a, b) in c
            .coupled
            .samples
            .iter()
            .zip(&c.reference.samples)
            .filter(|(a, _)| a.t_s <= 1.0)
        {
            assert!((a.t_s - b.t_s).abs() < 1e-12, "the two grids differ");
            dw = dw.max((a.bodies[0].w_rad_s - b.bodies[0].w_rad_s).norm());
            for (ha, hb) in a.hinges.iter().zip(&b.hinges) {
                da = da.max((ha.alpha_rad - hb.alpha_rad).abs());
            }
        }
        println!(
            "{}: NRMSE e_ω {e_w:.2e}, F_d {f:.2e}, M_d {m:.2e}; max |Δω0| {dw:.2e} rad/s, max |Δα| {da:.2e} rad (t ≤ 1 s)",
            c.case.name
        );
        assert!(
            e_w <= 1e-5 && f <= 1e-5 && m <= 1e-5,
            "{}: {e_w:e} {f:e} {m:e}",
            c.case.name
        );
        assert!(dw <= 1e-6 && da <= 1e-6, "{}: {dw:e} {da:e}", c.case.name);
    }
}

#[test]
fn reference_coupled_expand_matches_rapier() {
    let r = runs();
    for c in r
        .results
        .iter()
        .filter(|c| c.case.model == ModelKind::Expand)
    {
        let s = &r.scenario;
        let e_w = compare::e_omega_nrmse(&c.coupled, &c.reference, &c.free_flight).unwrap();
        let pc = compare::stop_pulses(s, &c.case, &c.coupled).unwrap();
        let pr = compare::stop_pulses(s, &c.case, &c.reference).unwrap();
        assert_eq!(
            pc.len(),
            pr.len(),
            "{}: {} tightenings vs {} in the reference",
            c.case.name,
            pc.len(),
            pr.len()
        );
        let (mut di, mut dp): (f64, f64) = (0.0, 0.0);
        for (a, b) in pc.iter().zip(&pr) {
            assert_eq!(a.ips, b.ips);
            dp = dp.max((a.peak_n - b.peak_n).abs() / b.peak_n);
            // A tie that never slackens has no pulse end: its impulse runs to the end of the
            // case in both, so it is compared over the same span too.
            di = di.max((a.impulse_n_s - b.impulse_n_s).abs() / b.impulse_n_s);
        }
        let lc = Loads::from_case(s, &c.case, &c.coupled).unwrap();
        let lr = Loads::from_case(s, &c.case, &c.reference).unwrap();
        let t = compare::disturbance_table_loads(&lc, &lr).unwrap();
        println!(
            "{}: NRMSE e_ω {e_w:.2e}; {} tightenings, impulses within {:.3} %, peaks within {:.3} %; F_d NRMSE {:.2e}, M_d NRMSE {:.2e} (pulse timing)",
            c.case.name,
            pc.len(),
            di * 100.0,
            dp * 100.0,
            vector_nrmse(&t, "F_d"),
            vector_nrmse(&t, "M_d")
        );
        assert!(
            pc.len() >= 6,
            "{}: only {} tightenings",
            c.case.name,
            pc.len()
        );
        assert!(e_w <= 1e-3, "{}: e_ω NRMSE {e_w:e}", c.case.name);
        assert!(
            di <= 0.01,
            "{}: impulse off by {:.3} %",
            c.case.name,
            di * 100.0
        );
        assert!(
            dp <= 0.05,
            "{}: peak off by {:.3} %",
            c.case.name,
            dp * 100.0
        );
    }
}

#[test]
fn reference_converges_at_first_order() {
    for t in &runs().convergence {
        let orders: Vec<f64> = t.rows.iter().filter_map(|r| r.order).collect();
        println!("{}: orders {orders:?}", t.case);
        assert!(!orders.is_empty());
        for o in orders {
            assert!((o - 1.0).abs() < 0.15, "{}: order {o}", t.case);
        }
    }
}

/// `reports/` holds the default run of `spinsat report`; a change to a model, the
/// comparison or the report makes it stale. Regenerate with `cargo run --release --
/// report`.
#[test]
fn report_in_the_repository_is_fresh() {
    let r = runs();
    let files = pipeline::report_files(
        &r.scenario,
        &r.results,
        &r.convergence,
        "embedded fixtures/paper.toml",
    )
    .unwrap();
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/reports"));
    let mut stale = Vec::new();
    for f in &files {
        match std::fs::read(dir.join(&f.path)) {
            Ok(bytes) if bytes == f.bytes => {}
            _ => stale.push(f.path.display().to_string()),
        }
    }
    let on_disk = walk(dir);
    let expected: Vec<String> = files.iter().map(|f| f.path.display().to_string()).collect();
    let extra: Vec<&String> = on_disk.iter().filter(|p| !expected.contains(p)).collect();
    assert!(
        stale.is_empty() && extra.is_empty(),
        "reports/ is stale (run `cargo run --release -- report`): differing {stale:?}, extra {extra:?}"
    );
}

fn walk(dir: &Path) -> Vec<String> {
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
    out
}
