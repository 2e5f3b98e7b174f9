//! The figures of one case: deviations, disturbance loads and the zoom on the first
//! tightening.

use std::path::PathBuf;

use nalgebra::Vector3;
use spinsat_compare::{Pulse, Series, fmt_trim};
use spinsat_scenario::Scenario;

use crate::analysis::{CaseData, Role, Run};
use crate::claims::PaperCase;
use crate::figures::{Curve, Figure, Panel, TimeAxis};

/// The window of the zoom on model E's first tightening, relative to its onset, s.
pub const PULSE_WINDOW_S: (f64, f64) = (-0.2e-3, 1.5e-3);

// ---------------------------------------------------------------------------------------
// Figures
// ---------------------------------------------------------------------------------------

/// A figure of a vector quantity: one panel per component, one curve per run.
pub(crate) fn vector_figure(
    title: String,
    note: String,
    components: [(&str, &str); 3],
    unit: &str,
    curves: &[(Role, &Series<Vector3<f64>>)],
    markers_s: &[f64],
) -> Figure {
    let panels = components
        .iter()
        .enumerate()
        .map(|(i, (caption, quantity))| {
            let mut p = Panel::new(
                *caption,
                *quantity,
                unit,
                curves
                    .iter()
                    .map(|(role, s)| Curve::from_series(role.name(), role.style(), &s.component(i)))
                    .collect(),
            );
            p.markers_s = markers_s.to_vec();
            p
        })
        .collect();
    Figure {
        title,
        note: Some(note),
        panels,
    }
}

pub(crate) struct FigureOut {
    pub(crate) path: PathBuf,
    pub(crate) alt: String,
    pub(crate) figure: Figure,
}

pub(crate) fn fig_path(slug: &str, what: &str) -> PathBuf {
    PathBuf::from("figures").join(format!("{slug}-{what}.svg"))
}

pub(crate) fn first_pulse<'r>(d: &'r CaseData<'_>) -> Option<&'r Pulse> {
    d.reference()
        .pulses
        .first()
        .or_else(|| d.coupled().pulses.first())
}

