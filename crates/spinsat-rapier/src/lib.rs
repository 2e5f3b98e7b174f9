//! # spinsat-rapier
//!
//! The independent reference model of spinsat: the scenarios of [`spinsat_scenario`] (a
//! spinning satellite deploying three inflatable protective structures, IPS) built as rapier
//! rigid bodies — rapier3d-f64 0.36 for the dynamics, parry3d-f64 0.31 for the mass
//! properties — and returned as a [`spinsat_scenario::Trajectory`] on the case's output grid,
//! so that the analytic models can be judged against it.
//!
//! ```no_run
//! use spinsat_scenario::Scenario;
//! let scenario = Scenario::paper();
//! let case = scenario.case("expand-te0.01")?;
//! let reference = spinsat_rapier::simulate(&scenario, case, &Default::default())?;
//! reference.write_csv("expand-te0.01.rapier.csv")?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Entry points: [`simulate`], [`simulate_with_progress`], [`simulate_detailed`] (with the
//! located stop events and pulses of model E), [`free_flight`] (the locked-composite
//! baseline), [`convergence_study`] (error against step size, measured order, Richardson
//! pairs). The numbers quoted below come from `examples/convergence.rs`; see the crate's
//! README.md for the full tables and the command that reproduces them.
//!
//! ## Independence
//!
//! Only *parameters* are read from the scenario: masses, dimensions, geometry points,
//! coefficients, times. Every mass property is computed here from parry shapes: the
//! satellite a `Cylinder` (parry builds it along its local y; it is turned onto B0's x), a U
//! pack a `Cuboid` turned by the IPS azimuth, an E sphere the difference of two `Ball`s whose
//! radii straddle R_s (a thin shell to (5/12)(t/R_s)² = 4e-11); shapes are evaluated at unit
//! mass and scaled to the fixture's mass. Composites (satellite + locked IPS) use the
//! parallel-axis theorem. Nothing is taken from `spinsat_scenario::mass`, which the tests use
//! as an oracle instead. rapier's glam types stay inside the crate.
//!
//! ## Model U — spring-hinge unfolding
//!
//! [`JointKind::Multibody`] (the reference): one reduced-coordinate multibody — free root =
//! satellite, one revolute link per pack about x through P_k = 0.6·e_k, frame 2 at the hinge
//! (−d·e_k from the pack CoM) so that the joint coordinate *is* α.
//! * Hinge law −I_h(Kα + Ξα̇) with I_h from the parry cuboid and the parallel-axis theorem:
//!   rapier's passive joint spring on AngX (k = I_h·K, rest 0) and the per-DoF damping
//!   (c = I_h·Ξ), both implicit. The multibody's default damping of 0.1 on every angular
//!   DoF — the root's spin included — is zeroed first.
//! * Lock until t_k = (k−1)·te: the link is a *kinematic* joint with zero velocity, which
//!   removes its row from the mass matrix — an exact lock, the pack rides with the satellite;
//!   release clears the flag (zero relative velocity, no impulse). (A joint motor next to a
//!   kinematic DoF panics in rapier 0.36, hence the passive spring.)
//! * Gyroscopic terms on (the multibody computes them), sleeping off, no gravity, no
//!   colliders, rapier's speed caps off. Link velocities are read through the body Jacobians
//!   and the generalized velocity (the rigid bodies' copies are one substep stale).
//!
//! [`JointKind::Impulse`] (a maximal-coordinate cross-check): until its release a pack is
//! part of the satellite's rigid body (its parry mass properties added at the stowed pose —
//! exact); at release it becomes a body of its own with the co-rotating velocity, joined by
//! a revolute impulse joint with a `ForceBased` position motor (target 0, k = I_h·K,
//! c = I_h·Ξ). Measured: 28× the multibody's e_ω error per step, same order (below).
//!
//! ## Model E — spring expansion
//!
//! All bodies are free rapier rigid bodies; **the connection laws are forces and torques
//! that this crate computes from the body states at the start of every step and applies to
//! both bodies** (held over the step, one rapier substep per step):
//! * the 6-DOF spring–damper of docs/physics.md §4: Δ = R_kᵀ(r_k − r_0) − δR_kᵀξ_k,
//!   θ = rotation vector of δq_k, the conservative wrench derived from V = ½(Δ, θ)ᵀK(Δ, θ)
//!   (F = −g_Δ, M = Δ × g_Δ − J_r⁻ᵀ(θ)g_θ — eq. 11 for isotropic blocks; tested against
//!   finite differences of V with an anisotropic K), damping on (Δ̇, ω_rel) with
//!   Δ̇ = R_kᵀ(v_k − v_0 − R_0(ω_0 × ρ_k)); the reaction acts on the satellite at the same
//!   point (the IPS CoM), so the pair has zero net force and torque;
//! * the tension-only stop from a_k = 0.6·e_k to the IPS CoM, T = k_stop δ + c_stop δ̇ while
//!   taut, on both attachment points.
//!
//! Why forces and not rapier joints: a joint motor acts on the relative motion of its two
//! anchor frames, so its damper would see v_k − v(ξ_k), which differs from docs' Δ̇ by
//! ω_0 × Δ (≈ 3 m/s here), and its gains are scaled by the constraint's effective mass; a
//! rope joint or a limit is a soft constraint, not k_stop δ + c_stop δ̇. Applied forces
//! reproduce the law exactly and leave only the time step's error.
//!
//! * Events: a step that would switch a tie (δ crossing 0 upward, or k_stop δ + c_stop δ̇
//!   crossing 0 upward with δ > 0 — tightening; the tension falling to 0 — slackening) is
//!   redone from the saved body states (bit-identical) with its length found by the
//!   Illinois method, so every pulse starts and ends on its event; the tightening row holds
//!   the onset tension c_stop·δ̇.
//! * Pulses: from a tightening until the slackening (at most ten decay times of the tie's
//!   transient, 1.6 ms here) the step is `expand_dt_s / expand_pulse_refinement` (default
//!   1e-5/1000 = 1e-8 s): the pulse (≈ 0.28 ms, 1.47e5 N peak) is stiff, its error governs
//!   the rebound speed and hence every later bounce.
//! * Stability: forces held over a step make the stop an explicit damped oscillator of the
//!   reduced mass μ; symplectic Euler is stable for ω_n h < 2(√(ζ² + 1) − ζ) — 1.16e-4 s for
//!   the paper fixture. Larger steps are refused ([`ReferenceError::BadSettings`]), so
//!   model E has no 1e-3 s row in its convergence table.
//! * Lock until release: the IPS is part of the satellite's rigid body (parry mass
//!   properties at the stowed pose, CoM 0.62·e_k, attitude B0) — exact, simple; at release
//!   it becomes a free body with the co-rotating velocity.
//!
//! ## Outputs
//!
//! Rows at `case.base_output_times_s()` plus `case.event_output_times_s(t)` after every
//! release and (model E) every located tightening, strictly increasing; the row at an event
//! holds the state just after it. Body states as SPEC §6 (r, v in N; q body→N scalar first;
//! ω in the body's own frame). Hinge α from the body attitudes (δq = q0*⊗q_k is a rotation
//! about x by α) and α̇ = x̂·(ω_k − δRᵀω_0). The disturbance on the satellite, in B0:
//! * model U: from the satellite's momentum change over the step that follows the row,
//!   F_d = R0ᵀ m0 (v0⁺ − v0)/h, M_d = J0 ω̇0 + ω0 × J0 ω0 with ω̇0 from the generalized
//!   velocities (first order in h; lock loads included). For impulse joints the release
//!   rows are measured two steps later (a new joint's solver start-up transient);
//! * model E: the reaction of the applied connections and, for IPS still locked, their lock
//!   loads from the Newton–Euler equations of the composite (satellite + locked IPS) under
//!   the released connections: F_d = m0 a0, M_d = J0 ω̇0 + ω0 × J0 ω0. This is a function of
//!   the state, so it can be recomputed from an extrapolated state; it agrees with the
//!   satellite's momentum change over the step (tested).
//!
//! Joint impulses are not used: the multibody has none (reduced coordinates), and the
//! momentum change already is the sum of every joint, spring and lock load on the satellite.
//!
//! `e_spring` is recomputed from the states: Σ ½ I_h K α² (U), Σ ½(Δ, θ)ᵀK(Δ, θ) + ½ k_stop δ²
//! for δ > 0 (E), locked IPS included.
//!
//! ## Accuracy and the defaults
//!
//! Every rapier path is first order in the step. [`ReferenceSettings::default`] is a
//! Richardson pair for both models, x* = (10·x(h) − x(10h))/9 column by column on the common
//! grid (quaternions renormalized; for E the loads and e_spring are recomputed from the
//! extrapolated states in the fine run's regimes):
//!
//! | model | runs | e_ω NRMSE | other errors | wall (1 thread) |
//! |---|---|---:|---|---:|
//! | U | multibody, 1e-4 + 1e-5 s | 1.4e-7 | α 5e-8 rad, F_d 2.9e-7, M_d 1.4e-7 | ≈ 1.7 s |
//! | E | 1e-4 + 1e-5 s, pulses /1000 | 1.5e-5 | impulse 4.9e-5, peak 1.2e-4, tightening 1.6e-7 s, F_d 1.8e-3 | ≈ 3.1 s |
//!
//! (errors against the Richardson pair of the next finer decade, 1e-5 + 1e-6 s; bars: e_ω,
//! F_d, M_d ≤ 1e-3 for U, e_ω ≤ 1e-3, impulse within 1 %, peak within 5 % for E.)
//!
//! Model E and Richardson, measured: stop events are non-smooth and their instants move
//! with the step, so a pair is only valid if both runs see the same pulses at nearly the
//! same instants. With the pulse step dt/10 they do not: the pulse error dominates, the
//! tightenings of a 1e-5/1e-6 s pair differ by up to 3e-4 s — a whole pulse — and against
//! a 1e-7 s run the pair gave e_ω 2.3e-4 (plain 1e-6 s: 3.0e-4) and F_d NRMSE 2.7e-2 (4.1e-2):
//! hardly better. With dt/1000 the error is first order in dt throughout (measured orders
//! 0.95, 1.00) and the tightenings of a 1e-4/1e-5 s pair differ by 3e-5 s, a tenth of a pulse; the
//! extrapolation then beats the plain 1e-5 s run 7× in e_ω, 3× in the impulses, 4× in the
//! peaks, 21× in the tightening instants and 9× in F_d, for 10 % more work — so the default
//! extrapolates. A pair whose pulses do not match (a pulse in one run only, or a tightening
//! moved by more than a quarter pulse) falls back to the fine run ([`Reference::extrapolated`]).
#![warn(missing_docs)]

