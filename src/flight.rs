//! The whole flight and the long-term stability of the spin (docs/physics.md §11, §13): the
//! flights of the fixture with the coupled model, the nutation's growth rate of each model
//! kind from the linearised coupled model (cross-checked against long runs), the times the
//! nutation takes to reach 5°, 10° and the flip, and the energy-sink check on the tuned
//! fixture. What the report's flight sections and the gate use.

use anyhow::{Context, Result};
use rayon::prelude::*;
use spinsat_compare::{Law, asymmetry, log_slope};
use spinsat_newton_euler::{FlightRun, Model, Settings, simulate, simulate_flight, stability};
use spinsat_scenario::{Case, ModelKind, Scenario, Trajectory};

/// The tuned energy-sink fixture (docs/physics.md §13), compiled in.
pub const ENERGY_SINK_TOML: &str = include_str!("../fixtures/energy-sink.toml");
/// How it is named in messages and the report.
pub const ENERGY_SINK_NAME: &str = "fixtures/energy-sink.toml";

/// The integration settings of a flight: model U at the default tolerance; model E, whose
/// taut stiff ties make a minute of flight the expensive part, with Radau IIA at rtol
/// 1e-12 and steps of up to 5 ms (docs/physics.md §8; docs/work-precision.md: its verdict
/// measures against a tight solution a hundred times and more within the bars, 25× less
/// work than Dormand–Prince at the same rtol; ΔH within 1e-11 of |H| instead of the
/// default's 1e-12, which its 0.2 ms steps buy).
pub fn flight_settings(model: ModelKind) -> Settings {
    Settings::default_for_flight(model)
}

/// The growth of the nutation of one model kind's deployed composite.
#[derive(Clone, Debug)]
pub struct Growth {
    /// The model kind.
    pub model: ModelKind,
    /// The linearised coupled model's nutation mode.
    pub mode: stability::NutationMode,
    /// How the dissipation grows with θ: linear (E) or cubic (U, whose linear rate is 0).
    pub law: Law,
    /// σ (1/s, linear law) or κ (1/(s·rad²), cubic law).
    pub rate: f64,
    /// The long runs it is measured or cross-checked on: (their θ, their measured ln θ
    /// slope), one or two of them.
    pub runs: Vec<(f64, f64)>,
    /// The nutation angle after the deployment of the fixture's flight, rad.
    pub theta_deployed_rad: f64,
    /// Times from it to θ = 5°, 10° and 85° (the flip), s.
    pub times_s: [f64; 3],
}

/// The energy-sink run of the tuned fixture.
pub struct SinkRun {
    /// The tuned fixture.
    pub scenario: Scenario,
    /// Its case.
    pub case: Case,
    /// The coupled model's run through the flip.
    pub trajectory: Trajectory,
    /// The linearised growth rate of its deployed composite (its H after the deployment),
    /// 1/s.
    pub growth_rate_per_s: f64,
}

/// Everything the flight sections report.
pub struct FlightStudy {
    /// The fixture's flights with the coupled model, in fixture order.
    pub flights: Vec<(Case, FlightRun)>,
    /// Model U's and model E's nutation growth (the kinds the fixture's flights deploy).
    pub growth: Vec<Growth>,
    /// The tuned fixture's run.
    pub sink: SinkRun,
}

/// The angles the mission designer asks for: 5°, 10°, and the flip (85°, 99 % of the energy
/// the flip loses is lost).
pub const TARGETS_DEG: [f64; 3] = [5.0, 10.0, 85.0];

