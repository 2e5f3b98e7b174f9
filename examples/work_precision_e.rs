//! Work–precision of model E's two integrators: Dormand–Prince 5(4) (explicit, inertial
//! coordinates) and Radau IIA 5 (implicit, the satellite's frame), rtol 1e-5 … 1e-12, on
//! expand-te0.01, expand-te0.08, flight-expand (its first 12 s: covers, deployment, and
//! ten seconds of flight) and the energy-sink fixture's case (its first 5 s).
//!
//! Both methods' steps are at most 5 ms.
//!
//! Every run is judged as the verdict judges (`spinsat_compare::judge`, or `judge_flight`
//! for the flight) against a tight solution — Dormand–Prince at rtol 1e-13, the method
//! whose results the harness has always been checked with — and audited for ΔH. Radau at
//! rtol 1e-13 against that tight solution is shown as the floor the comparison can see.
//! Cost is wall time per simulated second (one run, so noisy: the machines are shared)
//! and derivative evaluations (Jacobians included), which do not depend on the machine.
//!
//! `cargo run --release --example work_precision_e` writes docs/work-precision.md (the table)
//! and docs/work-precision.svg (the figure); `-- --quick` runs rtol 1e-6, 1e-9, 1e-12 only
//! and writes nothing.

use std::time::Instant;

use anyhow::{Context, Result};
use plotters::prelude::*;
use spinsat_compare::{
    Bars, FlightSubject, Measure, Subject, VerdictTable, audit, audit_flight, judge, judge_flight,
};
use spinsat_newton_euler::{Model, Settings, simulate, simulate_flight, simulate_with_stats};
use spinsat_scenario::{Case, FlightTrajectory, Scenario, Trajectory};

/// One problem of the study.
struct Problem {
    label: &'static str,
    scenario: Scenario,
    case: Case,
}

/// One run, judged.
struct Row {
    method: &'static str,
    rtol: f64,
    ms_per_s: f64,
    evals: usize,
    steps: usize,
    e_omega: Option<f64>,
    onset_s: Option<f64>,
    impulse: Option<f64>,
    peak: Option<f64>,
    dh_rel: f64,
    note: String,
}

enum Run {
    Case(Trajectory),
    Flight(FlightTrajectory),
}

impl Run {
    fn trajectory(&self) -> &Trajectory {
        match self {
            Run::Case(t) => t,
            Run::Flight(f) => &f.trajectory,
        }
    }
}

fn problems() -> Result<Vec<Problem>> {
    let paper = Scenario::paper();
    let sink = Scenario::from_toml_str(spinsat::flight::ENERGY_SINK_TOML, "energy-sink.toml")?;
    let with_end = |s: &Scenario, name: &str, end: Option<f64>| -> Result<Case> {
        let mut c = s.case(name)?.clone();
        if let Some(end) = end {
            c.end_s = end;
        }
        Ok(c)
    };
    Ok(vec![
        Problem {
            label: "expand-te0.01",
            case: with_end(&paper, "expand-te0.01", None)?,
            scenario: paper.clone(),
        },
        Problem {
            label: "expand-te0.08",
            case: with_end(&paper, "expand-te0.08", None)?,
            scenario: paper.clone(),
        },
        Problem {
            label: "flight-expand, 12 s",
            case: with_end(&paper, "flight-expand", Some(12.0))?,
            scenario: paper.clone(),
        },
        Problem {
            label: "energy sink, 5 s",
            case: with_end(&sink, "sink", Some(5.0))?,
            scenario: sink,
        },
    ])
}

fn run(p: &Problem, settings: &Settings) -> Result<(Run, f64, usize, usize)> {
    let start = Instant::now();
    let (run, stats) = if p.case.is_flight() {
        let f = simulate_flight(&p.scenario, &p.case, Model::Coupled, settings)?;
        (Run::Flight(f.flight), f.stats)
    } else {
        let (t, s) = simulate_with_stats(&p.scenario, &p.case, Model::Coupled, settings)?;
        (Run::Case(t), s)
    };
    let wall = start.elapsed().as_secs_f64();
    Ok((run, wall * 1e3 / p.case.end_s, stats.evals, stats.steps))
}