mod convergence;
mod convert;
mod expand;
mod model;
mod richardson;
mod run;
mod schedule;
mod unfold;

use spinsat_scenario::{Case, ModelKind, Sample, Scenario, Trajectory};

pub use convergence::{
    ConvergenceRow, ConvergenceTable, Errors, RichardsonRow, convergence_study,
    convergence_study_with, trajectory_errors,
};
pub use run::{Pulse, StopEvent};

use crate::model::{ExpandModel, UnfoldModel};
use crate::run::RunOutput;
use crate::schedule::{Clock, insert_times};

/// How model U's hinges are built in rapier.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Reduced coordinates (`MultibodyJointSet`): exact hinge kinematics, the reference.
    #[default]
    Multibody,
    /// Maximal coordinates (`ImpulseJointSet`): a cross-check, 10–100× less accurate.
    Impulse,
}

/// How the reference is computed.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceSettings {
    /// Model U: rapier step of the finest run, s.
    pub dt_s: f64,
    /// Model U: rapier substeps per step (`num_solver_iterations`); the error is first order
    /// in dt_s / substeps.
    pub substeps: usize,
    /// Model U: Richardson extrapolation from a run at `dt_s · richardson_ratio` and one at
    /// `dt_s`.
    pub richardson: bool,
    /// Ratio r of the two step sizes of a Richardson pair (x* = (r·x(h/r) − x(h))/(r − 1)).
    pub richardson_ratio: usize,
    /// Model U: joint formulation.
    pub joints: JointKind,
    /// Model E: step, s (forces applied by this crate, one rapier substep per step). Must be
    /// below the explicit stop's stability limit (≈ 1.17e-4 s for the paper fixture).
    pub expand_dt_s: f64,
    /// Model E: the step inside a stop pulse (from a tightening to its slackening, at most
    /// ten decay times of the tie's transient) is `expand_dt_s / expand_pulse_refinement`.
    pub expand_pulse_refinement: usize,
    /// Model E: Richardson extrapolation from runs at `expand_dt_s · richardson_ratio` and
    /// `expand_dt_s`.
    pub expand_richardson: bool,
}

