//! Tests of the validation-report renderer (`spinsat_compare::report`) on small,
//! hand-built trajectories of the paper scenario (3 IPS): a model-U case whose packs
//! unfold exponentially after their releases, and a model-E case whose spheres move
//! outward until their ties tighten and stay taut. The numbers are plausible, not
//! dynamics; what is checked is the rendering: the same input gives the same bytes,
//! every figure the markdown links is rendered and every rendered figure is linked,
//! figures carry a title, axis labels with units and a legend, the claims table has one
//! row per claim of docs/physics.md §9, and nothing machine-specific (paths, the scenario's source)
//! leaks into the report.

use std::collections::BTreeSet;

use nalgebra::{UnitQuaternion, Vector3};
use spinsat_report::{CaseRuns, ReportError, ReportInput, render};
use spinsat_scenario::{BodyState, Case, HingeState, ModelKind, Sample, Scenario, Trajectory};

/// How a synthetic run differs from the exact one.
#[derive(Clone, Copy)]
struct Variant {
    /// Whether the IPS are released at all (false: free flight).
    released: bool,
    /// Fraction of the momentum-conserving spin drop the run shows.
    spin_drop: f64,
    /// Scale of the loads.
    load_scale: f64,
}

const COUPLED: Variant = Variant {
    released: true,
    spin_drop: 1.0,
    load_scale: 1.0,
};
const PAPER: Variant = Variant {
    released: true,
    spin_drop: 0.01,
    load_scale: 0.5,
};
const REFERENCE: Variant = Variant {
    released: true,
    spin_drop: 1.01,
    load_scale: 1.02,
};
const FREE_FLIGHT: Variant = Variant {
    released: false,
    spin_drop: 0.0,
    load_scale: 0.0,
};

fn state(r: Vector3<f64>, v: Vector3<f64>, q: UnitQuaternion<f64>, w: Vector3<f64>) -> BodyState {
    BodyState {
        r_m: r,
        v_m_s: v,
        q: *q.quaternion(),
        w_rad_s: w,
    }
}

fn times(end: f64, h: f64) -> Vec<f64> {
    let n = (end / h).round() as usize;
    (0..=n).map(|i| i as f64 * h).collect()
}

/// The satellite: spinning about x, the spin dropping by `drop` rad/s over ~0.05 s,
/// drifting slowly sideways.
fn satellite(t: f64, drop: f64) -> (BodyState, UnitQuaternion<f64>, Vector3<f64>) {
    let tau = 0.05;
    let wx = 10.0 - drop * (1.0 - (-t / tau).exp());
    let phase = 10.0 * t - drop * (t - tau * (1.0 - (-t / tau).exp()));
    let q0 = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), phase);
    let w0 = Vector3::new(wx, 0.03, 0.03);
    let r0 = Vector3::new(0.0, 1e-3 * drop * t * t, -5e-4 * drop * t * t);
    let v0 = Vector3::new(0.0, 2e-3 * drop * t, -1e-3 * drop * t);
    (state(r0, v0, q0, w0), q0, w0)
}

fn unfold_run(s: &Scenario, case: &Case, v: Variant, grid: &[f64]) -> Trajectory {
    let a0 = s.unfold.stowed_angle_rad;
    let ih = s.unfold_hinge_inertia_kg_m2();
    let tau = 0.05;
    let samples = grid
        .iter()
        .map(|&t| {
            let (sat, q0, w0) = satellite(t, 0.57 * v.spin_drop);
            let mut bodies = vec![sat];
            let mut hinges = Vec::new();
            let mut e_spring = 0.0;
            for k in 0..s.ips.count {
                let tk = case.release_time_s(k);
                let (a, ad) = if v.released && t >= tk {
                    let e = (-(t - tk) / tau).exp();
                    (a0 * e, -a0 * e / tau)
                } else {
                    (a0, 0.0)
                };
                let dq = Scenario::unfold_relative_attitude(a);
                let rho = s.unfold_pack_com_m(k, a);
                bodies.push(state(
                    sat.r_m + q0 * rho,
                    sat.v_m_s + q0 * w0.cross(&rho),
                    q0 * dq,
                    dq.inverse() * w0 + Vector3::new(ad, 0.0, 0.0),
                ));
                hinges.push(HingeState {
                    alpha_rad: a,
                    alpha_dot_rad_s: ad,
                });
                e_spring += 0.5 * ih * s.unfold.stiffness_per_s2 * a * a;
            }
            let l = v.load_scale;
            Sample {
                t_s: t,
                bodies,
                hinges,
                fd_n: Vector3::new(
                    0.1 * l,
                    100.0 * l * (30.0 * t).cos(),
                    -90.0 * l * (30.0 * t).sin(),
                ),
                md_n_m: Vector3::new(-40.0 * l * (-t / tau).exp(), 0.5 * l, -0.4 * l),
                e_spring_j: e_spring,
            }
        })
        .collect();
    Trajectory { samples }
}