fn verdict(p: &Problem, subject: &Run, tight: &Run, free: &Trajectory) -> Result<VerdictTable> {
    let kind = p.case.model;
    Ok(match (subject, tight) {
        (Run::Flight(s), Run::Flight(t)) => judge_flight(
            &p.scenario,
            &p.case,
            &FlightSubject::new("subject", s),
            &FlightSubject::new("tight", t),
            free,
            &Bars::default_for_flight(kind),
        )?,
        _ => judge(
            &p.scenario,
            &p.case,
            &Subject::new("subject", subject.trajectory()),
            &Subject::new("tight", tight.trajectory()),
            free,
            &Bars::default_for(kind),
        )?,
    })
}

fn study(p: &Problem, rtols: &[f64]) -> Result<Vec<Row>> {
    eprintln!(
        "{}: the tight solution (Dormand–Prince, rtol 1e-13)…",
        p.label
    );
    let (tight, ..) = run(p, &Settings::adaptive(1e-13, 1e-14))?;
    let free = simulate(
        &p.scenario,
        &p.case,
        Model::FreeFlight,
        &Settings::default(),
    )?;
    let mut rows = Vec::new();
    let mut settings: Vec<(&'static str, f64, Settings)> = Vec::new();
    for &r in rtols {
        settings.push(("Dormand–Prince", r, Settings::adaptive(r, r / 10.0)));
    }
    for &r in rtols.iter().chain([1e-13].iter()) {
        settings.push(("Radau IIA", r, Settings::implicit(r, r / 10.0)));
    }

    for (method, rtol, set) in settings {
        eprintln!("{}: {method} rtol {rtol:e}", p.label);
        let (sub, ms_per_s, evals, steps) = run(p, &set)?;
        // ΔH: of the whole run, or for a flight the largest of its stages' (the covers
        // that leave take their share; docs/physics.md §11).
        let dh_rel = match &sub {
            Run::Flight(f) => audit_flight(&p.scenario, &p.case, f)?
                .stages
                .iter()
                .map(|s| s.angular_momentum_drift_rel)
                .fold(0.0, f64::max),
            Run::Case(t) => {
                let a = audit(&p.scenario, &p.case, t)?;
                a.max_dh_n_m_s / a.h0_n_m_s.norm()
            }
        };
        let (v, note) = match verdict(p, &sub, &tight, &free) {
            Ok(v) => (Some(v), String::new()),
            Err(e) => (None, format!("cannot judge: {e}")),
        };
        let value = |m: Measure| v.as_ref().and_then(|v| v.value(m));
        rows.push(Row {
            method,
            rtol,
            ms_per_s,
            evals,
            steps,
            e_omega: value(Measure::EOmega),
            onset_s: value(Measure::PulseOnset),
            impulse: value(Measure::PulseImpulse),
            peak: value(Measure::PulsePeak),
            dh_rel,
            note,
        });
    }
    Ok(rows)
}

fn sci(x: Option<f64>) -> String {
    match x {
        Some(0.0) => "0".into(),
        Some(v) => format!("{v:.2e}").replace("e0", ""),
        None => "–".into(),
    }
}

/// Both methods at rtol 1e-12, side by side, with the ratios of their costs.
fn summary(results: &[(Problem, Vec<Row>)]) -> String {
    let mut md = String::from(
        "## At rtol 1e-12\n\n| problem | method | ms per simulated s | evaluations | e_ω NRMSE | pulse onset, s | pulse impulse | ΔH / ‖H0‖ |\n|---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for (p, rows) in results {
        let at = |m: &str| rows.iter().find(|r| r.method == m && r.rtol == 1e-12);
        let (Some(e), Some(i)) = (at("Dormand–Prince"), at("Radau IIA")) else {
            continue;
        };
        for r in [e, i] {
            md += &format!(
                "| {} | {} | {:.1} | {} | {} | {} | {} | {} |\n",
                p.label,
                r.method,
                r.ms_per_s,
                r.evals,
                sci(r.e_omega),
                sci(r.onset_s),
                sci(r.impulse),
                sci(Some(r.dh_rel))
            );
        }
        md += &format!(
            "| {} | Dormand–Prince / Radau IIA | {:.1}× | {:.1}× | | | | |\n",
            p.label,
            e.ms_per_s / i.ms_per_s,
            e.evals as f64 / i.evals as f64
        );
    }
    md + "\n"
}

fn table(p: &Problem, rows: &[Row]) -> String {
    let mut md = format!(
        "### {} ({} s)\n\n| method | rtol | ms per simulated s | evaluations | steps | e_ω NRMSE | pulse onset, s | pulse impulse | pulse peak | ΔH / ‖H0‖ |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        p.label, p.case.end_s
    );
    for r in rows {
        md += &format!(
            "| {} | {:e} | {:.1} | {} | {} | {} | {} | {} | {} | {} |{}\n",
            r.method,
            r.rtol,
            r.ms_per_s,
            r.evals,
            r.steps,
            sci(r.e_omega),
            sci(r.onset_s),
            sci(r.impulse),
            sci(r.peak),
            sci(Some(r.dh_rel)),
            if r.note.is_empty() {
                String::new()
            } else {
                format!(" {}", r.note)
            }
        );
    }
    md + "\n"
}

/// Error (e_ω NRMSE against the tight solution) against cost (ms per simulated second),
/// one panel per problem, log–log.
fn figure(results: &[(Problem, Vec<Row>)], path: &str) -> Result<()> {
    let root = SVGBackend::new(path, (1100, 820)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((2, 2));
    for (area, (p, rows)) in panels.iter().zip(results) {
        let pts = |m: &str| -> Vec<(f64, f64)> {
            rows.iter()
                .filter(|r| r.method == m)
                .filter_map(|r| r.e_omega.filter(|e| *e > 0.0).map(|e| (r.ms_per_s, e)))
                .collect()
        };
        let all: Vec<(f64, f64)> = pts("Dormand–Prince")
            .into_iter()
            .chain(pts("Radau IIA"))
            .collect();
        if all.is_empty() {
            continue;
        }
        let (x0, x1) = all
            .iter()
            .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.0), a.1.max(p.0)));
        let (y0, y1) = all
            .iter()
            .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.1), a.1.max(p.1)));
        let mut chart = ChartBuilder::on(area)
            .caption(p.label, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(
                (x0 / 1.5..x1 * 1.5).log_scale(),
                (y0 / 3.0..y1 * 3.0).log_scale(),
            )?;
        chart
            .configure_mesh()
            .x_labels(6)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .x_desc("wall time per simulated second, ms")
            .y_desc("e_ω NRMSE against the tight solution")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()?;
        for (m, color) in [("Dormand–Prince", RED), ("Radau IIA", BLUE)] {
            let s = pts(m);
            chart
                .draw_series(LineSeries::new(s.clone(), color.stroke_width(2)))?
                .label(m)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color));
            chart.draw_series(
                s.iter()
                    .map(|&(x, y)| Circle::new((x, y), 3, color.filled())),
            )?;
        }
        chart
            .configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

