//! The scenario section: paper Table 1 beside the fixture's values, the project's
//! defaults, the derived inertias and the working conditions.

use std::fmt::Write;

use nalgebra::{Matrix3, Vector3};
use spinsat_scenario::{ModelKind, Pose, Scenario};

use spinsat_compare::{fmt_sig, fmt_trim};

fn num(x: f64) -> String {
    fmt_trim(x, 6)
}

fn vec3(v: &Vector3<f64>) -> String {
    format!("({}, {}, {})", num(v.x), num(v.y), num(v.z))
}

/// A 3×3 inertia as `diag(a, b, c)` when its off-diagonal part is round-off, else rows.
pub(crate) fn mat(j: &Matrix3<f64>) -> String {
    let off = j - Matrix3::from_diagonal(&j.diagonal());
    if off.abs().max() <= 1e-12 * j.abs().max() {
        format!(
            "diag({}, {}, {})",
            num(j[(0, 0)]),
            num(j[(1, 1)]),
            num(j[(2, 2)])
        )
    } else {
        let rows: Vec<String> = (0..3)
            .map(|i| {
                format!(
                    "[{}, {}, {}]",
                    num(j[(i, 0)]),
                    num(j[(i, 1)]),
                    num(j[(i, 2)])
                )
            })
            .collect();
        format!("[{}]", rows.join(", "))
    }
}

/// A 3×3 block of a 6×6 connection matrix: `s·I` when isotropic, else the full block.
fn block(m: &nalgebra::Matrix6<f64>, r: usize, c: usize) -> String {
    let b: Matrix3<f64> = m.fixed_view::<3, 3>(r, c).into_owned();
    let s = b[(0, 0)];
    if (b - Matrix3::identity() * s).abs().max() == 0.0 {
        if s == 0.0 {
            "0".into()
        } else {
            format!("{}·I", num(s))
        }
    } else {
        mat(&b)
    }
}

/// "paper Table 1" when the fixture's value is the paper's, else says it differs.
fn table1(matches: bool, paper: &str) -> String {
    if matches {
        "paper Table 1".into()
    } else {
        format!("fixture (paper Table 1: {paper})")
    }
}

/// The spin-axis ratio J_x / max(J_y, J_z) and which principal axis x is.
pub(crate) fn spin_axis(j: &Matrix3<f64>) -> (f64, &'static str) {
    let (jx, jy, jz) = (j[(0, 0)], j[(1, 1)], j[(2, 2)]);
    let axis = if jx < jy.min(jz) {
        "minor"
    } else if jx > jy.max(jz) {
        "major"
    } else {
        "intermediate"
    };
    (jx / jy.max(jz), axis)
}

