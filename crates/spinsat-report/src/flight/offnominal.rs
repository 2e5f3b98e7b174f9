//! The off-nominal deployments (docs/physics.md §7 item 7, §12): every case of the fixture
//! whose IPS differ from the nominal, beside its nominal twin — the composite's CoM offset,
//! products of inertia, principal tilt (coning), nutation and spin rate, coupled model and
//! reference.

use std::fmt::Write;

use spinsat_compare::{AsymmetrySeries, asymmetry, fmt_sig};
use spinsat_scenario::{Case, Scenario, Trajectory};

use super::compare_error;
use crate::ReportError;
use crate::analysis::CaseData;
use crate::case_figures::{FigureOut, fig_path};
use crate::figures::{COUPLED, Curve, Figure, OTHER, Panel, REFERENCE};
use crate::markdown::image;

/// The nominal case an off-nominal one is compared with: same model, interval and horizon,
/// every IPS nominal.
fn twin<'a>(
    scenario: &Scenario,
    case: &Case,
    cases: &'a [CaseData<'a>],
) -> Option<&'a CaseData<'a>> {
    cases.iter().find(|d| {
        d.case.model == case.model
            && d.case.interval_s == case.interval_s
            && d.case.end_s == case.end_s
            && !d.case.is_off_nominal(scenario.ips.mass_kg)
            && !d.case.latch
    })
}

fn metrics(s: &Scenario, case: &Case, t: &Trajectory) -> Result<AsymmetrySeries, ReportError> {
    asymmetry(s, case, t, None).map_err(|e| compare_error(&case.name, "asymmetry", e))
}

const LABELS: [&str; 7] = [
    "CoM offset from the x axis (mm)",
    "J_yz (kg·m²)",
    "max \\|J_xy\\|, \\|J_xz\\| over the run (kg·m²)",
    "max principal tilt from x (rad)",
    "spin-axis ratio J_x/J_t",
    "spin rate ω0·x̂ (rad/s)",
    "θ min … max (mrad)",
];

/// The table's values of one run: at its last row, or over the run (θ over its second
/// half).
fn values(a: &AsymmetrySeries, t_end: f64) -> [String; 7] {
    let n = a.t_s.len() - 1;
    let theta = a.range(|a, i| a.nutation_rad[i], 0.5 * t_end, t_end);
    let tilt = a.principal_tilt_rad.iter().copied().fold(0.0, f64::max);
    [
        fmt_sig(1e3 * a.com_offset_m[n], 3),
        fmt_sig(a.products_kg_m2[n].z, 3),
        small(a.max_x_product_kg_m2()),
        small(tilt),
        fmt_sig(a.spin_axis_ratio[n], 4),
        fmt_sig(a.spin_rate_rad_s[n], 5),
        format!(
            "{} … {}",
            fmt_sig(1e3 * theta.min, 4),
            fmt_sig(1e3 * theta.max, 4)
        ),
    ]
}

/// A value that is zero by symmetry: its round-off digits are machine-dependent.
fn small(x: f64) -> String {
    if x.abs() < 1e-12 {
        "<1e-12".into()
    } else {
        fmt_sig(x, 2)
    }
}

