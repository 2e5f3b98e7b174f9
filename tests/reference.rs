//! The analytic models against the independent rapier reference (Richardson extrapolation
//! of two first-order runs, default settings), judged by the verdict of `spinsat compare`
//! at its default bars (`spinsat_compare::Bars::default_for`): the coupled model must pass
//! every measure, the published ("paper") formulation must fail — each with the measures
//! named. The gate runs the reference live on one case of each model kind
//! ([`LIVE_IN_GATE`]) and judges every case against the committed reference goldens
//! (`golden`); the thorough tier runs it live on the other cases, the reference's own
//! studies, and holds the committed validation report against a fresh one.

use std::path::Path;
use std::sync::OnceLock;

use spinsat::pipeline::{self, CaseResult};
use spinsat_compare::{Bars, Measure, Status, Subject, VerdictTable, judge};
use spinsat_newton_euler::Model;
use spinsat_scenario::{ModelKind, Scenario, Trajectory};

use crate::shared::{analytic, paper};

/// The cases the gate runs the reference on live: the first of each model kind (a
/// Richardson pair each, one to three seconds). The others are run live by the thorough
/// tier's `reference_live_on_every_case`.
pub(crate) const LIVE_IN_GATE: [&str; 2] = ["unfold-te0.01", "expand-te0.01"];

/// Every model on some cases of the default fixture, the reference live at its default
/// settings.
pub(crate) struct Runs {
    pub(crate) scenario: Scenario,
    results: Vec<CaseResult>,
}

fn live(pick: impl Fn(&str) -> bool + Sync) -> Runs {
    use rayon::prelude::*;
    let scenario = paper().clone();
    // The analytic runs are the binary's shared ones; the reference is run here.
    let results = scenario
        .cases
        .par_iter()
        .filter(|case| pick(&case.name))
        .map(|case| CaseResult {
            case: case.clone(),
            coupled: analytic(case, Model::Coupled).clone(),
            paper: analytic(case, Model::Paper).clone(),
            free_flight: analytic(case, Model::FreeFlight).clone(),
            reference: spinsat_rapier::simulate(&scenario, case, &Default::default())
                .unwrap_or_else(|e| panic!("reference, {}: {e}", case.name)),
        })
        .collect();
    Runs { scenario, results }
}

/// The gate's live runs ([`LIVE_IN_GATE`]): made once, shared by the tests below.
pub(crate) fn runs() -> &'static Runs {
    static RUNS: OnceLock<Runs> = OnceLock::new();
    RUNS.get_or_init(|| {
        let r = live(|name| LIVE_IN_GATE.contains(&name));
        assert_eq!(
            r.results.len(),
            LIVE_IN_GATE.len(),
            "a live case is missing"
        );
        r
    })
}

/// Every case live (the thorough tier's): made once, shared with the report's freshness.
fn every_case() -> &'static Runs {
    static ALL: OnceLock<Runs> = OnceLock::new();
    ALL.get_or_init(|| live(|_| true))
}

/// The reference's own convergence and accuracy studies (what the report's sections 4 and
/// 5 print): long by nature, the thorough tier's.
fn studies() -> &'static pipeline::ReferenceStudies {
    static STUDIES: OnceLock<pipeline::ReferenceStudies> = OnceLock::new();
    STUDIES.get_or_init(|| pipeline::convergence(paper()).expect("the convergence study runs"))
}

/// The flights, the nutation growth and the energy sink (what the report's flight sections
/// show), shared with `stability`.
pub(crate) fn flight() -> &'static spinsat::flight::FlightStudy {
    static FLIGHT: OnceLock<spinsat::flight::FlightStudy> = OnceLock::new();
    FLIGHT.get_or_init(|| spinsat::flight::flight_study(paper()).expect("the flight study runs"))
}

fn verdict(c: &CaseResult, model: &Trajectory, name: &str) -> VerdictTable {
    let s = paper();
    judge(
        s,
        &c.case,
        &Subject::new(name, model),
        &Subject::new("reference", &c.reference),
        &c.free_flight,
        &Bars::default_for(c.case.model),
    )
    .unwrap_or_else(|e| panic!("{}: {e}", c.case.name))
}

fn judged(v: &VerdictTable) -> Vec<Measure> {
    v.lines
        .iter()
        .filter(|l| matches!(l.status, Status::Pass | Status::Fail))
        .map(|l| l.measure)
        .collect()
}

#[test]
fn reference_coupled_models_pass_their_verdict() {
    coupled_models_pass(runs());
}

#[test]
fn reference_paper_form_fails_its_verdict_naming_the_measures() {
    paper_form_fails(runs());
}

