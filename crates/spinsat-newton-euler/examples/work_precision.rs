//! Work–precision of the integrators on the paper's cases: for each coupled case and each
//! setting, the final-state error against a rtol = 1e-14 run and the work counters
//! (accepted steps, rejected steps, derivative evaluations — Jacobians included — and
//! located events). Radau IIA runs model E in the satellite's frame (docs/physics.md §8).
//!
//! `cargo run --release -p spinsat-newton-euler --example work_precision [case…]`
//!
//! The error is the one the performance targets use: max over the final ω0 components
//! divided by |ω0| and over every IPS offset r_k − r_0 (metres, offsets ≈ 1 m), i.e. the
//! relative accuracy of the final state. Wall time is measured by the criterion
//! benchmarks (`cargo bench --bench models`), not here.

use spinsat_newton_euler::{Model, Settings, simulate_with_stats};
use spinsat_scenario::{Scenario, Trajectory};

fn final_state(t: &Trajectory) -> (Vec<f64>, f64) {
    let s = t.samples.last().expect("a trajectory has rows");
    let w = s.bodies[0].w_rad_s;
    let mut v: Vec<f64> = w.iter().copied().collect();
    for b in &s.bodies[1..] {
        v.extend((b.r_m - s.bodies[0].r_m).iter());
    }
    (v, w.norm())
}

fn error(a: &(Vec<f64>, f64), b: &(Vec<f64>, f64)) -> f64 {
    let d = |i: usize| (a.0[i] - b.0[i]).abs();
    let w = (0..3).map(d).fold(0.0, f64::max) / b.1;
    (3..a.0.len()).map(d).fold(w, f64::max)
}

fn main() {
    let s = Scenario::paper();
    let wanted: Vec<String> = std::env::args().skip(1).collect();
    for case in s
        .cases
        .iter()
        .filter(|c| wanted.is_empty() || wanted.contains(&c.name))
    {
        let (tight, _) =
            simulate_with_stats(&s, case, Model::Coupled, &Settings::adaptive(1e-14, 1e-15))
                .expect("the paper cases run");
        let tight = final_state(&tight);
        println!("{} (end {} s)", case.name, case.end_s);
        println!(
            "  {:<22} {:>10} {:>8} {:>8} {:>9} {:>7}",
            "setting", "error", "steps", "rejected", "evals", "events"
        );
        let mut settings: Vec<(String, Settings)> = [1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12]
            .iter()
            .map(|&r| {
                (
                    format!("dopri5 rtol {r:e}"),
                    Settings::adaptive(r, r / 10.0),
                )
            })
            .collect();
        settings.extend([1e-6, 1e-8, 1e-10, 1e-12].iter().map(|&r| {
            (
                format!("radau5 rtol {r:e}"),
                Settings::implicit(r, r / 10.0),
            )
        }));
        let rk4: &[f64] = if case.name.starts_with("unfold") {
            &[4e-3, 2e-3, 1e-3, 5e-4]
        } else {
            &[4e-5, 2e-5, 1e-5, 5e-6]
        };
        settings.extend(
            rk4.iter()
                .map(|&h| (format!("rk4 h {h:e}"), Settings::rk4(h))),
        );
        for (label, set) in settings {
            match simulate_with_stats(&s, case, Model::Coupled, &set) {
                Ok((t, st)) => println!(
                    "  {label:<22} {:>10.2e} {:>8} {:>8} {:>9} {:>7}",
                    error(&final_state(&t), &tight),
                    st.steps,
                    st.rejected,
                    st.evals,
                    st.events
                ),
                Err(e) => println!("  {label:<22} failed: {e}"),
            }
        }
    }
}
