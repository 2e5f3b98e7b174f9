//! # spinsat-rapier
//!
//! The independent reference model of spinsat: the scenarios of [`spinsat_scenario`] (a
//! spinning satellite deploying three inflatable protective structures, IPS) built as rapier
//! rigid bodies — rapier3d-f64 0.36 for the dynamics, parry3d-f64 0.31 for the mass
//! properties — and returned as a [`spinsat_scenario::Trajectory`] on the case's output grid
//! (the trajectory CSV of docs/format.md), so that the analytic models can be judged
//! against it. The physics is docs/physics.md's.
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
//! stop events and pulses of model E, and for a single model-E run the loads rapier
//! integrated), [`simulate_flight`] (a whole flight, model U or E: the stowed flight with
//! its covers separating, handed over to the deployment at its start), [`free_flight`] (the
//! locked-composite baseline), [`convergence_study`]
//! (errors against the step, measured order, Richardson pairs) and [`reference_accuracy`]
//! (the default reference against a finer one). Measured numbers are not quoted here: the
//! crate's README says where they are generated and which tests assert what.
//!
//! ## Independence
//!
//! Only *parameters* are read from the scenario: masses, dimensions, geometry points,
//! coefficients, times — and the satellite's inertia when the fixture gives it explicitly.
//! Every other mass property is computed here from parry shapes: the satellite a `Cylinder`
//! (parry builds it along its local y; it is turned onto B0's x), a U pack a `Cuboid` turned
//! by the IPS azimuth, an E sphere the difference of two `Ball`s whose radii straddle R_s (a
//! thin shell to (5/12)(t/R_s)²); shapes are evaluated at unit mass and scaled to the
//! fixture's mass. Composites (satellite + locked IPS) use the parallel-axis theorem. Nothing
//! is taken from `spinsat_scenario::mass`, which the tests use as an oracle instead. rapier's
//! glam types stay inside the crate.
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
//! c = I_h·Ξ). It converges to the multibody reference at first order too
//! (`tests/reference_impulse_joints.rs`), with a larger error constant.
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
//! ω_0 × Δ, and its gains are scaled by the constraint's effective mass; a rope joint or a
//! limit is a soft constraint, not k_stop δ + c_stop δ̇. Applied forces reproduce the law
//! exactly and leave only the time step's error.
//!
//! * Events: a step that would switch a tie (δ crossing 0 upward, or k_stop δ + c_stop δ̇
//!   crossing 0 upward with δ > 0 — tightening; the tension falling to 0 — slackening) is
//!   redone from the saved body states (bit-identical) with its length found by the
//!   Illinois method, so every pulse starts and ends on its event.
//! * Pulses: from a tightening until the slackening (at most ten decay times of the tie's
//!   transient) the step is `expand_dt_s / expand_pulse_refinement` (default dt/1000): the
//!   pulse is stiff, and its error governs the rebound speed and hence every later bounce.
//!   After it the step returns to the base step through a smooth ramp (forty decay times,
//!   ending on the base grid): jumping back makes a taut tie ring, far from the asymptotic
//!   regime at the coarse step of a pair (`expand::run`).
//! * Stability: forces held over a step make the stop an explicit damped oscillator of the
//!   reduced mass μ; symplectic Euler is stable for ω_n h < 2(√(ζ² + 1) − ζ) — about
//!   1.16e-4 s for the paper fixture (asserted by `model::tests`). Larger steps are refused
//!   ([`ReferenceError::BadSettings`]).
//! * Lock until release: the IPS is part of the satellite's rigid body (parry mass
//!   properties at the stowed pose, CoM 0.62·e_k, attitude B0) — exact, simple; at release
//!   it becomes a free body with the co-rotating velocity.
//!
//! ## Outputs
//!
//! Rows at `case.base_output_times_s()` plus `case.event_output_times_s(t)` after every
//! release and (model E) every tightening, strictly increasing; the row at an event holds
//! the state just after it. Body states as docs/physics.md §1 (r, v in N; q body→N scalar
//! first; ω in the body's own frame). Hinge α from the body attitudes (δq = q0*⊗q_k is a
//! rotation about x by α) and α̇ = x̂·(ω_k − δRᵀω_0).
//!
//! Model U's rows are on the step grid (each run steps onto them). Model E's rows never cut
//! a step: a run's step sequence depends on its step alone, its states at the step ends are
//! what it computed, and a row between two step ends is the cubic through the nearest step
//! ends of the same smooth segment (segments end at events, releases and changes of the
//! step). A finished run keeps checkpoints, so it can be sampled again — bit for bit — at
//! instants chosen afterwards.
//!
//! The disturbance on the satellite, in B0:
//! * model U: from the satellite's momentum change over the step that follows the row,
//!   F_d = R0ᵀ m0 (v0⁺ − v0)/h, M_d = J0 ω̇0 + ω0 × J0 ω0 with ω̇0 from the generalized
//!   velocities (first order in h; lock loads included). For impulse joints the release
//!   rows are measured two steps later (a new joint's solver start-up transient);
//! * model E: the reaction of the applied connections and, for IPS still locked, their lock
//!   loads from the Newton–Euler equations of the composite (satellite + locked IPS) under
//!   the released connections: F_d = m0 a0, M_d = J0 ω̇0 + ω0 × J0 ω0. This is what the
//!   trajectory reports, because it is the load rapier applies, at the row's own state and
//!   in the row's regime — so it can be recomputed from an extrapolated state, and it does
//!   not lag: rapier holds a load over the step, so its momentum change over a step is the
//!   load at the step's start, up to |Ḟ|·h behind the row (inside a stop pulse |Ḟ| reaches
//!   the peak tension times ω_n), and its error depends on where a row falls in the step,
//!   which no extrapolation removes. The satellite's momentum change over the step at each
//!   row is kept beside it as the independent check ([`Reference::step_loads`], single
//!   runs; `tests/loads_momentum.rs` holds the two together to within 1.5·|Ḟ|·h through
//!   the stop pulses).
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
//! Richardson pair for both models, x* = (r·x(h) − x(r·h))/(r − 1) with r = 10 and h = 1e-5 s:
//! * model U: column by column on the common grid (quaternions renormalized);
//! * model E: *aligned on the stop events*. The two runs' events are matched per IPS and
//!   extrapolated, t*_e = (r·t_fine − t_coarse)/(r − 1); each run's time is mapped onto the
//!   extrapolated one by a piecewise-linear shift (0 at t = 0, at the releases and at the
//!   end, t_run,e − t*_e at every event) and the runs are combined at the mapped instants —
//!   first-order consistent everywhere (the coarse shift is r times the fine one at every
//!   node, hence between them), and inside a pulse two states of the same regime. The IPS
//!   are combined about their tie points, in coordinates in which the stop law is linear
//!   (`expand::pair`). The rows are at the extrapolated events (the tightening's row at t*,
//!   holding δ = 0 and the onset tension), loads and `e_spring` recomputed from the
//!   extrapolated states in the extrapolated regimes. A pair whose events do not match
//!   (a pulse in one run only, an event moved by more than a quarter pulse, events in
//!   another order) falls back to the fine run ([`Reference::extrapolated`]).
//!
//! The default's own error is measured against a finer reference by [`reference_accuracy`]
//! (`examples/convergence.rs`, part `default`); the convergence with the step by
//! [`convergence_study`] (the same example, and the validation report's convergence section).
#![warn(missing_docs)]

mod convergence;
mod convert;
mod expand;
mod flight;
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
pub use flight::simulate_flight;
pub use run::{Pulse, StepLoads, StopEvent};
pub use settings::{JointKind, ReferenceError, ReferenceSettings, RunBudget};
pub use simulate::{Reference, free_flight, simulate, simulate_detailed, simulate_with_progress};
pub use study::{ReferenceAccuracy, finer_settings, reference_accuracy, reference_accuracy_with};