fn expand_run(s: &Scenario, case: &Case, v: Variant, grid: &[f64]) -> Trajectory {
    let speed = 3.0;
    let taut = s.expand.tie_radius_m + s.expand.tie_length_m + 1e-4;
    let samples = grid
        .iter()
        .map(|&t| {
            let (sat, q0, w0) = satellite(t, 0.8 * v.spin_drop);
            let mut bodies = vec![sat];
            let mut fd = Vector3::zeros();
            for k in 0..s.ips.count {
                let tk = case.release_time_s(k);
                let e = s.ips.radial(k);
                let (radius, rate) = if v.released && t >= tk {
                    let free = s.expand.stowed_radius_m + speed * (t - tk);
                    if free < taut {
                        (free, speed)
                    } else {
                        (taut, 0.0)
                    }
                } else {
                    (s.expand.stowed_radius_m, 0.0)
                };
                let rho = e * radius;
                bodies.push(state(
                    sat.r_m + q0 * rho,
                    sat.v_m_s + q0 * (w0.cross(&rho) + e * rate),
                    q0,
                    w0,
                ));
                let pull = if radius >= taut { 1e4 } else { 50.0 };
                fd += e * (pull * v.load_scale);
            }
            Sample {
                t_s: t,
                bodies,
                hinges: Vec::new(),
                fd_n: fd,
                md_n_m: Vector3::new(-20.0, 0.3, 0.2) * v.load_scale,
                e_spring_j: 1.0,
            }
        })
        .collect();
    Trajectory { samples }
}

struct Runs {
    case: Case,
    runs: [Trajectory; 4],
}

fn runs(s: &Scenario, name: &str) -> Runs {
    let mut case = s.case(name).unwrap().clone();
    // The synthetic runs span a shorter horizon on a coarser grid: the case says so, as
    // the verdict's identity checks require.
    let (end_s, step_s) = match case.model {
        ModelKind::Unfold => (0.3, 0.01),
        ModelKind::Expand => (0.15, 0.0025),
    };
    case.end_s = end_s;
    case.output_step_s = step_s;
    let grid = times(end_s, step_s);
    let make = |v: Variant| match case.model {
        ModelKind::Unfold => unfold_run(s, &case, v, &grid),
        ModelKind::Expand => expand_run(s, &case, v, &grid),
    };
    let runs = [
        make(COUPLED),
        make(PAPER),
        make(FREE_FLIGHT),
        make(REFERENCE),
    ];
    Runs { case, runs }
}

fn input<'a>(s: &'a Scenario, all: &'a [Runs]) -> ReportInput<'a> {
    ReportInput {
        scenario: s,
        cases: all
            .iter()
            .map(|r| CaseRuns {
                case: &r.case,
                coupled: &r.runs[0],
                paper: &r.runs[1],
                free_flight: &r.runs[2],
                reference: &r.runs[3],
            })
            .collect(),
        convergence_md: "| step (s) | e_ω NRMSE |\n|---:|---:|\n| 1e-4 | 3e-3 |\n".into(),
        settings: vec![
            (
                "analytic integrator".into(),
                "Dormand–Prince 5(4), rtol 1e-12, atol 1e-13".into(),
            ),
            ("reference".into(), "rapier, dt 1e-4 s | Richardson".into()),
        ],
        versions: vec![("spinsat-compare".into(), "0.1.0".into())],
        fixture_label: "embedded fixtures/paper.toml".into(),
        flight: None,
    }
}

