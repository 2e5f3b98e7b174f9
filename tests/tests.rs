//! The spinsat gate: cross-crate integration tests. `cargo test --release` runs them all,
//! together with each crate's own tests (closed-form cases, conservation, convergence).

mod audit;
mod cli;
mod fuzz;
mod golden;
mod reference;
mod studies;
mod verdict;
