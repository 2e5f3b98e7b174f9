//! The deployed steady spin linearised (docs/physics.md §13).

use spinsat_newton_euler::stability::nutation_mode;
use spinsat_scenario::{Override, PAPER_FIXTURE_TOML, Scenario};

#[test]
fn stability_explore() {
    for kx in [150.0, 250.0] {
        for cx in [10.0, 20.0, 40.0, 80.0, 150.0] {
            let o = vec![
                Override::parse(&format!("expand.stiffness.force_disp_n_per_m=[[{kx},0.0,0.0],[0.0,1.0e5,0.0],[0.0,0.0,1.0e5]]")).unwrap(),
                Override::parse(&format!("expand.damping.force_disp_n_s_per_m=[[{cx},0.0,0.0],[0.0,900.0,0.0],[0.0,0.0,900.0]]")).unwrap(),
                Override::parse("expand.tie_length_m=0.45").unwrap(),
                Override::parse("expand.stiffness.torque_rot_n_m_per_rad=1.0e4").unwrap(),
                Override::parse("expand.damping.torque_rot_n_m_s_per_rad=69.0").unwrap(),
            ];
            let s = Scenario::from_toml_str_with(PAPER_FIXTURE_TOML, "x", &o).unwrap();
            let case = s.case("expand-te0.01").unwrap();
            let m = nutation_mode(&s, case, 296.6125).unwrap();
            println!(
                "kx {kx} cx {cx}: σ {:.4e} f {:.3} rigid {:.3} r {:.5} res {:.1e}",
                m.eigenvalue.re, m.eigenvalue.im, m.rigid_rate_rad_s, m.ips_radius_m, m.residual
            );
        }
    }
}