fn scenario_and_runs() -> (Scenario, Vec<Runs>) {
    let s = Scenario::paper();
    let all = vec![runs(&s, "unfold-te0.01"), runs(&s, "expand-te0.01")];
    (s, all)
}

fn markdown(files: &[spinsat_report::ReportFile]) -> String {
    assert_eq!(files[0].path.to_str(), Some("validation.md"));
    String::from_utf8(files[0].bytes.clone()).unwrap()
}

/// The relative paths of every image the markdown links, in order.
fn linked_images(md: &str) -> Vec<String> {
    md.match_indices("](")
        .filter(|(i, _)| {
            md[..*i]
                .rfind("![")
                .is_some_and(|j| !md[j..*i].contains('\n'))
        })
        .map(|(i, _)| {
            let rest = &md[i + 2..];
            rest[..rest.find(')').unwrap()].to_string()
        })
        .collect()
}

#[test]
fn render_is_deterministic() {
    let (s, all) = scenario_and_runs();
    let a = render(&input(&s, &all)).unwrap();
    let b = render(&input(&s, &all)).unwrap();
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.path, y.path);
        assert!(
            x.bytes == y.bytes,
            "{} differs between two renders",
            x.path.display()
        );
    }
}

#[test]
fn every_linked_figure_is_rendered_and_every_figure_linked() {
    let (s, all) = scenario_and_runs();
    let files = render(&input(&s, &all)).unwrap();
    let md = markdown(&files);
    let linked: Vec<String> = linked_images(&md);
    let rendered: Vec<String> = files[1..]
        .iter()
        .map(|f| f.path.to_str().unwrap().replace('\\', "/"))
        .collect();
    assert!(!linked.is_empty());
    // Same files, same order (the files follow the markdown).
    assert_eq!(linked, rendered);
    let unique: BTreeSet<&String> = rendered.iter().collect();
    assert_eq!(unique.len(), rendered.len(), "duplicate figure paths");
    for p in &rendered {
        assert!(p.starts_with("figures/") && p.ends_with(".svg"), "{p}");
    }
    // Per case: e_r, e_v, e_a, e_ω, F_d, M_d; model E also the pulse zoom.
    for what in ["e_r", "e_v", "e_a", "e_w", "f_d", "m_d"] {
        for case in ["unfold-te0.01", "expand-te0.01"] {
            let p = format!("figures/{case}-{what}.svg");
            assert!(rendered.contains(&p), "{p} missing");
        }
    }
    assert!(rendered.contains(&"figures/expand-te0.01-pulse.svg".to_string()));
    assert!(!rendered.contains(&"figures/unfold-te0.01-pulse.svg".to_string()));
    let total: usize = files.iter().map(|f| f.bytes.len()).sum();
    assert!(total < 2_000_000, "report is {total} bytes");
}

#[test]
fn figures_have_titles_axis_labels_and_legends() {
    let (s, all) = scenario_and_runs();
    let files = render(&input(&s, &all)).unwrap();
    let md = markdown(&files);
    for f in &files[1..] {
        let svg = String::from_utf8(f.bytes.clone()).unwrap();
        let name = f.path.to_str().unwrap().replace('\\', "/");
        assert!(svg.starts_with("<svg"), "{name}");
        // The title is the alt text the markdown gives it.
        let alt_start = md.find(&format!("]({name})")).unwrap();
        let alt = &md[md[..alt_start].rfind("![").unwrap() + 2..alt_start];
        assert!(svg.contains(alt), "{name}: title `{alt}` not in the SVG");
        for legend in ["coupled", "paper form", "reference"] {
            assert!(
                svg.contains(&format!(">\n{legend}\n<")),
                "{name}: legend `{legend}`"
            );
        }
        let time_axis = if name.ends_with("-pulse.svg") {
            "t − t_on (ms)"
        } else {
            "t (s)"
        };
        assert!(svg.contains(time_axis), "{name}: time axis label");
        let unit = match name.rsplit('-').next().unwrap() {
            "e_r.svg" => "m)",
            "e_v.svg" => "m/s)",
            "e_a.svg" => "deg)",
            "e_w.svg" => "rev/s)",
            "f_d.svg" => "N)",
            "m_d.svg" => "N·m)",
            _ => "N)",
        };
        assert!(svg.contains(unit), "{name}: unit `{unit}` in the y labels");
        assert!(!svg.contains("NaN") && !svg.contains("inf"), "{name}");
    }
}

