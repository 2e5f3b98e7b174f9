//! `spinsat scenario show`: the validated scenario and its derived quantities as text.

use std::fmt::Write;

use nalgebra::Matrix3;
use spinsat_scenario::{ModelKind, Pose, Scenario};

fn mat(j: &Matrix3<f64>) -> String {
    let off = j - Matrix3::from_diagonal(&j.diagonal());
    let diag = off.abs().max() <= 1e-12 * j.abs().max();
    if diag {
        format!("diag({:.6}, {:.6}, {:.6})", j[(0, 0)], j[(1, 1)], j[(2, 2)])
    } else {
        let rows: Vec<String> = (0..3)
            .map(|i| format!("[{:.6}, {:.6}, {:.6}]", j[(i, 0)], j[(i, 1)], j[(i, 2)]))
            .collect();
        format!("[{}]", rows.join(", "))
    }
}

/// Render the scenario report.
/// The text of `spinsat scenario show`.
pub fn render(s: &Scenario) -> String {
    let mut o = String::new();
    let sat = &s.satellite;
    let _ = writeln!(o, "scenario: {}", s.source);
    let _ = writeln!(o, "\nsatellite (B0: x = spin axis)");
    let _ = writeln!(o, "  mass                 {} kg", sat.mass_kg);
    let _ = writeln!(
        o,
        "  radius, height       {} m, {} m",
        sat.radius_m, sat.height_m
    );
    let _ = writeln!(
        o,
        "  J0                   {} kg·m²",
        mat(&sat.inertia_kg_m2)
    );
    let w = sat.omega0_rad_s;
    let _ = writeln!(
        o,
        "  omega0 (B0)          ({}, {}, {}) rad/s",
        w.x, w.y, w.z
    );
    let _ = writeln!(
        o,
        "\nIPS: {} × {} kg, evenly spaced about x",
        s.ips.count, s.ips.mass_kg
    );
    let u = &s.unfold;
    let _ = writeln!(o, "\nmodel U (spring-hinge unfolding)");
    let _ = writeln!(
        o,
        "  pack                 cuboid {} × {} × {} m, CoM {} m from the hinge at {} m",
        u.pack_length_m, u.pack_width_m, u.pack_thickness_m, u.com_lever_m, u.hinge_radius_m
    );
    let _ = writeln!(
        o,
        "  pack J (central, B1) {} kg·m²",
        mat(&s.unfold_pack_mass_properties(0).inertia_kg_m2)
    );
    let ih = s.unfold_hinge_inertia_kg_m2();
    let _ = writeln!(o, "  I_h (hinge line)     {ih:.7} kg·m²");
    let _ = writeln!(
        o,
        "  spring               K = {} s⁻², Ξ = {} s⁻¹  →  k = {:.4} N·m/rad, c = {:.4} N·m·s/rad",
        u.stiffness_per_s2,
        u.damping_per_s,
        ih * u.stiffness_per_s2,
        ih * u.damping_per_s
    );
    let _ = writeln!(
        o,
        "  stowed angle α0      {:.6} rad ({}°)",
        u.stowed_angle_rad,
        u.stowed_angle_rad.to_degrees()
    );
    let e = &s.expand;
    let ips_j = s.expand_ips_mass_properties().inertia_kg_m2;
    let _ = writeln!(o, "\nmodel E (spring expansion)");
    let _ = writeln!(
        o,
        "  IPS                  {:?}, R_s = {} m, J = {} kg·m²",
        e.shape,
        e.sphere_radius_m,
        mat(&ips_j)
    );
    let _ = writeln!(
        o,
        "  stowed / anchor / tie  {} m / {} m / {} m (taut length {} m)",
        e.stowed_radius_m, e.anchor_radius_m, e.tie_radius_m, e.tie_length_m
    );
    let _ = writeln!(
        o,
        "  K_fr, K_τq (diag)    {:?} N/m, {:?} N·m/rad",
        e.stiffness.fixed_view::<3, 3>(0, 0).diagonal().as_slice(),
        e.stiffness.fixed_view::<3, 3>(3, 3).diagonal().as_slice()
    );
    let _ = writeln!(
        o,
        "  Ξ_fr, Ξ_τq (diag)    {:?} N·s/m, {:?} N·m·s/rad",
        e.damping.fixed_view::<3, 3>(0, 0).diagonal().as_slice(),
        e.damping.fixed_view::<3, 3>(3, 3).diagonal().as_slice()
    );
    let _ = writeln!(
        o,
        "  stop                 k = {:e} N/m, c = {:e} N·s/m",
        e.stop_stiffness_n_per_m, e.stop_damping_n_s_per_m
    );

    let (m_tot, _, _) = s.composite(ModelKind::Unfold, Pose::Stowed);
    let _ = writeln!(o, "\ntotal mass {m_tot} kg");
    let _ = writeln!(
        o,
        "composite inertia about the system CoM, in B0 (kg·m²); spin-axis ratio J_x / max(J_y, J_z):"
    );
    let bare = sat.inertia_kg_m2;
    let mut rows = vec![("bare satellite", bare)];
    for (label, m, p) in [
        ("U stowed", ModelKind::Unfold, Pose::Stowed),
        ("U deployed", ModelKind::Unfold, Pose::Deployed),
        ("E stowed", ModelKind::Expand, Pose::Stowed),
        ("E deployed", ModelKind::Expand, Pose::Deployed),
    ] {
        rows.push((label, s.composite(m, p).2));
    }
    for (label, j) in rows {
        let ratio = j[(0, 0)] / j[(1, 1)].max(j[(2, 2)]);
        let axis = if ratio < 1.0 { "minor" } else { "major" };
        let _ = writeln!(
            o,
            "  {label:<15} {}  ratio {ratio:.4} ({axis} axis)",
            mat(&j)
        );
    }
    let _ = writeln!(o, "\ncases");
    cases(&mut o, s, &s.cases);
    if !s.covers.is_empty() {
        let _ = writeln!(
            o,
            "\ncovers (rigid with B0 until they separate along e_k; only flights carry them)"
        );
        for (c, cover) in s.covers.iter().enumerate() {
            let (mp, com) = s.cover_mass_properties(c);
            let _ = writeln!(
                o,
                "  cover{} over ips{}  {} kg, CoM {} m (B0), J {} kg·m², separates at {} m/s",
                c + 1,
                cover.ips + 1,
                cover.mass_kg,
                vec3(&com),
                mat(&mp.inertia_kg_m2),
                cover.separation_speed_m_s
            );
        }
    }
    if !s.flights.is_empty() {
        let _ = writeln!(
            o,
            "\nflights (stowed flight, covers separate, deployment, free flight)"
        );
        cases(&mut o, s, &s.flights);
    }
    o
}