impl Default for ReferenceSettings {
    /// The reference defaults (see the crate docs for the measurements behind them).
    fn default() -> Self {
        ReferenceSettings {
            dt_s: 1e-5,
            substeps: 1,
            richardson: true,
            richardson_ratio: 10,
            joints: JointKind::Multibody,
            expand_dt_s: 1e-5,
            expand_pulse_refinement: 1000,
            expand_richardson: true,
        }
    }
}

impl ReferenceSettings {
    /// A single run (no extrapolation) at the given step for both models.
    pub fn single(dt_s: f64) -> Self {
        ReferenceSettings {
            dt_s,
            richardson: false,
            expand_dt_s: dt_s,
            expand_richardson: false,
            ..ReferenceSettings::default()
        }
    }

    fn validate(&self) -> Result<(), ReferenceError> {
        let positive = |field: &'static str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(ReferenceError::BadSettings {
                    field,
                    message: format!("must be a positive finite number of seconds, got {x}"),
                })
            }
        };
        positive("dt_s", self.dt_s)?;
        positive("expand_dt_s", self.expand_dt_s)?;
        if self.substeps == 0 || self.substeps > 1000 {
            return Err(ReferenceError::BadSettings {
                field: "substeps",
                message: format!("must be in 1..=1000, got {}", self.substeps),
            });
        }
        if self.expand_pulse_refinement == 0 || self.expand_pulse_refinement > 1000 {
            return Err(ReferenceError::BadSettings {
                field: "expand_pulse_refinement",
                message: format!("must be in 1..=1000, got {}", self.expand_pulse_refinement),
            });
        }
        if self.richardson_ratio < 2 || self.richardson_ratio > 1000 {
            return Err(ReferenceError::BadSettings {
                field: "richardson_ratio",
                message: format!("must be in 2..=1000, got {}", self.richardson_ratio),
            });
        }
        Ok(())
    }
}

