//! The whole flight (docs/physics.md §11) and the long-term stability of its spin (§13):
//! per flight the audit of every stage and of every separation, the nutation, spin rate,
//! energy and spin-axis ratio through the stages; per model kind the linearised growth of
//! the nutation and the times it takes to reach 5°, 10° and the flip.

use std::fmt::Write;

use spinsat_compare::{Law, asymmetry, audit_flight, fmt_sig};
use spinsat_scenario::Scenario;

use super::compare_error;
use super::{FlightReport, duration};
use crate::ReportError;
use crate::analysis::slug;
use crate::case_figures::{FigureOut, fig_path};
use crate::figures::{COUPLED, Curve, Figure, Panel};
use crate::markdown::{fmt_drift, image};

pub(super) fn section(
    md: &mut String,
    number: usize,
    scenario: &Scenario,
    input: &FlightReport<'_>,
) -> Result<Vec<FigureOut>, ReportError> {
    let _ = writeln!(
        md,
        "## {number}. The whole flight and the stability of the spin\n"
    );
    let _ = writeln!(
        md,
        "Each `[[flight]]` runs paper §2 as one case (docs/physics.md §11): the stowed flight, the covers separating one after another (each an internal impulse J = μ ΔV at its CoM along e_k), the deployment, and the free flight of the deployed composite to the horizon — the coupled model (model U with Dormand–Prince at rtol 1e-12; model E, whose taut stiff ties make the minute of flight the expensive part, with Radau IIA at rtol 1e-12 in the satellite's frame, docs/physics.md §8.1, where P and H are conserved to the method's truncation error — up to 2e-10 and 1e-11 here — rather than to round-off). The audit counts every body, the covers that left included: P and H about the CoM of them all through every stage, no energy rise inside a stage, and each separation's energy jump against ½ μ ΔV² with μ recomputed from the rest's mass properties at that instant. The rapier reference runs the same flights of model U (held to the coupled model in the gate, `tests/reference_flight.rs`).\n"
    );
    let mut figures = Vec::new();
    if input.flights.is_empty() {
        let _ = writeln!(
            md,
            "This fixture has no `[[flight]]`: no whole flight, and no growth of the nutation from one.\n"
        );
        return Ok(figures);
    }
    for f in &input.flights {
        let case = f.case;
        let plan = case.flight.as_ref().expect("a flight");
        let a = audit_flight(scenario, case, f.coupled)
            .map_err(|e| compare_error(&case.name, "flight audit", e))?;
        let _ = writeln!(
            md,
            "**`{}`** (model {}): covers separate at [{}] s, deployment from {} s, horizon {} s.\n",
            case.name,
            case.model.as_str(),
            plan.separation_s
                .iter()
                .map(|t| fmt_sig(*t, 3))
                .collect::<Vec<_>>()
                .join(", "),
            fmt_sig(plan.deploy_s, 3),
            fmt_sig(case.end_s, 3)
        );
        let _ = writeln!(
            md,
            "| stage | from (s) | to (s) | rows | ΔP / momentum scale | ΔH / \\|H0\\| | energy rise / E | energy change / E |"
        );
        let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|---:|---:|");
        for st in &a.stages {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                st.name,
                fmt_sig(st.t_from_s, 4),
                fmt_sig(st.t_to_s, 4),
                st.rows,
                fmt_drift(st.momentum_drift_rel),
                fmt_drift(st.angular_momentum_drift_rel),
                fmt_drift(st.energy_rise_rel),
                fmt_drift(st.energy_change_rel)
            );
        }
        let _ = writeln!(
            md,
            "\n| separation | t (s) | energy jump (J) | ½ μ ΔV² (J) | relative difference | μ (kg) |"
        );
        let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|");
        for s in &a.separations {
            let _ = writeln!(
                md,
                "| cover {} | {} | {} | {} | {} | {} |",
                s.cover + 1,
                fmt_sig(s.t_s, 3),
                fmt_sig(s.energy_jump_j, 6),
                fmt_sig(s.expected_j, 6),
                fmt_drift(s.rel_error()),
                fmt_sig(s.effective_mass_kg, 6)
            );
        }
        let asym = asymmetry(
            scenario,
            case,
            &f.coupled.trajectory,
            Some(&f.coupled.covers),
        )
        .map_err(|e| compare_error(&case.name, "asymmetry", e))?;
        let e = a.whole.series.energy_j();
        let markers: Vec<f64> = plan
            .separation_s
            .iter()
            .copied()
            .chain([plan.deploy_s])
            .collect();
        let panel = |title: &str, q: &str, unit: &str, y: Vec<f64>| {
            let mut p = Panel::new(
                title,
                q,
                unit,
                vec![Curve::new("coupled", COUPLED, &asym.t_s, &y)],
            );
            p.markers_s = markers.clone();
            p
        };
        let figure = Figure {
            title: format!("{}: through the stages", case.name),
            note: Some(
                "the composite on board; grey lines: cover separations, the deployment".into(),
            ),
            panels: vec![
                panel(
                    "nutation θ (spin principal axis to H)",
                    "θ",
                    "mrad",
                    asym.nutation_rad.iter().map(|x| 1e3 * x).collect(),
                ),
                panel(
                    "spin rate ω0·x̂",
                    "ω_x",
                    "rad/s",
                    asym.spin_rate_rad_s.clone(),
                ),
                panel("energy of every body (kinetic + potential)", "E", "J", e),
                panel(
                    "spin-axis ratio of the composite on board",
                    "J_x/J_t",
                    "–",
                    asym.spin_axis_ratio.clone(),
                ),
            ],
        };
        let fig = FigureOut {
            path: fig_path(&slug(&case.name), "stages"),
            alt: format!(
                "{}: θ, spin rate, energy and J_x/J_t through the stages",
                case.name
            ),
            figure,
        };
        let _ = writeln!(md);
        image(md, &fig);
        figures.push(fig);
    }
    growth_table(md, input);
    Ok(figures)
}