#[test]
fn claims_table_has_a_row_per_claim() {
    let (s, all) = scenario_and_runs();
    let md = markdown(&render(&input(&s, &all)).unwrap());
    let section = &md[md.find("## 4. The paper's claims vs ours").unwrap()..];
    let section = &section[..section.find("## 5.").unwrap()];
    let rows = |case: &str| -> Vec<String> {
        section
            .lines()
            .filter(|l| l.starts_with(&format!("| `{case}` |")))
            .map(|l| l.split(" | ").nth(1).unwrap().to_string())
            .collect()
    };
    let u = [
        "deployment duration",
        "e_r",
        "e_v",
        "e_a",
        "e_ω",
        "F_d",
        "M_d",
        "impulse",
        "angular impulse",
    ];
    assert_eq!(rows("unfold-te0.01"), u);
    let e = [
        "deployment duration",
        "e_r",
        "e_v",
        "e_v at tightening",
        "e_a",
        "e_ω",
        "F_d",
        "F_d at tightening",
        "M_d",
        "impulse",
        "angular impulse",
    ];
    assert_eq!(rows("expand-te0.01"), e);
    // Every row: paper, coupled, paper form, reference and two verdicts.
    for l in section.lines().filter(|l| l.starts_with("| `")) {
        assert_eq!(l.matches(" | ").count(), 8, "{l}");
    }
    assert!(section.contains("~1e-2 m") && section.contains("≈ 0.59 s"));
    assert!(section.contains("What cannot hold at once"));
}

#[test]
fn report_states_definitions_tolerances_and_given_tables() {
    let (s, all) = scenario_and_runs();
    let md = markdown(&render(&input(&s, &all)).unwrap());
    for needle in [
        "## 1. Scenario",
        "J0 = diag(27, 49.625, 49.625) kg·m²",
        "I_h = J_xx + m_k·d² = 0.1670833 kg·m²",
        "| U deployed |",
        "| E stowed |",
        "minor",
        "B0 components",
        "N frame",
        "within 2 % of α0",
        "every stop tie stays taut",
        "Stop pulses",
        "max|H − H(0)| / |H(0)| ≤ 1e-12",
        "max|H − H(0)| / |H(0)| ≤ 1e-5",
        "expected",
        "| 1e-4 | 3e-3 |",
        "rapier, dt 1e-4 s \\| Richardson",
        "| spinsat-compare | 0.1.0 |",
        "embedded fixtures/paper.toml",
    ] {
        assert!(md.contains(needle), "`{needle}` not in the report");
    }
    // Nothing machine-specific: no absolute path, not the scenario's own source string.
    assert!(!md.contains(&s.source), "the scenario source leaks");
    for bad in ["/tmp/", "/home/", "/work/", "C:\\"] {
        assert!(!md.contains(bad), "`{bad}` in the report");
    }
}

#[test]
fn bad_input_is_refused() {
    let (s, all) = scenario_and_runs();
    let mut empty = input(&s, &all);
    empty.cases.clear();
    assert!(matches!(render(&empty), Err(ReportError::Input(_))));
    let mut twice = input(&s, &all);
    twice.cases.push(twice.cases[0]);
    assert!(matches!(render(&twice), Err(ReportError::Input(_))));
    // A reference that does not overlap the free flight in time is named in the error.
    let late = Trajectory {
        samples: all[0].runs[3]
            .samples
            .iter()
            .map(|x| Sample {
                t_s: x.t_s + 10.0,
                ..x.clone()
            })
            .collect(),
    };
    let mut shifted = input(&s, &all);
    shifted.cases[0].reference = &late;
    let err = render(&shifted).unwrap_err();
    assert!(
        err.to_string().contains("unfold-te0.01") && err.to_string().contains("reference"),
        "{err}"
    );
}