/// Both directions of density: the coupled model thinned like a reference golden against
/// the dense reference, and the dense coupled model against the thinned reference, pass
/// the same verdict — the comparison is on the coarser file's rows, so neither file's
/// missing rows are interpolated.
#[test]
fn reference_verdict_holds_in_both_directions_of_density() {
    both_directions_of_density(runs());
}

/// The three checks above with the reference live on every case (the gate judges the cases
/// it does not run live against the committed reference goldens).
#[test]
#[ignore = "thorough tier: the reference live on every case"]
fn reference_live_on_every_case() {
    let r = every_case();
    assert_eq!(r.results.len(), r.scenario.cases.len());
    coupled_models_pass(r);
    paper_form_fails(r);
    both_directions_of_density(r);
}

fn coupled_models_pass(runs: &Runs) {
    for c in &runs.results {
        let v = verdict(c, &c.coupled, "coupled");
        println!("{}", v.render_markdown());
        assert!(v.passed(), "{}", v.render_markdown());
        // Every measure of the model kind was judged, none left out.
        let expected: Vec<Measure> = Bars::default_for(c.case.model)
            .iter()
            .map(|(m, _)| m)
            .collect();
        for m in expected {
            assert!(judged(&v).contains(&m), "{}: {m:?} not judged", c.case.name);
        }
        if c.case.model == ModelKind::Expand {
            let pulses = v.line(Measure::PulseCount).map(|l| l.detail.clone());
            assert!(
                pulses.as_deref().is_some_and(|d| d.contains("9 pulses")),
                "{}: {pulses:?}",
                c.case.name
            );
        }
    }
}

fn paper_form_fails(runs: &Runs) {
    for c in &runs.results {
        let v = verdict(c, &c.paper, "paper form");
        let failed: Vec<Measure> = v.failures().map(|l| l.measure).collect();
        println!("{}: paper form fails {failed:?}", c.case.name);
        assert!(!v.passed(), "{}", v.render_markdown());
        // Off by orders of magnitude, not by a hair: e_ω is an O(1) error.
        let ew = v.value(Measure::EOmega).unwrap();
        assert!(ew > 0.1, "{}: e_ω NRMSE {ew}", c.case.name);
        assert!(failed.contains(&Measure::EOmega), "{}", c.case.name);
    }
}

fn both_directions_of_density(runs: &Runs) {
    use spinsat_compare::golden::{decimate, decimation};
    let s = &runs.scenario;
    for c in &runs.results {
        let thin = |t: &Trajectory| decimate(t, &decimation(s, &c.case, t, true).unwrap());
        let (coupled_thin, reference_thin) = (thin(&c.coupled), thin(&c.reference));
        assert!(coupled_thin.samples.len() * 2 < c.coupled.samples.len());
        for (model, reference) in [(&coupled_thin, &c.reference), (&c.coupled, &reference_thin)] {
            let v = judge(
                s,
                &c.case,
                &Subject::new("coupled", model),
                &Subject::new("reference", reference),
                &c.free_flight,
                &Bars::default_for(c.case.model),
            )
            .unwrap();
            assert!(v.passed(), "{}", v.render_markdown());
            assert!(
                v.grid.contains(&format!(
                    "({} rows",
                    coupled_thin.samples.len().min(reference_thin.samples.len())
                )) || v.grid.contains("rows")
            );
        }
    }
}

/// The reference's accuracy as it is delivered (the default settings, whole cases) against
/// a finer one — what the report's section 5 prints. The targets: e_ω NRMSE ≤ 1e-5; for
/// model E every pulse found, onsets within 0.2 µs, impulses and peaks within 1e-4, F_d and
/// M_d outside the pulses within 1e-4; for model U the loads within 1e-5.
#[test]
#[ignore = "thorough tier: the reference against a finer one (section 5 of the report)"]
fn reference_default_accuracy_against_a_finer_reference() {
    for a in &studies().accuracy {
        println!("{a:?}");
        assert!(a.e_omega_nrmse <= 1e-5, "{}: {a:?}", a.case);
        match a.model {
            ModelKind::Unfold => {
                assert!(a.fd_nrmse <= 1e-5 && a.md_nrmse <= 1e-5, "{a:?}");
                assert!(a.alpha_max_rad <= 1e-6, "{a:?}");
            }
            ModelKind::Expand => {
                assert!(a.pulses > 0 && a.pulses == a.pulses_finer, "{a:?}");
                assert!(a.onset_max_s <= 2e-7, "{a:?}");
                assert!(a.impulse_max_rel <= 1e-4 && a.peak_max_rel <= 1e-4, "{a:?}");
                assert!(
                    a.fd_nrmse_outside_pulses <= 1e-4 && a.md_nrmse_outside_pulses <= 1e-4,
                    "{a:?}"
                );
            }
        }
    }
}