fn main() -> Result<()> {
    let quick = std::env::args().any(|a| a == "--quick");
    let rtols: Vec<f64> = if quick {
        vec![1e-6, 1e-9, 1e-12]
    } else {
        (5..=12).map(|e| 10f64.powi(-e)).collect()
    };
    let mut results = Vec::new();
    for p in problems()? {
        let rows = study(&p, &rtols)?;
        print!("{}", table(&p, &rows));
        results.push((p, rows));
    }
    if quick {
        return Ok(());
    }
    let mut md = String::from(
        "# Work–precision of model E's integrators\n\n\
         Generated by `cargo run --release --example work_precision_e` (examples/work_precision_e.rs); \
         the figure is work-precision.svg. Errors are the verdict's measures against a tight \
         solution (Dormand–Prince at rtol 1e-13), ΔH from the audit; the Radau IIA row at \
         rtol 1e-13 is the floor of the comparison. Wall times are of one run on a shared \
         2-core machine: compare the evaluations where they disagree.\n\n",
    );
    md += &summary(&results);
    md += "## Every tolerance\n\n";
    for (p, rows) in &results {
        md += &table(p, rows);
    }
    std::fs::write("docs/work-precision.md", md).context("writing docs/work-precision.md")?;
    figure(&results, "docs/work-precision.svg")?;
    eprintln!("wrote docs/work-precision.md and docs/work-precision.svg");
    Ok(())
}
