//! # spinsat-compare
//!
//! The comparison layer of spinsat: it judges trajectories written by *any* program in
//! the trajectory CSV format (docs/format.md) — it depends on `spinsat-scenario` only, never on
//! a model crate. Everything here is recomputed from the body states and the fixture;
//! a number the model reports is used only where the metric is about that number (F_d,
//! M_d, and the `e_spring` consistency figure).
//!
//! ## Conventions
//! Frames and symbols as in docs/physics.md §1: N inertial, B0 satellite, Bk
//! IPS k; quaternions Hamilton, scalar first, body → N; ω in the body's own frame; F_d
//! and M_d in B0. Units are in the identifiers (`_s`, `_m`, `_n`, `_n_m`, `_deg`, …).
//! No function panics on bad input: every one returns [`CompareError`], which names the
//! input by its role and the sample and instant at fault.
//!
//! ## Resampling and integration ([`mod@resample`], [`series`])
//! * Common grid of two inputs: the union of both sample times inside the overlap
//!   [max start, min end]; spans that do not overlap over a positive time are
//!   [`CompareError::NoOverlap`]. A caller may give its own grid instead.
//! * Vectors and scalars interpolate linearly; quaternions by normalized lerp with the
//!   later one flipped into the earlier one's hemisphere. A sample time returns the
//!   sample itself.
//! * Integrals over time use the trapezoid rule on the actual, non-uniform grid:
//!   ∫x dt ≈ Σ ½(x_{j−1} + x_j)Δt_j. A [`Series`] may mark *jumps*: on an interval ending
//!   in a jump the earlier value is held (the row at an event holds the value just after
//!   it, docs/format.md). [`Loads::from_case`] marks the releases and the stop tightenings, so a
//!   1.4e5 N tension jump is not smeared over the ≤ 1 ms base step before its event row.
//!
//! ## Deviations from free flight ([`deviation`], docs/physics.md §5)
//! e_r = r0 − r0_ff, e_v = v0 − v0_ff (N); e_a = Euler(q0) − Euler(q0_ff), intrinsic
//! z-y′-x″, R = Rz(yaw)Ry(pitch)Rx(roll), each difference wrapped to (−180°, 180°] and
//! stored as **(yaw, pitch, roll)**; e_ω = ω0 − ω0_ff (B0), also in rev/s (÷ 2π).
//!
//! ## Metrics ([`metrics`])
//! * RMS(x) = sqrt(∫x² dt / T), T the window length.
//! * Paper Table 2: |RMS_model − RMS_ref| / RMS_ref · 100 % ([`table2_percent`]) — blind
//!   to phase and shape.
//! * NRMSE_c = RMS(c_model − c_ref) / RMS(c_ref) per component; vector NRMSE
//!   = RMS‖x_model − x_ref‖ / RMS‖x_ref‖ ([`nrmse`], [`vector_nrmse`]).
//! * Peaks: per component the largest |x_c| (signed) and the largest norm, with their
//!   instants ([`peaks`]).
//! * Impulse ∫F_d dt and angular impulse ∫M_d dt: the B0 components (the paper's figure),
//!   their norm, ∫R0·x dt in N (= m0 Δv0 and Δ(R0 J0 ω0), checked by
//!   [`load_consistency`]) and ∫‖x‖ dt ([`impulses`]).
//! * [`disturbance_table`] / [`disturbance_table_loads`]: per component Fx..Mz the RMS of
//!   model and reference, the Table-2 percentage, NRMSE, and the vector NRMSE of F_d and
//!   M_d. [`deviation_table`] does the same for e_r, e_v, e_a, e_ω; [`e_omega_nrmse`] is
//!   the vector NRMSE of e_ω.
//!
//! ## Events ([`events`])
//! * Stop tightenings (model E) are detected from the tie stretch recomputed from the
//!   body states, δ = |r_k − (r0 + R0 a_k)| − L_max, and δ̇ = û·(v_k − v0 − R0(ω0 × a_k));
//!   the tie is taut where δ > 0 and k_stop δ + c_stop δ̇ > 0, and its tension
//!   T = k_stop δ + c_stop δ̇ there. Onsets and slackenings are interpolated linearly
//!   between rows (snapped to a row within [`EVENT_SNAP_S`]); each pulse reports its
//!   onset, end, peak tension and impulse ∫T dt, and the peak ‖F_d‖ the model reported.
//! * Deployment duration: U — first release until every hinge angle stays within 2 % of
//!   α0 of its rest (|α_k| ≤ 0.02·|α0| at every later row), α_k from δq_k = q0* ⊗ qk
//!   (rotation about x) or from the hinge columns; E — first release until every tie
//!   stays taut to the end (the onset of the final tightening), the last slackening
//!   reported beside it ([`deployment_duration`]).
//!
//! ## Conservation audit ([`audit()`])
//! P = Σ m_i v_i; H = Σ (R_i J_i ω_i + m_i (r_i − c) × v_i) about the system CoM c;
//! E = kinetic + potential, the potential recomputed from the states: U Σ ½ I_h K α_k²;
//! E Σ ½ [Δ_k; θ_k]ᵀ K [Δ_k; θ_k] + ½ k_stop δ_k² (δ_k > 0), locked IPS included.
//! Reported: max |P − P(0)| (absolute and relative to Σ m_i max_t |v_i|),
//! max |H − H(0)| / |H(0)|, the largest rise max_t (E(t) − min_{s≤t} E(s)) / E(0),
//! max |E − E(0)| / E(0), max ||q| − 1|, and max |e_spring − V(states)|. A [`Tolerance`]
//! carries its [`Scale`]; [`Tolerance::check`] gives a [`Verdict`]. [`Audit::summary`]
//! is a serializable, machine-stable summary for snapshots.
//!
//! ## Convergence ([`convergence`])
//! Known exact value: p = ln(e1/e2) / ln(h1/h2). Unknown, three runs with a constant
//! ratio r: p = ln(|x1 − x2| / |x2 − x3|) / ln r. On scalars and on trajectories (a norm
//! of the difference of a chosen quantity, [`trajectory_distance`]).
//!
//! ## Markdown ([`render`])
//! [`render_table`], [`render_audit`], [`render_pulses`], [`render_duration`],
//! [`render_impulses`], [`render_load_peaks`]; numbers through [`fmt_sig`].
//!
//! ```
//! use spinsat_compare::{fmt_sig, table2_percent};
//! // Paper Table 2, Fx: FE 74.5123 N, paper's model 72.2888 N → 2.9841 %.
//! let p = table2_percent(72.2888, 74.5123).unwrap();
//! assert_eq!(fmt_sig(p, 5), "2.9841");
//! ```
#![warn(missing_docs)]

