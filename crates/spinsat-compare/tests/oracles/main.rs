//! Oracle tests of spinsat-compare: every test checks a metric against a known answer
//! (a closed form, a synthetic trajectory built to have it, or the paper's own numbers).

mod common;

mod conservation_audit;
mod convergence_order;
mod deviations_from_free_flight;
mod integrals_rms_and_jumps;
mod markdown_rendering;
mod nrmse_and_table2;
mod resampling;
mod stop_pulses_and_durations;
