//! # spinsat (the harness)
//!
//! The pieces of the command line that the gate tests use too: running every model on
//! every case ([`pipeline`]) and assembling the validation report from the runs.
#![warn(missing_docs)]

pub mod pipeline;
