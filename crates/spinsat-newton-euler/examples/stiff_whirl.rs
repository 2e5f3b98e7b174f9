//! Why model E costs what it costs: a point mass (2 kg) on the model-E stop (k = 1e8 N/m,
//! c = 2.828e4 N·s/m, taut length 0.3 m) whose anchor turns at 10 rad/s on a 0.6 m
//! circle, i.e. an IPS on its taut tie. Integrated with the crate's Dormand–Prince 5(4)
//! over 0.5 s in two sets of coordinates of the same motion:
//!
//! * **inertial** (as model E is written): the tie direction û turns at 10 rad/s;
//! * **rotating** with the anchor (centrifugal and Coriolis terms added): û turns only as
//!   fast as the mass swings about its steady whirl.
//!
//! `cargo run --release -p spinsat-newton-euler --example stiff_whirl [c_stop]`
//!
//! The numbers are quoted in docs/performance.md: in inertial coordinates the step is
//! accuracy-bound (≈ 3.6e-5 s at rtol 1e-8) whatever the swing; in rotating coordinates a
//! steady whirl reaches the explicit stability bound (≈ 4.7e-4 s) and the step falls back
//! towards the inertial one as the swing grows. The stiff eigenvalue is the same in both.

use nalgebra::Vector3;
use spinsat_newton_euler::SimError;
use spinsat_newton_euler::ode::{HybridSystem, Integration, Method, Output};

const OMEGA: f64 = 10.0;
const ANCHOR_RADIUS: f64 = 0.6;
const TIE: f64 = 0.3;
const K_STOP: f64 = 1e8;
const MASS: f64 = 2.0;

struct Whirl {
    rotating: bool,
    c_stop: f64,
}

impl HybridSystem for Whirl {
    fn dim(&self) -> usize {
        6
    }

    fn deriv(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let x = Vector3::new(y[0], y[1], y[2]);
        let v = Vector3::new(y[3], y[4], y[5]);
        let w = Vector3::z() * OMEGA;
        let (anchor, anchor_v) = if self.rotating {
            (Vector3::x() * ANCHOR_RADIUS, Vector3::zeros())
        } else {
            let (s, c) = (OMEGA * t).sin_cos();
            (
                Vector3::new(c, s, 0.0) * ANCHOR_RADIUS,
                Vector3::new(-s, c, 0.0) * (ANCHOR_RADIUS * OMEGA),
            )
        };
        let d = x - anchor;
        let u = d / d.norm();
        let stretch = d.norm() - TIE;
        let tension = K_STOP * stretch + self.c_stop * u.dot(&(v - anchor_v));
        let mut a = if stretch > 0.0 && tension > 0.0 {
            -u * (tension / MASS)
        } else {
            Vector3::zeros()
        };
        if self.rotating {
            a -= 2.0 * w.cross(&v) + w.cross(&w.cross(&x));
        }
        dy[..3].copy_from_slice(v.as_slice());
        dy[3..].copy_from_slice(a.as_slice());
    }

    fn check(&self, _t: f64, _y: &[f64]) -> Result<(), SimError> {
        Ok(())
    }
}

/// Only the end state is wanted.
struct End(bool);

impl<S> Output<S> for End {
    fn next_time(&self) -> Option<f64> {
        (!self.0).then_some(0.5)
    }
    fn record(&mut self, _sys: &mut S, _t: f64, _y: &[f64]) -> Result<(), SimError> {
        self.0 = true;
        Ok(())
    }
}

fn main() {
    let c_stop: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("c_stop is a number"))
        .unwrap_or(2.828e4);
    // Steady whirl: the stop carries the centripetal force m Ω² r.
    let r = ANCHOR_RADIUS + TIE;
    let r = r + MASS * OMEGA * OMEGA * r / K_STOP;
    println!("c_stop = {c_stop} N·s/m; steps over 0.5 s (rejected)");
    println!(
        "{:<10} {:>8} {:>22} {:>22}",
        "rtol", "swing", "inertial coordinates", "rotating coordinates"
    );
    for rtol in [1e-8, 1e-10] {
        for swing in [0.0, 0.03, 0.3, 1.0] {
            let mut cells = Vec::new();
            for rotating in [false, true] {
                let mut sys = Whirl { rotating, c_stop };
                let v_t = if rotating { swing } else { OMEGA * r + swing };
                let mut y = vec![r, 0.0, 0.0, 0.0, v_t, 0.0];
                let method = Method::Dopri5 {
                    rtol,
                    atol: rtol / 10.0,
                    max_step_s: 1.0,
                };
                let span = Integration {
                    method,
                    t0_s: 0.0,
                    t_end_s: 0.5,
                    stops_s: &[],
                    budget: Default::default(),
                };
                let st = span
                    .run(&mut sys, &mut y, &mut |_, _, _| {}, &mut End(false))
                    .expect("the whirl integrates");
                cells.push(format!("{} ({})", st.steps, st.rejected));
            }
            println!(
                "{:<10e} {:>6} m/s {:>22} {:>22}",
                rtol, swing, cells[0], cells[1]
            );
        }
    }
}
