//! The spinsat gate: cross-crate integration tests. `cargo test --release` runs them all.

mod cli;