pub(crate) fn case_figures(
    scenario: &Scenario,
    d: &CaseData<'_>,
    paper: Option<&PaperCase>,
) -> (Vec<FigureOut>, Vec<FigureOut>, Option<FigureOut>) {
    let case = d.case;
    let releases: Vec<f64> = case
        .release_times_s(scenario.ips.count)
        .into_iter()
        .filter(|t| t.is_finite())
        .collect();
    let figs = paper.map(|p| p.figures);
    let dev_fig = figs.map_or(String::new(), |f| format!(" (paper Fig. {})", f.0));
    let dist_fig = figs.map_or(String::new(), |f| format!(" (paper Fig. {})", f.1));
    let runs = &d.runs;
    let dev_note = "deviation from the free-flight run; grey lines: releases".to_string();
    let n_frame = [
        ("x (N frame)", "x"),
        ("y (N frame)", "y"),
        ("z (N frame)", "z"),
    ];
    let with = |q: &str, parts: [(&'static str, &'static str); 3]| -> [(String, String); 3] {
        parts.map(|(c, s)| (c.to_string(), format!("{q},{s}")))
    };
    let mk = |what: &str,
              title: String,
              note: String,
              comps: [(String, String); 3],
              unit: &str,
              pick: &dyn Fn(&Run<'_>) -> Series<Vector3<f64>>| {
        let series: Vec<(Role, Series<Vector3<f64>>)> =
            runs.iter().map(|r| (r.role, pick(r))).collect();
        let refs: Vec<(Role, &Series<Vector3<f64>>)> =
            series.iter().map(|(r, s)| (*r, s)).collect();
        let comps_ref = [
            (comps[0].0.as_str(), comps[0].1.as_str()),
            (comps[1].0.as_str(), comps[1].1.as_str()),
            (comps[2].0.as_str(), comps[2].1.as_str()),
        ];
        FigureOut {
            path: fig_path(&d.slug, what),
            alt: title.clone(),
            figure: vector_figure(title, note, comps_ref, unit, &refs, &releases),
        }
    };
    let name = &case.name;
    let deviations = vec![
        mk(
            "e_r",
            format!("{name}: position deviation e_r = r0 − r0,ff{dev_fig}"),
            dev_note.clone(),
            with("e_r", n_frame),
            "m",
            &|r| r.dev.e_r_m.clone(),
        ),
        mk(
            "e_v",
            format!("{name}: velocity deviation e_v = v0 − v0,ff{dev_fig}"),
            dev_note.clone(),
            with("e_v", n_frame),
            "m/s",
            &|r| r.dev.e_v_m_s.clone(),
        ),
        mk(
            "e_a",
            format!("{name}: attitude deviation e_a (Euler z-y′-x″){dev_fig}"),
            format!("{dev_note}; angles unwrapped across ±180°"),
            [
                ("yaw".into(), "e_a,yaw".into()),
                ("pitch".into(), "e_a,pitch".into()),
                ("roll (spin phase)".into(), "e_a,roll".into()),
            ],
            "deg",
            &|r| r.ea_unwrapped.clone(),
        ),
        mk(
            "e_w",
            format!("{name}: angular-velocity deviation e_ω = ω0 − ω0,ff{dev_fig}"),
            format!("{dev_note}; in B0"),
            with(
                "e_ω",
                [("x (B0, spin axis)", "x"), ("y (B0)", "y"), ("z (B0)", "z")],
            ),
            "rev/s",
            &|r| r.dev.e_w_rev_s(),
        ),
    ];
    let b0 = [("x (B0, spin axis)", "x"), ("y (B0)", "y"), ("z (B0)", "z")];
    let load_note = "on the satellite, in B0; jumps at releases and tightenings drawn as steps; grey lines: releases".to_string();
    let loads = vec![
        mk(
            "f_d",
            format!("{name}: disturbance force F_d{dist_fig}"),
            load_note.clone(),
            with("F_d", b0),
            "N",
            &|r| r.loads.fd_b0_n.clone(),
        ),
        mk(
            "m_d",
            format!("{name}: disturbance torque M_d about the satellite CoM{dist_fig}"),
            load_note,
            with("M_d", b0),
            "N·m",
            &|r| r.loads.md_b0_n_m.clone(),
        ),
    ];
    let mut loads = loads;
    for (f, (q, unit, pick)) in loads.iter_mut().zip([
        (
            "‖F_d‖",
            "N",
            (|r: &Run<'_>| r.loads.fd_b0_n.norm()) as fn(&Run<'_>) -> Series<f64>,
        ),
        ("‖M_d‖", "N·m", |r: &Run<'_>| r.loads.md_b0_n_m.norm()),
    ]) {
        let mut p = Panel::new(
            format!("{q} (logarithmic scale)"),
            q,
            unit,
            runs.iter()
                .map(|r| Curve::from_series(r.role.name(), r.role.style(), &pick(r)))
                .collect(),
        );
        p.log_y = true;
        p.markers_s = releases.clone();
        f.figure.panels.push(p);
    }
    let pulse = first_pulse(d).map(|p| {
        let t_on = p.t_onset_s;
        let k = p.ips;
        let (lo, hi) = (t_on + PULSE_WINDOW_S.0, t_on + PULSE_WINDOW_S.1);
        let axis = TimeAxis::ms_from(t_on, "t − t_on (ms)");
        let window = |s: &Series<f64>| -> Option<(f64, f64)> {
            Some((lo.max(s.start_s()), hi.min(s.end_s())))
        };
        let mut panels = Vec::new();
        let tension: Vec<Curve> = runs
            .iter()
            .filter_map(|r| {
                r.ties
                    .get(k - 1)
                    .map(|h| Curve::from_series(r.role.name(), r.role.style(), &h.tension_n))
            })
            .collect();
        let stretch: Vec<Curve> = runs
            .iter()
            .filter_map(|r| {
                r.ties.get(k - 1).map(|h| {
                    Curve::from_series(r.role.name(), r.role.style(), &h.stretch_m.map(|x| x * 1e3))
                })
            })
            .collect();
        let fd: Vec<Curve> = runs
            .iter()
            .map(|r| Curve::from_series(r.role.name(), r.role.style(), &r.loads.fd_b0_n.norm()))
            .collect();
        let w = window(&d.reference().loads.fd_b0_n.norm());
        for (caption, quantity, unit, curves) in [
            (
                format!("stop tension of IPS {k}, recomputed from the states"),
                format!("T_{k}"),
                "N",
                tension,
            ),
            (
                format!("tie stretch of IPS {k} (taut above 0)"),
                format!("δ_{k}"),
                "mm",
                stretch,
            ),
            (
                "‖F_d‖ as reported (all connections)".to_string(),
                "‖F_d‖".to_string(),
                "N",
                fd,
            ),
        ] {
            let mut panel = Panel::new(caption, quantity, unit, curves);
            panel.window_s = w;
            panel.axis = axis.clone();
            panel.markers_s = vec![t_on];
            panels.push(panel);
        }
        let title = format!(
            "{name}: first tightening (IPS {k}, onset t_on = {} s in the reference)",
            fmt_trim(t_on, 6)
        );
        FigureOut {
            path: fig_path(&d.slug, "pulse"),
            alt: title.clone(),
            figure: Figure {
                title,
                note: Some(format!(
                    "window [t_on − {} ms, t_on + {} ms]; grey line: the reference's onset",
                    fmt_trim(-PULSE_WINDOW_S.0 * 1e3, 3),
                    fmt_trim(PULSE_WINDOW_S.1 * 1e3, 3)
                )),
                panels,
            },
        }
    });
    (deviations, loads, pulse)
}