/// Why a reference could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    /// A setting is out of range; `field` names it.
    #[error("bad reference setting `{field}`: {message}")]
    BadSettings {
        /// The offending field of [`ReferenceSettings`] (or argument).
        field: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// The scenario cannot be simulated as given.
    #[error("the scenario cannot be simulated: {message}")]
    BadScenario {
        /// What is wrong.
        message: String,
    },
    /// A state became non-finite or ran away.
    #[error("the rapier run diverged at t = {t_s} s: body `{body}`: {message}")]
    Diverged {
        /// Simulated time of the failure, s.
        t_s: f64,
        /// CSV name of the body (`sat`, `ips1`, …).
        body: String,
        /// What was seen.
        message: String,
    },
    /// rapier did not behave as this crate relies on.
    #[error("rapier: {message}")]
    Rapier {
        /// What went wrong.
        message: String,
    },
}

/// A reference trajectory with what the run knows besides it.
#[derive(Clone, Debug)]
pub struct Reference {
    /// The trajectory on the case's output grid.
    pub trajectory: Trajectory,
    /// Model E: located stop events of the finest run, in time order (the trajectory has a
    /// row at every tightening listed here).
    pub events: Vec<StopEvent>,
    /// Model E: every stop pulse of the finest run (instants, impulse and peak
    /// extrapolated when the trajectory is).
    pub pulses: Vec<Pulse>,
    /// rapier steps taken (all runs), event location included.
    pub steps: u64,
    /// Whether the trajectory is a Richardson extrapolation (false for a single run, and for
    /// a model-E pair whose pulses did not match — then it is the fine run).
    pub extrapolated: bool,
}

