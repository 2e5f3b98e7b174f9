//! # spinsat (the harness)
//!
//! The pieces of the command line that the gate tests use too: running every model on
//! every case ([`pipeline`]) and assembling the validation report from the runs, the
//! scenario summary of `spinsat scenario show` ([`show`]), the fuzzing harness
//! ([`fuzz`]), and what the command line and the Python package share: the fixture and the
//! settings made from their arguments ([`setup`]) and the verdict of `spinsat compare`
//! ([`judge`]).
#![warn(missing_docs)]

pub mod cache;
pub mod flight;
pub mod fuzz;
pub mod judge;
pub mod pipeline;
pub mod preflight;
pub mod setup;
pub mod show;
