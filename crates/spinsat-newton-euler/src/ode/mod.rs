//! Integrators for hybrid (switching) systems: fixed-step classical RK4, the adaptive
//! Dormand–Prince 5(4) pair with its 4th-order continuous extension, and the implicit
//! Radau IIA of order 5 for stiff systems (`radau.rs`, docs/physics.md §8.1), all with
//! event location.
//!
//! Written here rather than taken from a crate because the models need three things
//! together that the maintained ODE crates do not offer in one step loop: (1) hard
//! stops at scheduled instants (releases) where the system changes its degrees of
//! freedom, (2) located state events (a tie tightening or slackening) at which the step is
//! ended and the method restarted, and (3) dense output onto an output grid that grows
//! while integrating (extra rows after every event).
//!
//! An event is a switching function that leaves the positive side: every switching
//! function a [`HybridSystem`] reports is ≥ 0 while its current mode is consistent. When
//! one is negative at the end of an accepted step, the instant where it crosses zero is
//! found on the step's interpolant (Illinois regula falsi), the step is redone to end
//! exactly there, the system is told ([`HybridSystem::apply_event`]) and integration
//! restarts. No step straddles an event or a scheduled stop.

mod driver;
mod radau;
mod tableau;

use crate::SimError;

pub use driver::Integration;
pub(crate) use radau::fd_step;

/// Most located events one integration may have before it is declared chattering.
pub const MAX_EVENTS: usize = 1000;

/// A system of first-order ODEs with switching modes.
pub trait HybridSystem {
    /// Number of state components.
    fn dim(&self) -> usize;
    /// ẏ = f(t, y) in the current mode.
    fn deriv(&mut self, t: f64, y: &[f64], dy: &mut [f64]);
    /// Number of switching functions.
    fn n_switches(&self) -> usize {
        0
    }
    /// Switching functions: each ≥ 0 while the current mode holds; a zero crossing to
    /// negative is an event.
    fn switches(&mut self, _t: f64, _y: &[f64], _g: &mut [f64]) {}
    /// Switching function `i` crossed zero at `t`: change the mode (the state may be
    /// adjusted too).
    fn apply_event(&mut self, _t: f64, _y: &mut [f64], _i: usize) {}
    /// Project the state back onto its manifold after an accepted step (unit
    /// quaternions); returns the largest correction made (max ||q| − 1|).
    fn project(&self, _y: &mut [f64]) -> f64 {
        0.0
    }
    /// Check an accepted state: NaN or divergence is an error naming the time and body.
    fn check(&self, t: f64, y: &[f64]) -> Result<(), SimError>;
    /// How long the system's fast modes ring after an event or a stop, s: the implicit
    /// method leaves that time to Dormand–Prince. Its error estimate is filtered through
    /// (γ/h − J)⁻¹, which is right where the stiff modes are damped and only follow the
    /// slow motion, and wrong where they are the motion (a tie's pulse): there its steps
    /// would be too long. 0 (the default): no fast modes.
    fn settling_s(&self) -> f64 {
        0.0
    }
    /// The state's bodies as (first component, count), the hub (the satellite) first,
    /// for a system that forms its own Jacobian from them; empty if it has no such
    /// layout.
    fn jacobian_bodies(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    /// J = ∂f/∂y at (t, y) into `jac` (`f0` = f(t, y)), formed by the system from its
    /// structure; returns the derivative evaluations spent, or None to have the
    /// integrator form it by forward differences, one evaluation per component.
    fn jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _f0: &[f64],
        _jac: &mut nalgebra::DMatrix<f64>,
    ) -> Option<usize> {
        None
    }
    /// The body state component `i` belongs to, for messages (`sat`, `ips2`, …).
    fn component_body(&self, _i: usize) -> String {
        "the state".into()
    }
}

/// Which method integrates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Classical 4th-order Runge–Kutta with a fixed step (shortened only to land on a
    /// stop or an event).
    Rk4 {
        /// Step, s.
        step_s: f64,
    },
    /// Dormand–Prince 5(4), adaptive, error per component ≤ atol + rtol·|y|.
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step, s.
        max_step_s: f64,
    },
    /// Radau IIA of order 5 (three implicit stages), adaptive: the method for stiff
    /// systems (model E's taut tie), error per component ≤ atol + rtol·|y| as for
    /// Dormand–Prince (docs/physics.md §8).
    Radau5 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step, s.
        max_step_s: f64,
    },
}

impl Method {
    /// The relative tolerance of an adaptive method.
    pub fn rtol(&self) -> Option<f64> {
        match *self {
            Method::Rk4 { .. } => None,
            Method::Dopri5 { rtol, .. } | Method::Radau5 { rtol, .. } => Some(rtol),
        }
    }

    /// The method's name and its step or tolerances, as people write them
    /// (`Radau IIA 5, rtol 1e-10, atol 1e-11`).
    pub fn describe(&self) -> String {
        let sig = |x: f64| format!("{x:e}");
        match *self {
            Method::Rk4 { step_s } => format!("classical RK4, step {} s", sig(step_s)),
            Method::Dopri5 { rtol, atol, .. } => {
                format!(
                    "Dormand–Prince 5(4), rtol {}, atol {}",
                    sig(rtol),
                    sig(atol)
                )
            }
            Method::Radau5 { rtol, atol, .. } => {
                format!("Radau IIA order 5, rtol {}, atol {}", sig(rtol), sig(atol))
            }
        }
    }
}

/// Work counters of one integration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (adaptive only).
    pub rejected: usize,
    /// Derivative evaluations.
    pub evals: usize,
    /// Located state events.
    pub events: usize,
    /// Largest ||q| − 1| corrected by the projection after a step.
    pub max_quaternion_drift: f64,
    /// Jacobians formed (implicit method only; each costs one derivative evaluation per
    /// state component, counted in `evals`).
    pub jacobians: usize,
    /// LU factorisations of the Newton matrices (implicit method only).
    pub factorizations: usize,
}

/// Called with (t, y) for every requested output instant; `y` is the state at t (after
/// any event at t).
pub trait Output<S> {
    /// Next requested output time after the ones already served, if any.
    fn next_time(&self) -> Option<f64>;
    /// Record the sample at the current next time; `sys` is in the mode that holds at t.
    fn record(&mut self, sys: &mut S, t: f64, y: &[f64]) -> Result<(), SimError>;
    /// An event happened at `t`: the output may schedule extra instants after it.
    fn on_event(&mut self, _t: f64) {}
}