fn growth_table(md: &mut String, input: &FlightReport<'_>) {
    let _ = writeln!(
        md,
        "**The growth of the nutation** of the deployed composites (docs/physics.md §13). Once deployed, H is constant and the dampers take energy, so θ grows on a minor-axis spinner. The coupled model linearised about the deployed steady spin (body coordinates, a relative equilibrium) gives the nutation mode's eigenvalue: its real part σ is the growth rate while θ is small. Model U's is 0 — the hinges swing in the mirror plane, so at linear order a tilt cannot move them; its growth is of third order, θ̇ = κθ³, κ from two long runs of the coupled model at θ and 3θ (their slopes of ln θ must be in the ratio 9). Model E's IPS move along x at first order: σ > 0, cross-checked against the slope of ln θ in its flight. Times from the flight's deployed θ: 5° and 10° from the small-angle law (within 2 % of its large-angle form up to 10°), the flip (85°, 99 % of the energy the flip loses) from the large-angle law of a quasi-static sink of fixed impedance — an estimate of that law. Under the cubic law almost all of the time is spent at small θ (θ̇ grows as θ³): once θ reaches degrees, the flip follows within a small fraction of the time it took.\n"
    );
    let _ = writeln!(
        md,
        "| model | Ω (rad/s) | I_s, I_t (kg·m²) | rigid nutation rate (rad/s) | mode λ = σ + iω | law | rate | long runs: θ (rad), slope of ln θ (1/s) | θ deployed (rad) | to 5° | to 10° | to the flip (85°) |"
    );
    let _ = writeln!(
        md,
        "|---|---:|---:|---:|---:|---|---:|---|---:|---:|---:|---:|"
    );
    for g in &input.growth {
        let (law, rate) = match g.law {
            Law::Linear => (
                "θ̇ = σ sinθ cos³θ",
                format!("σ = {} 1/s", fmt_sig(g.rate, 4)),
            ),
            Law::Cubic => (
                "θ̇ = κ sin³θ cosθ",
                format!("κ = {} 1/(s·rad²)", fmt_sig(g.rate, 4)),
            ),
        };
        let runs: Vec<String> = g
            .runs
            .iter()
            .map(|(t, s)| format!("{}, {}", fmt_sig(*t, 4), fmt_sig(*s, 4)))
            .collect();
        let mut runs = runs.join("; ");
        if let [(t1, s1), (t2, s2)] = g.runs[..] {
            runs += &format!(
                " (ratio {} against (θ₂/θ₁)² = {})",
                fmt_sig(s2 / s1, 4),
                fmt_sig((t2 / t1).powi(2), 4)
            );
        }
        let _ = writeln!(
            md,
            "| {} | {} | {}, {} | {} | {} | {law} | {rate} | {runs} | {} | {} | {} | {} |",
            g.model.as_str(),
            fmt_sig(g.spin_rate_rad_s, 5),
            fmt_sig(g.moments_kg_m2.0, 5),
            fmt_sig(g.moments_kg_m2.1, 5),
            fmt_sig(g.rigid_rate_rad_s, 5),
            eigenvalue(g.eigenvalue),
            fmt_sig(g.theta_deployed_rad, 4),
            duration(g.times_s[0]),
            duration(g.times_s[1]),
            duration(g.times_s[2]),
        );
    }
    let _ = writeln!(md);
}

/// λ = σ + iω, a real part within round-off of 0 shown as such (its digits differ between
/// machines).
fn eigenvalue((re, im): (f64, f64)) -> String {
    let re = if re.abs() < 1e-12 {
        "0 (\\|σ\\| < 1e-12)".to_string()
    } else {
        fmt_sig(re, 4)
    };
    format!(
        "{re} {} {} i",
        if im < 0.0 { "−" } else { "+" },
        fmt_sig(im.abs(), 5)
    )
}
