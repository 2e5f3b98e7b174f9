//! With the satellite held fixed (m0 = 1e12 kg, not spinning) the hinge torque
//! −I_h(Kα + Ξα̇) reduces exactly to paper eq. 8, α̈ = −Kα − Ξα̇, whose solution from rest at
//! α0 is α(t) = α0 e^{−ζωt}(cos ω_d t + (ζω/ω_d) sin ω_d t), ω = √K, ζ = Ξ/(2ω),
//! ω_d = ω√(1 − ζ²), for t after each release. Both joint formulations converge to it at
//! first order; the default Richardson reference matches it to ~1e-6 rad.

use crate::common;

use spinsat_rapier::{JointKind, ReferenceSettings, simulate};
use spinsat_scenario::{Case, Scenario};

fn closed_form(scenario: &Scenario, t_s: f64) -> f64 {
    let u = &scenario.unfold;
    if t_s <= 0.0 {
        return u.stowed_angle_rad;
    }
    let w = u.stiffness_per_s2.sqrt();
    let zeta = u.damping_per_s / (2.0 * w);
    let wd = w * (1.0 - zeta * zeta).sqrt();
    u.stowed_angle_rad
        * (-zeta * w * t_s).exp()
        * ((wd * t_s).cos() + zeta * w / wd * (wd * t_s).sin())
}

fn max_error(scenario: &Scenario, case: &Case, settings: &ReferenceSettings) -> f64 {
    let traj = simulate(scenario, case, settings).expect("runs");
    let releases = case.release_times_s(scenario.ips.count);
    let mut worst: f64 = 0.0;
    for s in &traj.samples {
        for (k, h) in s.hinges.iter().enumerate() {
            worst = worst.max((h.alpha_rad - closed_form(scenario, s.t_s - releases[k])).abs());
        }
    }
    worst
}

#[test]
fn closed_form_hinge_fixed_base() {
    let scenario = common::paper_with(&[
        ("mass_kg = 150.0", "mass_kg = 1.0e12"),
        (
            "omega0_rad_s = [10.0, 0.03, 0.03]",
            "omega0_rad_s = [0.0, 0.0, 0.0]",
        ),
    ]);
    let case = common::short_case(&scenario, "unfold-te0.01", 0.5);
    let e3 = max_error(&scenario, &case, &ReferenceSettings::single(1e-3));
    let e4 = max_error(&scenario, &case, &ReferenceSettings::single(1e-4));
    let p = common::order(e3, e4, 10.0);
    assert!((0.9..1.1).contains(&p), "order {p} ({e3:e}, {e4:e})");
    assert!(e4 < 1e-3, "{e4:e} rad");
    let impulse = ReferenceSettings {
        joints: JointKind::Impulse,
        ..ReferenceSettings::single(1e-4)
    };
    let ei = max_error(&scenario, &case, &impulse);
    assert!(ei < 1e-2, "impulse joints {ei:e} rad");
    // Richardson of 1e-3 and 1e-4 keeps the test short.
    let default_u = ReferenceSettings {
        dt_s: 1e-4,
        ..Default::default()
    };
    let er = max_error(&scenario, &case, &default_u);
    assert!(er < e4 / 20.0, "Richardson {er:e} vs plain {e4:e}");
}
