//! The reported disturbance of model E against the load rapier integrated: at every row of
//! a single run, through releases (lock loads), slack flight and the first stop pulse of
//! every IPS, F_d and M_d (Newton–Euler on the row's state: the connections plus the lock
//! loads of the composite) against the satellite's momentum change over the rapier step
//! that contains the row (`Reference::step_loads`). rapier holds the applied load over the
//! step, so the two differ by the load's change within the step — |Ḟ|·(t − t_n), up to
//! |Ḟ|·h — plus the momentum difference's own O(h) (a difference quotient of the satellite's
//! velocity, centripetal terms of the composite included).

use crate::common;

use spinsat_rapier::{ReferenceSettings, simulate_detailed};
use spinsat_scenario::Scenario;

#[test]
fn reported_loads_are_what_rapier_integrated() {
    let scenario = Scenario::paper();
    let case = common::short_case(&scenario, "expand-te0.01", 0.115);
    let r = simulate_detailed(&scenario, &case, &ReferenceSettings::single(1e-5), &|_| {})
        .expect("runs");
    let rows = &r.trajectory.samples;
    assert_eq!(r.step_loads.len(), rows.len() - 1);
    assert!(r.pulses.len() >= 3);
    // Worst |ΔF_d|/(1.5·|Ḟ_d|·h) (and M_d's) outside and inside the pulses, |Ḟ| estimated
    // from the neighbouring rows (a central difference over 2e-5 s in the event windows,
    // 2e-3 s on the base grid), 1.5 for that estimate; plus rounding.
    let mut worst = [[0.0f64; 2]; 2];
    let mut in_pulse = 0;
    for (i, (s, l)) in rows.iter().zip(&r.step_loads).enumerate().skip(1) {
        assert!(l.t_start_s <= s.t_s + 1e-15 && s.t_s < l.t_start_s + l.step_s + 1e-15);
        let rate = |f: &dyn Fn(usize) -> nalgebra::Vector3<f64>| {
            let j = (i + 1).min(rows.len() - 1);
            (f(j) - f(i - 1)).norm() / (rows[j].t_s - rows[i - 1].t_s)
        };
        let bar = |rate: f64, x: f64| 1.5 * rate * l.step_s + 1e-9 * x + 1e-9;
        let df = (s.fd_n - l.fd_n).norm() / bar(rate(&|j| rows[j].fd_n), s.fd_n.norm());
        let dm = (s.md_n_m - l.md_n_m).norm() / bar(rate(&|j| rows[j].md_n_m), s.md_n_m.norm());
        let pulse = r
            .pulses
            .iter()
            .any(|p| s.t_s >= p.t_start_s && s.t_s < p.t_end_s);
        in_pulse += usize::from(pulse);
        let w = &mut worst[usize::from(pulse)];
        w[0] = w[0].max(df);
        w[1] = w[1].max(dm);
    }
    println!(
        "|Δ|/bar (F_d, M_d): outside pulses {:?}, in {in_pulse} pulse rows {:?}",
        worst[0], worst[1]
    );
    assert!(in_pulse > 60, "{in_pulse} rows in pulses");
    assert!(worst.iter().flatten().all(|&w| w <= 1.0), "{worst:?}");
}
