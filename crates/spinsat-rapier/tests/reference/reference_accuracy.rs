//! The default reference against a finer one (`reference_accuracy_with`, the steps 10/3
//! times smaller): on model U (0.3 s of `unfold-te0.01`) and on model E through the first
//! tightening of every IPS (0.114 s of `expand-te0.01`). The bars are a few times the
//! measured errors — the errors of the default: second order in the step, the finer
//! reference's a tenth of them. (The full cases are measured by the `convergence`
//! example's `default` part.)

use crate::common;

use spinsat_rapier::{ReferenceSettings, finer_settings, reference_accuracy_with};
use spinsat_scenario::Scenario;

#[test]
fn reference_accuracy() {
    let scenario = Scenario::paper();
    let (default, finer) = (ReferenceSettings::default(), finer_settings());
    let u = common::short_case(&scenario, "unfold-te0.01", 0.3);
    let a = reference_accuracy_with(&scenario, &u, &default, &finer, &|_| {}).expect("runs");
    println!("{a:?}");
    assert!(
        a.measured.contains("1.000e-4") && a.against.contains("3.000e-5"),
        "{a:?}"
    );
    assert!(a.e_omega_nrmse < 1e-6 && a.alpha_max_rad < 3e-7, "{a:?}");
    assert!(a.fd_nrmse < 1e-6 && a.md_nrmse < 1e-6, "{a:?}");
    assert_eq!(a.fd_nrmse, a.fd_nrmse_outside_pulses);
    assert_eq!((a.pulses, a.pulses_finer), (0, 0));

    let e = common::short_case(&scenario, "expand-te0.01", 0.114);
    let a = reference_accuracy_with(&scenario, &e, &default, &finer, &|_| {}).expect("runs");
    println!("{a:?}");
    assert!(
        a.measured.contains("aligned") && a.against.contains("aligned"),
        "{a:?}"
    );
    assert!(a.pulses == 3 && a.pulses_finer == 3, "{a:?}");
    // Measured: onsets 2.5e-9 s, impulses and peaks 1e-7, e_ω 1.3e-6 (large relative to
    // the small deviation from the free flight this early), F_d, M_d 1e-8 outside pulses.
    assert!(a.onset_max_s < 2e-8, "{a:?}");
    assert!(a.impulse_max_rel < 1e-6 && a.peak_max_rel < 1e-6, "{a:?}");
    assert!(a.e_omega_nrmse < 5e-6, "{a:?}");
    assert!(
        a.fd_nrmse_outside_pulses < 1e-7 && a.md_nrmse_outside_pulses < 1e-7,
        "{a:?}"
    );
}
