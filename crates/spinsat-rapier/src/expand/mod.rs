//! Model E in rapier: the satellite and n spheres as free rigid bodies; every connection is a
//! force/torque pair that this module computes from the body states at the start of each
//! step and applies to both bodies (rapier integrates them, forces held over the step).
//!
//! * 6-DOF spring–damper (paper eq. 11 as refined in docs/physics.md §4): on IPS k at its
//!   CoM, in Bk, F = −g_Δ − (ΞẎ)_Δ, M = Δ × g_Δ − J_r⁻ᵀ(θ) g_θ − (ΞẎ)_θ with g = K(Δ, θ),
//!   Ẏ = (Δ̇, ω_rel); the opposite wrench acts on the satellite at the same point.
//! * Stop: a tension-only tie from a_k (satellite) to the IPS CoM, T = k_stop δ + c_stop δ̇
//!   while taut, along the tie on both attachment points. Tightening (δ ↑ 0, or T ↑ 0 with
//!   δ > 0) and slackening (T ↓ 0) are *located*: a step that would cross a switching
//!   function is redone from the saved state with its length found by the Illinois method, so
//!   every pulse starts and ends exactly on its event (the tension jumps to c_stop·δ̇ on the
//!   row of the tightening).
//! * Lock: until its release an IPS is part of the satellite's rigid body (its parry mass
//!   properties added at the stowed pose) — exact; at release it becomes a free body with the
//!   co-rotating velocity (zero relative velocity, no impulse).
//!
//! Rapier joints were not used for these laws: a joint motor acts on the relative motion of
//! its two anchor frames, so its damping would act on v_k − v(ξ_k) instead of docs'
//! Δ̇ (which differs by ω0 × Δ ≈ 3 m/s here), and its softness is scaled by the constraint's
//! effective mass; a rope/limit joint is a soft constraint, not k_stop δ + c_stop δ̇. Applied
//! forces reproduce the law exactly; the only error left is the time step's.

mod events;
mod knots;
mod law;
mod pair;
mod ramp;
mod run;
mod sim;
mod step;
mod tie;

pub(crate) use law::stowed_energy_j;
pub(crate) use pair::{GivenRows, deliver, points_to_samples};
pub(crate) use run::run;
