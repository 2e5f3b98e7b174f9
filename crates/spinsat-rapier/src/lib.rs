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
mod settings;
mod simulate;
mod study;
mod unfold;

pub use convergence::{
    ConvergenceRow, ConvergenceTable, Errors, RichardsonRow, convergence_study,
    convergence_study_with, trajectory_errors,
};
pub use run::{Pulse, StepLoads, StopEvent};
pub use settings::{JointKind, ReferenceError, ReferenceSettings};
pub use simulate::{Reference, free_flight, simulate, simulate_detailed, simulate_with_progress};
pub use study::{ReferenceAccuracy, finer_settings, reference_accuracy, reference_accuracy_with};