/// The reference trajectory of `case` (see [`simulate_with_progress`]).
///
/// # Example
/// ```no_run
/// use spinsat_scenario::Scenario;
/// let scenario = Scenario::paper();
/// let case = scenario.case("unfold-te0.01")?;
/// let traj = spinsat_rapier::simulate(&scenario, case, &Default::default())?;
/// assert!(traj.has_hinges());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn simulate(
    scenario: &Scenario,
    case: &Case,
    settings: &ReferenceSettings,
) -> Result<Trajectory, ReferenceError> {
    simulate_with_progress(scenario, case, settings, &|_| {})
}

/// The reference trajectory of `case`; `progress` is called with the fraction done (0..=1,
/// over all runs of a Richardson pair).
pub fn simulate_with_progress(
    scenario: &Scenario,
    case: &Case,
    settings: &ReferenceSettings,
    progress: &dyn Fn(f64),
) -> Result<Trajectory, ReferenceError> {
    Ok(simulate_detailed(scenario, case, settings, progress)?.trajectory)
}

/// Like [`simulate_with_progress`], with the stop events and pulse impulses of model E.
pub fn simulate_detailed(
    scenario: &Scenario,
    case: &Case,
    settings: &ReferenceSettings,
    progress: &dyn Fn(f64),
) -> Result<Reference, ReferenceError> {
    settings.validate()?;
    check_case(scenario, case)?;
    let ratio = settings.richardson_ratio as f64;
    match case.model {
        ModelKind::Unfold => {
            let model = UnfoldModel::new(scenario, case);
            let outputs = output_times(case, &model.release_s, settings.dt_s);
            let kind = settings.joints;
            let sub = settings.substeps;
            if settings.richardson {
                let coarse_dt = settings.dt_s * ratio;
                // Work ∝ 1/dt: the coarse run is 1/(r+1) of the total.
                let w = 1.0 / (ratio + 1.0);
                let coarse =
                    unfold::run(&model, kind, &outputs, coarse_dt, sub, &|f| progress(w * f))?;
                let fine = unfold::run(&model, kind, &outputs, settings.dt_s, sub, &|f| {
                    progress(w + (1.0 - w) * f)
                })?;
                let mut samples = richardson::extrapolate(&fine.samples, &coarse.samples, ratio)?;
                for s in &mut samples {
                    let alphas: Vec<f64> = s.hinges.iter().map(|h| h.alpha_rad).collect();
                    s.e_spring_j = model.spring_energy_j(&alphas);
                }
                Ok(reference(samples, &fine, coarse.steps + fine.steps, true))
            } else {
                let run = unfold::run(&model, kind, &outputs, settings.dt_s, sub, progress)?;
                Ok(reference(run.samples.clone(), &run, run.steps, false))
            }
        }
        ModelKind::Expand => simulate_expand(scenario, case, settings, progress),
    }
}

