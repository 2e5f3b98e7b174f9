//! The scenario: fixture validation, flights and the trajectory CSV format.
//! One test binary for the crate (each file of `tests/` would be a binary of its own,
//! linked against every dependency).

mod csv;
mod flight;
mod validation;
