//! The spinsat gate: cross-crate integration tests. `cargo test --release` runs them all,
//! together with each crate's own tests (closed-form cases, conservation, convergence).

mod audit;
mod cli;
mod flight;
mod fuzz;
mod golden;
mod integrators;
mod latch;
mod reference;
mod reference_flight;
mod shared;
mod stability;
mod studies;
mod study_size;
mod verdict;
