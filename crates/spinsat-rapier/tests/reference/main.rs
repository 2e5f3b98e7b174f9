//! The rapier reference against closed forms, conservation laws, its own convergence and its error contract.
//! One test binary for the crate (each file of `tests/` would be a binary of its own,
//! linked against every dependency).

mod common;

mod closed_form_final_spin;
mod closed_form_hinge_fixed_base;
mod closed_form_stop_pulse_fixed_base;
mod closed_form_torque_free_body;
mod conservation_expand;
mod conservation_unfold_multibody;
mod errors;
mod loads_momentum;
mod reference_accuracy;
mod reference_impulse_joints;
mod richardson_order;
mod trajectory_contract;
