//! The maximal-coordinate variant of model U (revolute impulse joints, ForceBased motor as
//! the hinge spring, packs part of the satellite's body until release) against the
//! reduced-coordinate reference: the same physics, so it converges to the same motion, at
//! first order and 10–100× less accurate per step (rapier-0.36.md).

use crate::common;

use spinsat_rapier::{JointKind, ReferenceSettings, simulate};
use spinsat_scenario::{Scenario, Trajectory};

fn max_spin_diff(a: &Trajectory, b: &Trajectory) -> f64 {
    a.samples
        .iter()
        .zip(&b.samples)
        .map(|(a, b)| (a.bodies[0].w_rad_s - b.bodies[0].w_rad_s).norm())
        .fold(0.0, f64::max)
}

#[test]
fn reference_impulse_joints() {
    let scenario = Scenario::paper();
    let case = common::short_case(&scenario, "unfold-te0.01", 0.5);
    // Richardson of 1e-3 and 1e-4: ~1e-6 rad/s here.
    let reference = ReferenceSettings {
        dt_s: 1e-4,
        ..Default::default()
    };
    let reference = simulate(&scenario, &case, &reference).expect("runs");
    let mut errs = Vec::new();
    for dt in [1e-4, 1e-5] {
        let s = ReferenceSettings {
            joints: JointKind::Impulse,
            ..ReferenceSettings::single(dt)
        };
        let traj = simulate(&scenario, &case, &s).expect("runs");
        assert_eq!(traj.times_s(), reference.times_s());
        errs.push(max_spin_diff(&traj, &reference));
    }
    let mb = simulate(&scenario, &case, &ReferenceSettings::single(1e-4)).expect("runs");
    let mb_err = max_spin_diff(&mb, &reference);
    assert!(
        errs[1] < 5e-3,
        "impulse joints at 1e-5 s: {:e} rad/s",
        errs[1]
    );
    let p = common::order(errs[0], errs[1], 10.0);
    assert!(
        (0.8..1.2).contains(&p),
        "order {p} ({:e} → {:e})",
        errs[0],
        errs[1]
    );
    assert!(
        errs[0] > 5.0 * mb_err,
        "impulse {:e} vs multibody {mb_err:e} at 1e-4 s",
        errs[0]
    );
}