fn simulate_expand(
    scenario: &Scenario,
    case: &Case,
    settings: &ReferenceSettings,
    progress: &dyn Fn(f64),
) -> Result<Reference, ReferenceError> {
    let ratio = settings.richardson_ratio as f64;
    let model = ExpandModel::new(scenario, case);
    let dt = settings.expand_dt_s;
    let refine = settings.expand_pulse_refinement;
    let coarse_dt = dt * ratio;
    if settings.expand_richardson {
        check_expand_step(&model, coarse_dt, "expand_dt_s (× richardson_ratio)")?;
    } else {
        check_expand_step(&model, dt, "expand_dt_s")?;
    }
    let outputs = output_times(case, &model.release_s, dt);
    if !settings.expand_richardson {
        let run = expand::run(&model, case, &outputs, true, dt, refine, progress)?;
        return Ok(reference(run.samples.clone(), &run, run.steps, false));
    }
    // The fine run decides the rows (its event windows); the coarse run lands on them.
    let w = ratio / (ratio + 1.0);
    let fine = expand::run(&model, case, &outputs, true, dt, refine, &|f| {
        progress(w * f)
    })?;
    let grid: Vec<f64> = fine.samples.iter().map(|s| s.t_s).collect();
    let coarse = expand::run(&model, case, &grid, false, coarse_dt, refine, &|f| {
        progress(w + (1.0 - w) * f)
    })?;
    let steps = fine.steps + coarse.steps;
    if !pulses_match(&fine.pulses, &coarse.pulses) {
        // A pulse present in one run only, or moved by a sizable part of its length: the
        // extrapolation would mix regimes over whole pulses. Keep the fine run.
        return Ok(reference(fine.samples.clone(), &fine, steps, false));
    }
    let mut samples = richardson::extrapolate(&fine.samples, &coarse.samples, ratio)?;
    // Loads and potentials from the extrapolated states, in the fine run's regimes.
    for (s, flags) in samples.iter_mut().zip(&fine.flags) {
        let (fd, md, e) = expand::loads(&model, &s.bodies, flags);
        s.fd_n = fd;
        s.md_n_m = md;
        s.e_spring_j = e;
    }
    // Inside a stop pulse the two runs are in different regimes for the few µs by which
    // their tightenings differ, and an extrapolated row there mixes a taut state with a
    // slack one (a tension before the tie is stretched). Those rows keep the fine run's
    // values; outside the pulses the motion is smooth and the extrapolation holds.
    for (p, c) in fine.pulses.iter().zip(&coarse.pulses) {
        let t0 = p.t_start_s.min(c.t_start_s) - 2.0 * coarse_dt;
        let t1 = p.t_end_s.max(c.t_end_s) + 2.0 * coarse_dt;
        for (s, f) in samples.iter_mut().zip(&fine.samples) {
            if s.t_s >= t0 && s.t_s <= t1 {
                *s = f.clone();
            }
        }
    }
    let mut r = reference(samples, &fine, steps, true);
    let ex = |f: f64, c: f64| (ratio * f - c) / (ratio - 1.0);
    for (p, c) in r.pulses.iter_mut().zip(&coarse.pulses) {
        p.t_start_s = ex(p.t_start_s, c.t_start_s);
        p.t_end_s = ex(p.t_end_s, c.t_end_s);
        p.impulse_n_s = ex(p.impulse_n_s, c.impulse_n_s);
        p.peak_n = ex(p.peak_n, c.peak_n);
    }
    Ok(r)
}

/// The two runs of a model-E Richardson pair have the same pulses (per IPS, in order) and
/// every tightening moved by less than a quarter of its pulse.
pub(crate) fn pulses_match(fine: &[Pulse], coarse: &[Pulse]) -> bool {
    fine.len() == coarse.len()
        && fine.iter().zip(coarse).all(|(f, c)| {
            f.ips == c.ips && (f.t_start_s - c.t_start_s).abs() < 0.25 * (f.t_end_s - f.t_start_s)
        })
}

