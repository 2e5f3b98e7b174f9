//! The rapier reference is first order in the step, cleanly enough that Richardson
//! extrapolation x* = (10·x(h/10) − x(h))/9 is second order: on model U (0.3 s of
//! `unfold-te0.01`), plain runs at 1e-3, 1e-4, 1e-5, 1e-6 s have errors falling 10× per
//! decade and the extrapolations R(1e-3, 1e-4), R(1e-4, 1e-5) errors falling ~100×, all
//! measured against R(1e-5, 1e-6).

use crate::common;

use spinsat_rapier::convergence_study;
use spinsat_scenario::Scenario;

#[test]
fn richardson_order() {
    let scenario = Scenario::paper();
    let case = common::short_case(&scenario, "unfold-te0.01", 0.3);
    let table = convergence_study(&scenario, &case, &[1e-3, 1e-4, 1e-5, 1e-6]).expect("runs");
    let rows = &table.rows;
    for r in &rows[1..] {
        let p = r.order.expect("order");
        assert!((0.9..1.1).contains(&p), "plain order {p} at {}", r.dt_s);
    }
    let [r3, r4] = [&table.richardson[0].errors, &table.richardson[1].errors];
    for (name, a, b, plain) in [
        (
            "e_ω",
            r3.e_omega_nrmse,
            r4.e_omega_nrmse,
            rows[2].errors.e_omega_nrmse,
        ),
        (
            "α",
            r3.alpha_max_rad,
            r4.alpha_max_rad,
            rows[2].errors.alpha_max_rad,
        ),
        ("F_d", r3.fd_nrmse, r4.fd_nrmse, rows[2].errors.fd_nrmse),
        ("M_d", r3.md_nrmse, r4.md_nrmse, rows[2].errors.md_nrmse),
    ] {
        let p = common::order(a, b, 10.0);
        assert!(p > 1.7, "Richardson order of {name}: {p} ({a:e} → {b:e})");
        // Two runs + extrapolation beat a plain run 10× finer.
        assert!(
            b < plain / 10.0,
            "{name}: R(1e-4, 1e-5) {b:e} vs plain 1e-5 {plain:e}"
        );
    }
    // The default (R(1e-4, 1e-5)) against the bars (1e-3, aim 1e-5).
    assert!(
        r4.e_omega_nrmse < 1e-5 && r4.fd_nrmse < 1e-5 && r4.md_nrmse < 1e-5,
        "{r4:?}"
    );
}
