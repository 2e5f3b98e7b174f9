//! Model E conserves linear momentum to rounding (every connection is an exact
//! action–reaction pair applied by the crate, and rapier's symplectic Euler keeps Σ m v for
//! equal and opposite forces) and angular momentum about the system CoM to first order (the
//! orbital part exactly, the spins to the gyroscopic step's accuracy); its energy (kinetic +
//! spring + stop potential recomputed from the states) never rises beyond the integrator's
//! O(h) oscillation inside the stop pulses. Momenta are recomputed with
//! `spinsat_scenario`'s closed-form mass properties.

use crate::common;

use spinsat_rapier::{ReferenceSettings, simulate};
use spinsat_scenario::{ModelKind, Scenario};

#[test]
fn conservation_expand() {
    let scenario = Scenario::paper();
    // Through the first bounces of all three IPS.
    let case = common::short_case(&scenario, "expand-te0.01", 0.15);
    // A single run (Richardson would extrapolate the conserved quantities' errors too).
    let settings = ReferenceSettings {
        expand_pulse_refinement: 100,
        expand_richardson: false,
        ..Default::default()
    };
    let traj = simulate(&scenario, &case, &settings).expect("runs");
    let (p0, h0) = common::momenta(&scenario, ModelKind::Expand, &traj.samples[0].bodies);
    let mut dp: f64 = 0.0;
    let mut dh: f64 = 0.0;
    let mut rise: f64 = 0.0;
    let energy = |i: usize| {
        let s = &traj.samples[i];
        let mut e = s.e_spring_j;
        for (b, body) in s.bodies.iter().enumerate() {
            let (m, j) = common::body_mass_properties(&scenario, ModelKind::Expand, b);
            e += 0.5 * m * body.v_m_s.norm_squared() + 0.5 * body.w_rad_s.dot(&(j * body.w_rad_s));
        }
        e
    };
    let e0 = energy(0);
    let mut low = e0;
    for (i, s) in traj.samples.iter().enumerate() {
        let (p, h) = common::momenta(&scenario, ModelKind::Expand, &s.bodies);
        dp = dp.max((p - p0).norm());
        dh = dh.max((h - h0).norm() / h0.norm());
        let e = energy(i);
        rise = rise.max(e - low);
        low = low.min(e);
    }
    assert!(dp < 1e-9, "|ΔP| = {dp:e} kg·m/s");
    assert!(dh < 1e-6, "|ΔH|/|H0| = {dh:e}");
    // A first-pulse energy of ~25 J resolved with ω_n h ≈ 7e-4: rises of 1e-2 J at most.
    assert!(
        rise < 1e-5 * e0,
        "energy rose by {rise:e} J (E0 = {e0:.1} J)"
    );
    // The IPS left and the stop caught them: every tie ends close to its taut length.
    let last = traj.samples.last().expect("rows");
    for k in 0..scenario.ips.count {
        let r = last.bodies[k + 1].r_m - last.bodies[0].r_m;
        assert!(
            r.norm() > 0.8 && r.norm() < 0.95,
            "IPS {} at {} m",
            k + 1,
            r.norm()
        );
    }
}