/// The study on `scenario`'s flights (in parallel).
pub fn flight_study(scenario: &Scenario) -> Result<FlightStudy> {
    let sink = || -> Result<SinkRun> {
        let s = Scenario::from_toml_str(ENERGY_SINK_TOML, ENERGY_SINK_NAME)?;
        let case = s.cases[0].clone();
        // Model E's ninety seconds of flight: the flights' settings (docs/work-precision.md,
        // "energy sink": e_ω within 1.2e-11 of a tight solution, against 2.3e-12 for
        // Dormand–Prince at rtol 1e-10, at half its cost).
        let trajectory = simulate(&s, &case, Model::Coupled, &flight_settings(case.model))
            .with_context(|| format!("coupled model, {ENERGY_SINK_NAME}"))?;
        let a = asymmetry(&s, &case, &trajectory, None)?;
        let i = a.t_s.partition_point(|&t| t < 2.0);
        let growth_rate_per_s =
            stability::nutation_mode(&s, &case, a.h_n_m_s[i])?.growth_rate_per_s();
        Ok(SinkRun {
            scenario: s,
            case,
            trajectory,
            growth_rate_per_s,
        })
    };
    let flights = || -> Result<Vec<(Case, FlightRun)>> {
        scenario
            .flights
            .par_iter()
            .map(|c| {
                simulate_flight(scenario, c, Model::Coupled, &flight_settings(c.model))
                    .with_context(|| format!("coupled model, flight `{}`", c.name))
                    .map(|r| (c.clone(), r))
            })
            .collect()
    };
    let ((flights, sink), cubic) =
        rayon::join(|| rayon::join(flights, sink), || cubic_runs(scenario));
    let (flights, sink, cubic) = (flights?, sink?, cubic?);
    let mut growth = Vec::new();
    for (case, run) in &flights {
        let a = asymmetry(
            scenario,
            case,
            &run.flight.trajectory,
            Some(&run.flight.covers),
        )?;
        let plan = case.flight.as_ref().expect("a flight");
        // The deployed composite: 5 s after the deployment starts (the packs and IPS have
        // settled), to the end.
        let settled = plan.deploy_s + 5.0;
        let i = a.t_s.partition_point(|&t| t < settled).min(a.t_s.len() - 1);
        let theta = a.nutation_rad[i];
        let mode = stability::nutation_mode(scenario, case, a.h_n_m_s[i])?;
        let (law, rate, runs) = match case.model {
            ModelKind::Expand => {
                let slope = log_slope(&a.t_s, &a.nutation_rad, settled, case.end_s);
                (Law::Linear, mode.growth_rate_per_s(), vec![(theta, slope)])
            }
            // σ = 0 (docs/physics.md §13): κ = (θ̇/θ)/θ² from the long runs at two amplitudes.
            ModelKind::Unfold => {
                let (t1, s1) = cubic[0];
                (Law::Cubic, s1 / (t1 * t1), cubic.clone())
            }
        };
        let times_s = TARGETS_DEG.map(|deg| law.time_s(rate, theta, deg.to_radians()));
        growth.push(Growth {
            model: case.model,
            mode,
            law,
            rate,
            runs,
            theta_deployed_rad: theta,
            times_s,
        });
    }
    Ok(FlightStudy {
        flights,
        growth,
        sink,
    })
}

/// Model U's cubic growth measured: the fixture's first model-U case run to 120 s with its
/// transverse rate as given and three times larger; per run (mean θ over [10, 120] s, the
/// slope of ln θ there).
fn cubic_runs(scenario: &Scenario) -> Result<Vec<(f64, f64)>> {
    let Some(base) = scenario.cases.iter().find(|c| c.model == ModelKind::Unfold) else {
        return Ok(Vec::new());
    };
    let w = scenario.satellite.omega0_rad_s;
    [1.0, 3.0]
        .par_iter()
        .map(|&f| {
            let mut s = scenario.clone();
            s.satellite.omega0_rad_s = nalgebra::Vector3::new(w.x, w.y * f, w.z * f);
            let mut case = base.clone();
            case.end_s = 120.0;
            case.output_step_s = 1e-2;
            let t = simulate(&s, &case, Model::Coupled, &Settings::default())
                .with_context(|| format!("coupled model, `{}` to 120 s", case.name))?;
            let a = asymmetry(&s, &case, &t, None)?;
            let r = a.range(|a, i| a.nutation_rad[i], 10.0, 120.0);
            Ok((r.mean, log_slope(&a.t_s, &a.nutation_rad, 10.0, 120.0)))
        })
        .collect()
}

/// The report's input for sections 7–9 from the study.
pub fn report_input(study: &FlightStudy) -> spinsat_report::FlightReport<'_> {
    spinsat_report::FlightReport {
        flights: study
            .flights
            .iter()
            .map(|(case, run)| spinsat_report::FlightRuns {
                case,
                coupled: &run.flight,
            })
            .collect(),
        growth: study
            .growth
            .iter()
            .map(|g| spinsat_report::GrowthFacts {
                model: g.model,
                spin_rate_rad_s: g.mode.spin_rate_rad_s,
                moments_kg_m2: (g.mode.i_s_kg_m2, g.mode.i_t_kg_m2),
                rigid_rate_rad_s: g.mode.rigid_rate_rad_s,
                eigenvalue: (g.mode.eigenvalue.re, g.mode.eigenvalue.im),
                law: g.law,
                rate: g.rate,
                runs: g.runs.clone(),
                theta_deployed_rad: g.theta_deployed_rad,
                times_s: g.times_s,
            })
            .collect(),
        sink: spinsat_report::SinkRuns {
            scenario: &study.sink.scenario,
            case: &study.sink.case,
            trajectory: &study.sink.trajectory,
            label: ENERGY_SINK_NAME,
            growth_rate_per_s: study.sink.growth_rate_per_s,
        },
    }
}
