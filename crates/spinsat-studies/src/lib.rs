//! # spinsat-studies
//!
//! Design studies on the spinsat models: what a deployment sequence costs over a whole
//! range of a parameter, and the margin it keeps under uncertainty.
//!
//! * [`metrics`]: the per-run metrics every study records (peak ‖F_d‖ and ‖M_d‖, the
//!   impulses, the deployment duration, the final spin rate, the residual nutation, the
//!   audit's ΔH), computed while the rows stream past, by the definitions of
//!   spinsat-compare;
//! * [`sweep`]: a 1-D or 2-D grid over any numeric fixture field, named by its field
//!   path ([`grid`]), each point validated like a fixture;
//! * [`montecarlo`]: runs whose draws ([`dispersion`]) depend only on (seed, run index),
//!   sharded for array jobs ([`shard`]), written as Parquet ([`table`]), merged
//!   ([`merge`]) into exactly the table and statistics ([`stats`]) of one unsharded run.
//!
//! Nothing here prints or draws: the command line shows progress and the report crate
//! renders the figures.
#![warn(missing_docs)]

pub mod dispersion;
pub mod fixture;
pub mod grid;
pub mod merge;
pub mod metrics;
pub mod montecarlo;
pub mod out;
pub mod run;
pub mod shard;
pub mod size;
pub mod stats;
pub mod sweep;
pub mod table;

pub use fixture::{Fixture, PathError};
pub use grid::{Axis, AxisError};
pub use metrics::{Accumulator, METRICS, MetricDef, MetricsError, RunMetrics};
pub use run::{Engine, RunError, run_metrics, target_settings};
pub use sweep::{Point, Sweep, SweepError, SweepSpec};
