//! # spinsat (the harness)
//!
//! The pieces of the command line that the gate tests use too: running every model on
//! every case ([`pipeline`]) and assembling the validation report from the runs, the
//! scenario summary of `spinsat scenario show` ([`show`]), and the fuzzing harness
//! ([`fuzz`]).
#![warn(missing_docs)]

pub mod cache;
pub mod flight;
pub mod fuzz;
pub mod pipeline;
pub mod preflight;
pub mod show;