/// The free-flight baseline of `case` (SPEC §6): every IPS locked for the whole run, i.e.
/// one rigid composite body in rapier (satellite + stowed IPS of the case's model, parry
/// mass properties). Uses `dt_s`, `substeps` and `richardson` of the settings for both
/// models (there is no stiff connection to resolve). Rows on the base grid; F_d, M_d are the
/// lock loads.
pub fn free_flight(
    scenario: &Scenario,
    case: &Case,
    settings: &ReferenceSettings,
) -> Result<Trajectory, ReferenceError> {
    settings.validate()?;
    check_case(scenario, case)?;
    let outputs = case.base_output_times_s();
    let ratio = settings.richardson_ratio as f64;
    let dts: Vec<f64> = if settings.richardson {
        vec![settings.dt_s * ratio, settings.dt_s]
    } else {
        vec![settings.dt_s]
    };
    let mut runs = Vec::new();
    for &dt in &dts {
        let run = match case.model {
            ModelKind::Unfold => {
                let mut model = UnfoldModel::new(scenario, case);
                model.release_s = vec![f64::INFINITY; model.n];
                unfold::run(
                    &model,
                    JointKind::Impulse,
                    &outputs,
                    dt,
                    settings.substeps,
                    &|_| {},
                )?
            }
            ModelKind::Expand => {
                let mut model = ExpandModel::new(scenario, case);
                model.release_s = vec![f64::INFINITY; model.n];
                expand::run(&model, case, &outputs, false, dt, 1, &|_| {})?
            }
        };
        runs.push(run);
    }
    let samples = match runs.as_slice() {
        [coarse, fine] => {
            let mut samples = richardson::extrapolate(&fine.samples, &coarse.samples, ratio)?;
            // e_spring is constant (every spring preloaded and locked).
            for (s, f) in samples.iter_mut().zip(&fine.samples) {
                s.e_spring_j = f.e_spring_j;
            }
            samples
        }
        [only] => only.samples.clone(),
        _ => Vec::new(),
    };
    Ok(Trajectory { samples })
}

fn reference(samples: Vec<Sample>, run: &RunOutput, steps: u64, extrapolated: bool) -> Reference {
    Reference {
        extrapolated,
        trajectory: Trajectory { samples },
        events: run.events.clone(),
        pulses: run.pulses.clone(),
        steps,
    }
}

/// Base grid plus the rows after every release, merged (base instants win over near-equal
/// event instants).
pub(crate) fn output_times(case: &Case, release_s: &[f64], dt_s: f64) -> Vec<f64> {
    let tol = Clock::new(dt_s).tol_s.min(1e-12);
    let mut times = case.base_output_times_s();
    let end_s = times.last().copied().unwrap_or(0.0);
    for &t in release_s {
        let rows: Vec<f64> = case
            .event_output_times_s(t)
            .into_iter()
            .filter(|&x| x < end_s)
            .collect();
        insert_times(&mut times, &rows, tol);
    }
    times
}

fn check_case(scenario: &Scenario, case: &Case) -> Result<(), ReferenceError> {
    let n = scenario.ips.count;
    if n == 0 {
        return Err(ReferenceError::BadScenario {
            message: "no IPS".into(),
        });
    }
    if !(case.end_s.is_finite() && case.end_s > 0.0) {
        return Err(ReferenceError::BadScenario {
            message: format!("case `{}`: end_s = {}", case.name, case.end_s),
        });
    }
    if !(case.output_step_s.is_finite() && case.output_step_s > 0.0) {
        return Err(ReferenceError::BadScenario {
            message: format!(
                "case `{}`: output_step_s = {}",
                case.name, case.output_step_s
            ),
        });
    }
    if case.end_s / case.output_step_s > 1e8 {
        return Err(ReferenceError::BadScenario {
            message: format!("case `{}`: more than 1e8 output rows", case.name),
        });
    }
    Ok(())
}

fn check_expand_step(
    model: &ExpandModel,
    dt_s: f64,
    field: &'static str,
) -> Result<(), ReferenceError> {
    let limit = model.stop_stable_step_s();
    if dt_s >= 0.95 * limit {
        return Err(ReferenceError::BadSettings {
            field,
            message: format!(
                "step {dt_s:e} s is at or beyond the explicit stop's stability limit {limit:.3e} s \
                 (keep it below {:.3e} s)",
                0.95 * limit
            ),
        });
    }
    Ok(())
}