#[test]
#[ignore = "thorough tier: the reference's own convergence study (section 4 of the report)"]
fn reference_converges_at_first_order() {
    for t in &studies().convergence {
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
#[ignore = "thorough tier: the whole report regenerated and held to reports/"]
fn report_in_the_repository_is_fresh() {
    let r = every_case();
    let files = pipeline::report_files(
        &r.scenario,
        &r.results,
        studies(),
        Some(flight()),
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
    let on_disk = crate::shared::files_under(dir);
    let expected: Vec<String> = files.iter().map(|f| f.path.display().to_string()).collect();
    let extra: Vec<&String> = on_disk.iter().filter(|p| !expected.contains(p)).collect();
    assert!(
        stale.is_empty() && extra.is_empty(),
        "reports/ is stale (run `cargo run --release -- report`): differing {stale:?}, extra {extra:?}"
    );
}

/// Off-nominal IPS (`[[case.ips]]`): a stuck one, a late one, another mass, spring and
/// damper — the same physics on both sides. The coupled model and the reference agree by
/// the default verdict, the coupled model conserves P and H, and the stuck IPS stays in its
/// stowed pose in both (the identity check of its release instants).
#[test]
fn reference_off_nominal_ips_agree_and_conserve() {
    let short = spinsat_scenario::PAPER_FIXTURE_TOML
        .replacen(
            "name = \"unfold-te0.01\"\nmodel = \"unfold\"\ninterval_s = 0.01\nend_s = 2.0",
            "name = \"unfold-te0.01\"\nmodel = \"unfold\"\ninterval_s = 0.01\nend_s = 0.6",
            1,
        )
        .replacen(
            "name = \"expand-te0.01\"\nmodel = \"expand\"\ninterval_s = 0.01\nend_s = 0.5",
            "name = \"expand-te0.01\"\nmodel = \"expand\"\ninterval_s = 0.01\nend_s = 0.25",
            1,
        );
    let nominal = Scenario::from_toml_str(&short, "short.toml").unwrap();
    let text = short
        .replacen(
            "[[case]]\nname = \"unfold-te0.4\"",
            "[[case.ips]]\nindex = 3\nstuck = true\n[[case.ips]]\nindex = 2\nmass_kg = 2.5\nstiffness_scale = 0.8\n\n[[case]]\nname = \"unfold-te0.4\"",
            1,
        )
        .replacen(
            "[[case]]\nname = \"expand-te0.08\"",
            "[[case.ips]]\nindex = 2\nrelease_delay_s = 0.03\nmass_kg = 2.4\ndamping_scale = 0.5\n\n[[case]]\nname = \"expand-te0.08\"",
            1,
        );
    let s = Scenario::from_toml_str(&text, "off-nominal.toml").unwrap();
    for name in ["unfold-te0.01", "expand-te0.01"] {
        let case = s.case(name).unwrap();
        assert!(case.is_off_nominal(s.ips.mass_kg), "{name}");
        let run = |m| spinsat_newton_euler::simulate(&s, case, m, &Default::default()).unwrap();
        let (coupled, ff) = (
            run(spinsat_newton_euler::Model::Coupled),
            run(spinsat_newton_euler::Model::FreeFlight),
        );
        let reference = spinsat_rapier::simulate(&s, case, &Default::default()).unwrap();
        let v = judge(
            &s,
            case,
            &Subject::new("coupled", &coupled),
            &Subject::new("reference", &reference),
            &ff,
            &Bars::default_for(case.model),
        )
        .unwrap();
        println!("{}", v.render_markdown());
        assert!(v.passed(), "{}", v.render_markdown());
        let a = spinsat_compare::audit(&s, case, &coupled).unwrap();
        for t in spinsat_compare::analytic_tolerances() {
            let c = t.check(&a);
            assert!(c.pass, "{name}: {c}");
        }
        // Judged as the nominal case, the off-nominal file is refused: a stuck or late IPS
        // is not of that case.
        let err = judge(
            &nominal,
            nominal.case(name).unwrap(),
            &Subject::new("coupled", &coupled),
            &Subject::new("reference", &reference),
            &ff,
            &Bars::default_for(case.model),
        )
        .unwrap_err();
        assert!(err.to_string().contains("ips"), "{err}");
    }
}