/// The scenario section (markdown, starting with a level-2 heading).
pub(crate) fn render(s: &Scenario, fixture_label: &str) -> String {
    let mut o = String::new();
    let sat = &s.satellite;
    let _ = writeln!(o, "## 1. Scenario\n");
    let _ = writeln!(
        o,
        "Fixture: {fixture_label}. Paper Table 1 where the paper gives a value; everything else is a documented default of this project (docs/physics.md §2), chosen because the paper is silent. Frames: B0 satellite body frame, x = cylinder axis = spin axis.\n"
    );
    let _ = writeln!(o, "| group | quantity | value | source |");
    let _ = writeln!(o, "|---|---|---|---|");
    let mut row = |g: &str, q: &str, v: String, src: String| {
        let _ = writeln!(o, "| {g} | {q} | {v} | {src} |");
    };
    let w0 = sat.omega0_rad_s;
    let euler = Vector3::new(
        sat.euler_rad[0].to_degrees(),
        sat.euler_rad[1].to_degrees(),
        sat.euler_rad[2].to_degrees(),
    );
    row(
        "satellite",
        "mass m0",
        format!("{} kg", num(sat.mass_kg)),
        table1(sat.mass_kg == 150.0, "150 kg"),
    );
    row(
        "satellite",
        "height, radius (solid cylinder about x)",
        format!("{} m, {} m", num(sat.height_m), num(sat.radius_m)),
        table1(sat.height_m == 1.7 && sat.radius_m == 0.6, "1.7 m, 0.6 m"),
    );
    row(
        "satellite",
        "initial position r0, velocity v0 (N)",
        format!(
            "{} m, {} m/s",
            vec3(&sat.position_m),
            vec3(&sat.velocity_m_s)
        ),
        table1(
            sat.position_m == Vector3::zeros() && sat.velocity_m_s == Vector3::zeros(),
            "0, 0",
        ),
    );
    row(
        "satellite",
        "initial Euler angles (yaw, pitch, roll)",
        format!("{} deg", vec3(&euler)),
        table1(euler == Vector3::zeros(), "0"),
    );
    row(
        "satellite",
        "initial angular velocity ω0 (B0)",
        format!("{} rad/s", vec3(&w0)),
        table1(
            w0 == Vector3::new(10.0, 0.03, 0.03),
            "(10, 0.03, 0.03) rad/s",
        ),
    );
    row(
        "IPS",
        "number n, mass m_k",
        format!("{}, {} kg", s.ips.count, num(s.ips.mass_kg)),
        table1(s.ips.count == 3 && s.ips.mass_kg == 2.0, "3, 2 kg"),
    );
    row(
        "IPS",
        "angular velocity of a stowed IPS",
        "0 relative to the satellite (co-rotating)".into(),
        "paper Table 1 (\"0\", read as relative: an absolute 0 would be an impulse at release)"
            .into(),
    );
    let u = &s.unfold;
    let d = "default (fixture)".to_string();
    row(
        "U hinge",
        "hinge line, lever",
        format!(
            "through {} m·e_k along x; pack CoM {} m from it",
            num(u.hinge_radius_m),
            num(u.com_lever_m)
        ),
        d.clone(),
    );
    row(
        "U hinge",
        "pack (cuboid, x × lever × thickness)",
        format!(
            "{} × {} × {} m",
            num(u.pack_length_m),
            num(u.pack_width_m),
            num(u.pack_thickness_m)
        ),
        d.clone(),
    );
    row(
        "U hinge",
        "stowed angle α0 (α = 0 deployed)",
        format!("{} deg", num(u.stowed_angle_rad.to_degrees())),
        d.clone(),
    );
    let ih = s.unfold_hinge_inertia_kg_m2();
    row(
        "U hinge",
        "spring K, damping Ξ (paper eq. 8)",
        format!(
            "K = {} s⁻², Ξ = {} s⁻¹ → k = I_h·K = {} N·m/rad, c = I_h·Ξ = {} N·m·s/rad",
            num(u.stiffness_per_s2),
            num(u.damping_per_s),
            fmt_sig(ih * u.stiffness_per_s2, 5),
            fmt_sig(ih * u.damping_per_s, 4)
        ),
        d.clone(),
    );
    let e = &s.expand;
    row(
        "E spring",
        "inflated IPS",
        format!(
            "{:?}, R_s = {} m, J = {} kg·m²",
            e.shape,
            num(e.sphere_radius_m),
            mat(&s.expand_ips_mass_properties().inertia_kg_m2)
        ),
        d.clone(),
    );
    row(
        "E spring",
        "stowed CoM, anchor ξ_k, tie point a_k, taut tie length L_max",
        format!(
            "{} m, {} m, {} m (·e_k), {} m",
            num(e.stowed_radius_m),
            num(e.anchor_radius_m),
            num(e.tie_radius_m),
            num(e.tie_length_m)
        ),
        d.clone(),
    );
    row(
        "E spring",
        "stiffness K_fr, K_fq, K_τr, K_τq (paper eq. 11)",
        format!(
            "{} N/m, {} N/rad, {} N, {} N·m/rad",
            block(&e.stiffness, 0, 0),
            block(&e.stiffness, 0, 3),
            block(&e.stiffness, 3, 0),
            block(&e.stiffness, 3, 3)
        ),
        d.clone(),
    );
    row(
        "E spring",
        "damping Ξ_fr, Ξ_fq, Ξ_τr, Ξ_τq",
        format!(
            "{} N·s/m, {} N·s/rad, {} N·s, {} N·m·s/rad",
            block(&e.damping, 0, 0),
            block(&e.damping, 0, 3),
            block(&e.damping, 3, 0),
            block(&e.damping, 3, 3)
        ),
        d.clone(),
    );
    row(
        "E stop",
        "membrane stop (tension-only tie) k_stop, c_stop",
        format!(
            "{} N/m, {} N·s/m",
            num(e.stop_stiffness_n_per_m),
            num(e.stop_damping_n_s_per_m)
        ),
        d,
    );

    let _ = writeln!(o, "\n### Derived mass properties\n");
    let pack = s.unfold_pack_mass_properties(0);
    let _ = writeln!(
        o,
        "J0 = {} kg·m² (satellite, about its CoM, B0). U pack: central J (IPS 1, B1) = {} kg·m², inertia about the hinge line I_h = J_xx + m_k·d² = {} kg·m². E sphere: J = {} kg·m².\n",
        mat(&sat.inertia_kg_m2),
        mat(&pack.inertia_kg_m2),
        fmt_sig(ih, 7),
        mat(&s.expand_ips_mass_properties().inertia_kg_m2)
    );
    let _ = writeln!(
        o,
        "Composite inertia about the system CoM, in B0. J_t = max(J_yy, J_zz); the spin axis x is the minor axis when J_x / J_t < 1.\n"
    );
    let _ = writeln!(
        o,
        "| configuration | total mass (kg) | J_xx (kg·m²) | J_yy (kg·m²) | J_zz (kg·m²) | J_x / J_t | spin axis |"
    );
    let _ = writeln!(o, "|---|---:|---:|---:|---:|---:|---|");
    let mut rows = vec![("bare satellite", sat.mass_kg, sat.inertia_kg_m2)];
    for (label, m, p) in [
        ("U stowed", ModelKind::Unfold, Pose::Stowed),
        ("U deployed", ModelKind::Unfold, Pose::Deployed),
        ("E stowed", ModelKind::Expand, Pose::Stowed),
        ("E deployed", ModelKind::Expand, Pose::Deployed),
    ] {
        let (mass, _, j) = s.composite(m, p);
        rows.push((label, mass, j));
    }
    let mut all_minor = true;
    for (label, mass, j) in &rows {
        let (ratio, axis) = spin_axis(j);
        all_minor &= axis == "minor";
        let _ = writeln!(
            o,
            "| {label} | {} | {} | {} | {} | {} | {axis} |",
            num(*mass),
            fmt_sig(j[(0, 0)], 5),
            fmt_sig(j[(1, 1)], 5),
            fmt_sig(j[(2, 2)], 5),
            fmt_sig(ratio, 3)
        );
    }
    if all_minor {
        let _ = writeln!(
            o,
            "\nThe spin axis is the minor axis in every configuration: with energy dissipation such a spin is unstable in the long run (nutation grows), though not within these few seconds."
        );
    }

    let _ = writeln!(o, "\n### Working conditions\n");
    let _ = writeln!(
        o,
        "| case | model | te (s) | releases (s) | end (s) | output step (s) | extra rows after events |"
    );
    let _ = writeln!(o, "|---|---|---:|---|---:|---:|---|");
    for c in &s.cases {
        let releases: Vec<String> = c
            .release_times_s(s.ips.count)
            .iter()
            .map(|t| {
                if t.is_finite() {
                    fmt_trim(*t, 6)
                } else {
                    "never (stuck)".into()
                }
            })
            .collect();
        let extra = match c.event_step_s {
            Some(h) => format!(
                "every {} s for {} s",
                fmt_trim(h, 4),
                fmt_trim(c.event_window_s, 4)
            ),
            None => "none".into(),
        };
        let _ = writeln!(
            o,
            "| `{}` | {} | {} | {} | {} | {} | {extra} |",
            c.name,
            c.model.as_str(),
            fmt_trim(c.interval_s, 6),
            releases.join(", "),
            fmt_trim(c.end_s, 6),
            fmt_trim(c.output_step_s, 6),
        );
    }
    o
}
