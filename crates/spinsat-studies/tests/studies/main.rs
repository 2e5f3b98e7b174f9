//! The design studies: dispersions reaching the models, metrics against the compare crate, Monte Carlo shards and merges.
//! One test binary for the crate (each file of `tests/` would be a binary of its own,
//! linked against every dependency).

mod dispersions_reach;
mod metrics_agree;
mod montecarlo;