pub mod asymmetry;
pub mod audit;
pub mod convergence;
pub mod deviation;
mod error;
pub mod events;
pub mod gate;
pub mod golden;
pub mod identity;
pub mod kinematics;
pub mod metrics;
pub mod render;
pub mod resample;
pub mod series;
pub mod sink;
pub mod verdict;

pub use asymmetry::{AsymmetrySeries, Range, asymmetry};
pub use audit::{
    Audit, AuditMetric, AuditSeries, AuditSummary, DECADE_FLOOR, EnergyRise, Figure, FlightAudit,
    Scale, SeparationCheck, StageAudit, Tolerance, Verdict, analytic_tolerances, audit,
    audit_flight, effective_mass_kg, reference_tolerances,
};
pub use convergence::{
    Norm, Quantity, order_known, order_three, orders_known, orders_three, richardson,
    trajectory_distance, trajectory_order_three, trajectory_orders_known,
};
pub use deviation::{Deviations, deviations, deviations_on};
pub use error::CompareError;
pub use events::{
    AngleSource, DeploymentDuration, EVENT_SNAP_S, PULSE_DECAY_TIMES, Pulse, TieHistory,
    deployment_duration, expand_duration, hinge_angles, load_breaks_s, stop_pulses, tie_histories,
    unfold_duration,
};
pub use identity::{Identity, Subject, check_identity, infer_case};
pub use metrics::{
    ComponentRow, Impulse, Impulses, LoadConsistency, LoadPeaks, Loads, Table, VectorComparison,
    VectorPeaks, compare_vectors, deviation_table, deviation_table_of, disturbance_table,
    disturbance_table_loads, disturbance_table_of, e_omega_nrmse, impulses, load_consistency,
    load_peaks, nrmse, peaks, table2_percent, vector_nrmse,
};
pub use render::{
    fmt_sig, fmt_trim, render_audit, render_duration, render_impulses, render_load_peaks,
    render_peaks, render_pulses, render_table,
};
pub use resample::{ResampledPair, common_grid, resample, resample_pair, sample_at, validate};
pub use series::{Peak, Series, Value, difference, on_common_grid, union_grid};
pub use sink::{Law, Spinner, deployed_spinner, log_slope};
pub use verdict::{
    Bars, Comparison, FlightSubject, Line, Measure, Status, VerdictTable, flight_lines, judge,
    judge_flight,
};
