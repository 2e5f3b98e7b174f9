//! The energy sink verified (docs/physics.md §13): on the tuned fixture, the nutation the
//! energy-sink relation predicts from the run's own energy against the simulated one,
//! through the whole flip, and the flip's end state against its closed form.

use std::fmt::Write;

use spinsat_compare::{asymmetry, audit, deployed_spinner, fmt_sig, log_slope};

use super::{SinkRuns, compare_error};
use crate::ReportError;
use crate::analysis::slug;
use crate::case_figures::{FigureOut, fig_path};
use crate::figures::{COUPLED, Curve, Figure, Panel, REFERENCE};
use crate::markdown::image;

/// Where the comparison starts: the deployment has settled.
const FROM_S: f64 = 2.0;

pub(super) fn section(
    md: &mut String,
    number: usize,
    sink: &SinkRuns<'_>,
) -> Result<Vec<FigureOut>, ReportError> {
    let (s, case, t) = (sink.scenario, sink.case, sink.trajectory);
    let err = |what: &'static str| move |e| compare_error(&case.name, what, e);
    let a = asymmetry(s, case, t, None).map_err(err("asymmetry"))?;
    let e = audit(s, case, t).map_err(err("audit"))?.series.energy_j();
    let i0 = a.t_s.partition_point(|&x| x < FROM_S);
    let end = a.t_s.len() - 1;
    let spinner = deployed_spinner(s, case, a.h_n_m_s[i0]);
    let predicted = spinner.predict(a.nutation_rad[i0], &e[i0..]);
    let rel: Vec<f64> = predicted
        .iter()
        .zip(&a.nutation_rad[i0..])
        .map(|(p, x)| (p - x) / x)
        .collect();
    let worst = rel.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let slope = log_slope(&a.t_s, &a.nutation_rad, FROM_S, 10.0);
    let (w_f, ratio_f) = spinner.flip(a.nutation_rad[i0]);
    let w_end = t.samples[end].bodies[0].w_rad_s.norm();
    let ratio_end = e[end] / e[i0];
    let x = &s.expand;
    let _ = writeln!(md, "## {number}. The energy sink verified\n");
    let _ = writeln!(
        md,
        "On the default fixture the nutation grows far too slowly to follow a flip within a run (section 8). The tuned fixture `{}` (model E, the paper's satellite and IPS) is made so θ grows within a minute: each IPS's connection soft and damped along x, the motion the nutation forces at first order (k_x = {} N/m, c_x = {} N·s/m), stiff and critically damped in the spin plane ({} N/m, {} N·s/m) and in rotation ({} N·m/rad, {} N·m·s/rad) so the composite stays near its rigid inertia, its tie too long to tighten ({} m); ω0 = ({}, {}, {}) rad/s. The energy-sink relation integrated with the run's own energy, θ(T(θ0) + E(t) − E(0)) with T(θ) = (H²/2)(cos²θ/I_s + sin²θ/I_t), I_s and I_t of the deployed composite at its spinning equilibrium, is the prediction; the simulated θ is the angle between the composite's spin principal axis and H, from the states.\n",
        sink.label,
        fmt_sig(x.stiffness[(0, 0)], 3),
        fmt_sig(x.damping[(0, 0)], 3),
        fmt_sig(x.stiffness[(1, 1)], 3),
        fmt_sig(x.damping[(1, 1)], 3),
        fmt_sig(x.stiffness[(3, 3)], 3),
        fmt_sig(x.damping[(3, 3)], 3),
        fmt_sig(x.tie_length_m, 3),
        fmt_sig(s.satellite.omega0_rad_s.x, 3),
        fmt_sig(s.satellite.omega0_rad_s.y, 3),
        fmt_sig(s.satellite.omega0_rad_s.z, 3),
    );
    let _ = writeln!(md, "| quantity | value |");
    let _ = writeln!(md, "|---|---:|");
    let rows = [
        (
            "I_s, I_t at the spinning equilibrium (kg·m²)",
            format!(
                "{}, {}",
                fmt_sig(spinner.i_s_kg_m2, 6),
                fmt_sig(spinner.i_t_kg_m2, 6)
            ),
        ),
        (
            "θ at t = 2 s → at the end (rad)",
            format!(
                "{} → {}",
                fmt_sig(a.nutation_rad[i0], 4),
                fmt_sig(a.nutation_rad[end], 5)
            ),
        ),
        (
            "growth rate σ, linearised coupled model (1/s)",
            fmt_sig(sink.growth_rate_per_s, 4),
        ),
        ("slope of ln θ over [2, 10] s (1/s)", fmt_sig(slope, 4)),
        (
            "max \\|θ_predicted − θ\\| / θ from 2 s to the end",
            fmt_sig(worst, 3),
        ),
        (
            "\\|ω\\| at the end against ω_f = H/I_t (rad/s)",
            format!(
                "{} against {} ({})",
                fmt_sig(w_end, 6),
                fmt_sig(w_f, 6),
                fmt_sig(w_end / w_f - 1.0, 2)
            ),
        ),
        (
            "T_end/T_0 against T_f/T_0 = (1/I_t)/(cos²θ0/I_s + sin²θ0/I_t)",
            format!(
                "{} against {} ({})",
                fmt_sig(ratio_end, 6),
                fmt_sig(ratio_f, 6),
                fmt_sig(ratio_end / ratio_f - 1.0, 2)
            ),
        ),
        (
            "I_s/I_t (the end state from θ0 → 0)",
            fmt_sig(spinner.i_s_kg_m2 / spinner.i_t_kg_m2, 6),
        ),
    ];
    for (k, v) in rows {
        let _ = writeln!(md, "| {k} | {v} |");
    }
    let _ = writeln!(
        md,
        "\nThe end state differs from the complete flip's by what the remaining cos²θ_end allows (the last degrees are slow: the body-frame nutation rate, and with it the sink's forcing, vanish at 90°).\n"
    );
    let ts = &a.t_s[i0..];
    let figure = Figure {
        title: format!("{}: the energy-sink relation through the flip", sink.label),
        note: Some("predicted from the run's own energy series; simulated from the states".into()),
        panels: vec![
            Panel::new(
                "nutation θ",
                "θ",
                "rad",
                vec![
                    Curve::new("simulated", COUPLED, ts, &a.nutation_rad[i0..]),
                    Curve::new("energy-sink prediction", REFERENCE, ts, &predicted),
                ],
            ),
            Panel::new(
                "relative difference (predicted − simulated) / simulated",
                "Δθ/θ",
                "–",
                vec![Curve::new("coupled", COUPLED, ts, &rel)],
            ),
            Panel::new(
                "angular velocity of the satellite",
                "|ω|",
                "rad/s",
                vec![
                    Curve::new(
                        "simulated",
                        COUPLED,
                        &a.t_s,
                        &t.samples
                            .iter()
                            .map(|x| x.bodies[0].w_rad_s.norm())
                            .collect::<Vec<_>>(),
                    ),
                    Curve::new(
                        "H/I_t (complete flip)",
                        REFERENCE,
                        &[a.t_s[0], a.t_s[end]],
                        &[w_f, w_f],
                    ),
                ],
            ),
            Panel::new(
                "energy",
                "E",
                "J",
                vec![Curve::new("coupled", COUPLED, &a.t_s, &e)],
            ),
        ],
    };
    let f = FigureOut {
        path: fig_path(&slug(&case.name), "energy-sink"),
        alt: "the energy-sink prediction of θ against the simulated θ through the flip".into(),
        figure,
    };
    image(md, &f);
    Ok(vec![f])
}
