//! The analytic Newton–Euler models against closed forms, conservation laws, each other and their own convergence.
//! One test binary for the crate (each file of `tests/` would be a binary of its own,
//! linked against every dependency).

mod common;

mod closed_form;
mod conservation;
mod consistency;
mod convergence;
mod stability;