pub(super) fn section(
    md: &mut String,
    number: usize,
    scenario: &Scenario,
    cases: &[CaseData<'_>],
) -> Result<Vec<FigureOut>, ReportError> {
    let _ = writeln!(md, "## {number}. Off-nominal deployments\n");
    let _ = writeln!(
        md,
        "A case may change single IPS: stuck (never released), late, another spring, damper or mass (docs/physics.md §7 item 7). The composite of the bodies on board is recomputed at every row from the states (docs/physics.md §12): the distance of its CoM from the satellite's x axis, its products of inertia, the tilt of its principal axis nearest x (the coning of a rigid asymmetric body), the nutation θ between that axis and H, and the spin rate ω0·x̂. The geometry is mirror symmetric about x = 0. Model U's packs stay in that plane, so J_xy = J_xz = 0 and x stays principal whatever is stuck: the asymmetry is in the spin plane, the nutation turns elliptical (θ oscillates) but does not cone. Model E's IPS also move along x, forced by the nutation at first order (docs/physics.md §13), which gives J_xy, J_xz and a principal tilt of their own in every case, nominal or not.\n"
    );
    let mut figures = Vec::new();
    let mut shown = 0;
    for d in cases
        .iter()
        .filter(|d| d.case.is_off_nominal(scenario.ips.mass_kg))
    {
        let case = d.case;
        let Some(nominal) = twin(scenario, case, cases) else {
            let _ = writeln!(
                md,
                "`{}` changes single IPS, but no case of the fixture is its nominal twin (the same model and interval, every IPS nominal): not compared.\n",
                case.name
            );
            continue;
        };
        shown += 1;
        let off_c = metrics(scenario, case, d.coupled().traj)?;
        let off_r = metrics(scenario, case, d.reference().traj)?;
        let nom = metrics(scenario, nominal.case, nominal.coupled().traj)?;
        let t_end = case.end_s;
        let _ = writeln!(
            md,
            "**`{}`** against `{}` (the last row at t = {} s; θ over the last {} s):\n",
            case.name,
            nominal.case.name,
            fmt_sig(t_end, 3),
            fmt_sig(0.5 * t_end, 3)
        );
        let _ = writeln!(
            md,
            "| quantity | `{}` coupled | `{}` coupled | `{}` reference |",
            nominal.case.name, case.name, case.name
        );
        let _ = writeln!(md, "|---|---:|---:|---:|");
        let values = [
            values(&nom, t_end),
            values(&off_c, t_end),
            values(&off_r, t_end),
        ];
        for (r, label) in LABELS.iter().enumerate() {
            let _ = writeln!(
                md,
                "| {label} | {} | {} | {} |",
                values[0][r], values[1][r], values[2][r]
            );
        }
        let _ = writeln!(md);
        let curves = |pick: &dyn Fn(&AsymmetrySeries, usize) -> f64, scale: f64| {
            [
                (&nom, &nominal.case.name, OTHER),
                (&off_c, &case.name, COUPLED),
                (&off_r, &case.name, REFERENCE),
            ]
            .iter()
            .map(|(a, name, style)| {
                let y: Vec<f64> = (0..a.t_s.len()).map(|i| scale * pick(a, i)).collect();
                let who = if *style == REFERENCE {
                    "reference"
                } else {
                    "coupled"
                };
                Curve::new(format!("{name} {who}"), *style, &a.t_s, &y)
            })
            .collect::<Vec<_>>()
        };
        let figure = Figure {
            title: format!(
                "{}: asymmetry and nutation against {}",
                case.name, nominal.case.name
            ),
            note: Some("the composite on board, recomputed from the body states".into()),
            panels: vec![
                Panel::new(
                    "nutation θ (spin principal axis to H)",
                    "θ",
                    "mrad",
                    curves(&|a, i| a.nutation_rad[i], 1e3),
                ),
                Panel::new(
                    "CoM offset from the satellite's x axis",
                    "offset",
                    "mm",
                    curves(&|a, i| a.com_offset_m[i], 1e3),
                ),
                Panel::new(
                    "product of inertia J_yz (J_xy = J_xz = 0)",
                    "J_yz",
                    "kg·m²",
                    curves(&|a, i| a.products_kg_m2[i].z, 1.0),
                ),
            ],
        };
        let f = FigureOut {
            path: fig_path(&d.slug, "asymmetry"),
            alt: format!(
                "{}: θ, CoM offset and J_yz against {}",
                case.name, nominal.case.name
            ),
            figure,
        };
        image(md, &f);
        figures.push(f);
    }
    if shown == 0 {
        let _ = writeln!(
            md,
            "This fixture has no case with per-IPS changes (`[[case.ips]]`) beside its nominal twin: nothing to compare.\n"
        );
    }
    Ok(figures)
}
