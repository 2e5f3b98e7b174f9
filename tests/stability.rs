//! Long-term spin stability (docs/physics.md §13), on the runs the report shows: the
//! nutation growth of the default fixture's deployed composites from the linearised coupled
//! model, held to long runs, and the energy-sink relation on the tuned fixture through the
//! whole flip, against its closed forms.

use spinsat::flight::{FlightStudy, TARGETS_DEG};
use spinsat_compare::{Law, asymmetry, audit, deployed_spinner, log_slope};
use spinsat_scenario::ModelKind;

fn study() -> &'static FlightStudy {
    crate::reference::flight()
}

/// Model U: the hinge swings in the mirror plane, so at linear order the nutation cannot
/// move it — the nutation mode's eigenvalue is on the imaginary axis, at the rigid body's
/// rate. The growth is of third order: two long runs at θ and 3θ grow at rates in the ratio
/// 9 (θ̇ = κθ³).
#[test]
fn stability_model_u_grows_at_third_order() {
    let g = study()
        .growth
        .iter()
        .find(|g| g.model == ModelKind::Unfold)
        .unwrap();
    println!(
        "{:?} rigid {} runs {:?} κ {:e} times {:?}",
        g.mode.eigenvalue, g.mode.rigid_rate_rad_s, g.runs, g.rate, g.times_s
    );
    assert!(
        g.mode.growth_rate_per_s().abs() <= 1e-10,
        "{}",
        g.mode.eigenvalue
    );
    assert!(
        (g.mode.eigenvalue.im - g.mode.rigid_rate_rad_s).abs() <= 1e-9 * g.mode.rigid_rate_rad_s
    );
    assert!(g.mode.residual <= 1e-12, "{:e}", g.mode.residual);
    assert_eq!(g.law, Law::Cubic);
    let [(t1, s1), (t2, s2)] = g.runs[..] else {
        panic!("two runs")
    };
    assert!(s1 > 0.0 && s2 > 0.0);
    let expected = (t2 / t1).powi(2);
    assert!(
        ((s2 / s1) / expected - 1.0).abs() <= 0.02,
        "ratio {} vs {expected}",
        s2 / s1
    );
    assert!(g.times_s.windows(2).all(|w| w[0] < w[1]) && g.times_s[0] > 1e5);
}

/// Model E: the IPS's motion along x is forced at first order; the linearised model's
/// growth rate is the slope of ln θ in the minute of flight after the deployment.
#[test]
fn stability_model_e_growth_rate_is_the_slope_of_its_flight() {
    let g = study()
        .growth
        .iter()
        .find(|g| g.model == ModelKind::Expand)
        .unwrap();
    println!(
        "{:?} rigid {} runs {:?} times {:?}",
        g.mode.eigenvalue, g.mode.rigid_rate_rad_s, g.runs, g.times_s
    );
    let sigma = g.mode.growth_rate_per_s();
    assert!(sigma > 0.0 && g.law == Law::Linear);
    let (_, slope) = g.runs[0];
    assert!(
        (slope / sigma - 1.0).abs() <= 0.05,
        "slope {slope} vs σ {sigma}"
    );
    // Up to 10° the law is the exponential within 2 %.
    let exp5 = (5f64.to_radians() / g.theta_deployed_rad).ln() / sigma;
    assert!((g.times_s[0] / exp5 - 1.0).abs() <= 0.02);
    assert_eq!(TARGETS_DEG.len(), g.times_s.len());
}

/// The tuned fixture: the energy-sink relation integrated with the run's own energy,
/// θ(T(θ0) + E(t) − E(0)), holds the simulated θ within 1 % from the settled deployment
/// through the flip; the early slope of ln θ is the linearised growth rate; the end state
/// is the closed form of a complete flip, ω_f = H/I_t and T_f/T_0, to what the remaining
/// cos²θ allows.
#[test]
fn stability_energy_sink_relation_through_the_flip() {
    let sink = &study().sink;
    let (s, case, t) = (&sink.scenario, &sink.case, &sink.trajectory);
    let a = asymmetry(s, case, t, None).unwrap();
    let e = audit(s, case, t).unwrap().series.energy_j();
    let i0 = a.t_s.partition_point(|&x| x < 2.0);
    let spinner = deployed_spinner(s, case, a.h_n_m_s[i0]);
    let predicted = spinner.predict(a.nutation_rad[i0], &e[i0..]);
    let worst = predicted
        .iter()
        .zip(&a.nutation_rad[i0..])
        .map(|(p, x)| ((p - x) / x).abs())
        .fold(0.0, f64::max);
    let end = a.nutation_rad.len() - 1;
    println!(
        "worst {worst:e}, θ {} → {}",
        a.nutation_rad[i0], a.nutation_rad[end]
    );
    assert!(worst <= 0.01, "energy-sink relation off by {worst}");
    let mode = spinsat_newton_euler::stability::nutation_mode(s, case, a.h_n_m_s[i0]).unwrap();
    let slope = log_slope(&a.t_s, &a.nutation_rad, 2.0, 10.0);
    println!("slope {slope} σ {}", mode.eigenvalue);
    assert!((slope / mode.growth_rate_per_s() - 1.0).abs() <= 0.05);
    assert!(a.nutation_rad[end] >= 85f64.to_radians());
    let (w_f, ratio_f) = spinner.flip(a.nutation_rad[i0]);
    let w_end = t.samples[end].bodies[0].w_rad_s.norm();
    let ratio_end = e[end] / e[i0];
    println!("ω {w_end} vs {w_f}, T/T0 {ratio_end} vs {ratio_f}");
    assert!((w_end / w_f - 1.0).abs() <= 5e-3);
    assert!((ratio_end / ratio_f - 1.0).abs() <= 5e-3);
}
