//! # spinsat-scenario
//!
//! The shared vocabulary of spinsat, and no dynamics: the [`Scenario`] (satellite, IPS set,
//! model U and model E parameters, named working conditions) read from TOML and validated
//! with errors that name the file, the field path and the value; closed-form mass
//! properties of the shapes involved ([`mass`]); and the [`Trajectory`] every model
//! produces with its CSV interchange format.
//!
//! Frames (docs/physics.md §1): N is the inertial frame, B0 the satellite body frame (x = spin axis),
//! Bk the frame of IPS k. Quaternions are Hamilton, scalar first, body → N.
//!
//! ```
//! use spinsat_scenario::{ModelKind, Pose, Scenario};
//! let s = Scenario::paper();
//! let (_, _, j) = s.composite(ModelKind::Unfold, Pose::Deployed);
//! assert!(j[(0, 0)] / j[(1, 1)] < 1.0); // the spin axis is the minor axis
//! ```
#![warn(missing_docs)]

mod error;
mod flight_trajectory;
pub mod fmt;
pub mod io;
pub mod mass;
mod scenario;
mod trajectory;

pub use error::{ScenarioError, TrajectoryError};
pub use flight_trajectory::{FlightTrajectory, cover_name};
pub use scenario::{
    Case, Cover, Dispersion, ExpandParams, FlightPlan, IpsCase, IpsSet, IpsShape, Law, MAX_END_S,
    MAX_EVENT_ROWS, MAX_IPS, MAX_ROWS, MIN_STEP_S, ModelKind, Override, PAPER_FIXTURE_NAME,
    PAPER_FIXTURE_TOML, Pose, Satellite, Scenario, UnfoldParams, field,
    paper_fixture_without_dispersions, set_field,
};
pub use trajectory::{
    BodyState, Columns, CsvStream, HingeState, Sample, Trajectory, body_name, csv_header,
};
