//! Convergence of the integrators: classical RK4 shows its order 4 by step halving on
//! both models — on model E only because every tightening and slackening of the stop is
//! located as an event and the step restarted there — and the adaptive default reaches
//! 1e-10 on the final state against a much tighter run, as do the fast settings of the
//! performance targets (1e-10 for model U at rtol 1e-10, 1e-8 for model E at rtol 1e-7).

use spinsat_newton_euler::{Model, Settings, simulate};
use spinsat_scenario::{Scenario, Trajectory};

/// The final ω0 and every IPS position relative to the satellite.
fn final_state(t: &Trajectory) -> Vec<f64> {
    let s = t.samples.last().unwrap();
    let mut v: Vec<f64> = s.bodies[0].w_rad_s.iter().copied().collect();
    for b in &s.bodies[1..] {
        v.extend((b.r_m - s.bodies[0].r_m).iter());
    }
    v
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn convergence_rk4_is_fourth_order() {
    let s = Scenario::paper();
    for (name, h) in [("unfold-te0.01", 2e-3), ("expand-te0.01", 2e-5)] {
        let case = s.case(name).unwrap();
        let x: Vec<Vec<f64>> = [h, h / 2.0, h / 4.0]
            .iter()
            .map(|&h| final_state(&simulate(&s, case, Model::Coupled, &Settings::rk4(h)).unwrap()))
            .collect();
        let (d1, d2) = (max_diff(&x[0], &x[1]), max_diff(&x[1], &x[2]));
        let order = (d1 / d2).log2();
        println!("{name}: RK4 h = {h:e}: differences {d1:.3e}, {d2:.3e}, order {order:.3}");
        assert!((order - 4.0).abs() <= 0.2, "{name}: measured order {order}");
    }
}

#[test]
fn convergence_adaptive_default_and_fast_settings_reach_their_bars() {
    let s = Scenario::paper();
    for name in [
        "unfold-te0.01",
        "unfold-te0.4",
        "expand-te0.01",
        "expand-te0.08",
    ] {
        let case = s.case(name).unwrap();
        let tight = final_state(
            &simulate(&s, case, Model::Coupled, &Settings::adaptive(1e-14, 1e-15)).unwrap(),
        );
        // The default, and the fast settings docs/performance.md and the README quote for
        // the performance targets: 1e-10 for model U at rtol 1e-10, 1e-8 for model E at
        // rtol 1e-7.
        let (fast_rtol, fast_bar) = if name.starts_with("unfold") {
            (1e-10, 1e-10)
        } else {
            (1e-7, 1e-8)
        };
        for (label, settings, bar) in [
            ("default", Settings::default(), 1e-10),
            (
                "fast",
                Settings::adaptive(fast_rtol, fast_rtol / 10.0),
                fast_bar,
            ),
        ] {
            let d = final_state(&simulate(&s, case, Model::Coupled, &settings).unwrap());
            // Relative per quantity: |ω0| ≈ 10 rad/s, IPS offsets ≈ 1 m.
            let w_err = max_diff(&d[..3], &tight[..3]) / 10.0;
            let r_err = max_diff(&d[3..], &tight[3..]);
            println!("{name}: {label} vs tight: ω0 {w_err:.2e} (rel), IPS offsets {r_err:.2e} m");
            assert!(
                w_err < bar && r_err < bar,
                "{name}, {label}: {w_err:e} {r_err:e} (bar {bar:e})"
            );
        }
    }
}