/// A time as a person writes it (the release instants are sums, 0.060000000000000005).
fn time(t: f64) -> String {
    let r = format!("{:.9}", t);
    let r = r.trim_end_matches('0').trim_end_matches('.');
    r.to_string()
}

fn vec3(v: &nalgebra::Vector3<f64>) -> String {
    format!("({}, {}, {})", time(v.x), time(v.y), time(v.z))
}

fn cases(o: &mut String, s: &spinsat_scenario::Scenario, list: &[spinsat_scenario::Case]) {
    for c in list {
        let releases: Vec<String> = c
            .release_times_s(s.ips.count)
            .iter()
            .map(|t| {
                if t.is_finite() {
                    time(*t)
                } else {
                    "never".into()
                }
            })
            .collect();
        let _ = writeln!(
            o,
            "  {:<15} model {:<6} te = {} s, end {} s, output step {} s, releases at [{}] s{}",
            c.name,
            c.model.as_str(),
            c.interval_s,
            c.end_s,
            c.output_step_s,
            releases.join(", "),
            if c.latch {
                ", hinges latch at α = 0"
            } else {
                ""
            }
        );
        for (k, i) in c.ips.iter().enumerate() {
            if i.is_nominal(s.ips.mass_kg) {
                continue;
            }
            let mut what = Vec::new();
            if i.stuck {
                what.push("stuck (never released)".to_string());
            }
            if i.release_delay_s != 0.0 {
                what.push(format!("released {} s late", i.release_delay_s));
            }
            if i.stiffness_scale != 1.0 {
                what.push(format!("spring × {}", i.stiffness_scale));
            }
            if i.damping_scale != 1.0 {
                what.push(format!("damper × {}", i.damping_scale));
            }
            if i.mass_kg != s.ips.mass_kg {
                what.push(format!("mass {} kg", i.mass_kg));
            }
            let _ = writeln!(o, "    ips{}: {}", k + 1, what.join(", "));
        }
        if let Some(f) = &c.flight {
            let seps: Vec<String> = f.separation_s.iter().map(|t| time(*t)).collect();
            let _ = writeln!(
                o,
                "    covers separate at [{}] s, deployment from {} s",
                seps.join(", "),
                time(f.deploy_s)
            );
        }
    }
}
