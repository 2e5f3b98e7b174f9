//! Markdown pieces shared by the sections.

use std::fmt::Write;

use spinsat_compare::{Table, Tolerance, fmt_sig, fmt_trim, table2_percent};

use crate::case_figures::FigureOut;

// ---------------------------------------------------------------------------------------
// Markdown
// ---------------------------------------------------------------------------------------

pub(crate) fn pct(model: f64, reference: f64) -> String {
    table2_percent(model, reference).map_or_else(|| "—".into(), |p| format!("{} %", fmt_sig(p, 3)))
}

pub(crate) fn opt(x: Option<f64>, sig: usize) -> String {
    x.map_or_else(|| "—".into(), |v| fmt_sig(v, sig))
}

/// Table-2 style, coupled and paper form side by side against the reference.
pub(crate) fn combined_table(o: &mut String, tc: &Table, tp: &Table) {
    let _ = writeln!(
        o,
        "| quantity | component | RMS reference (≙ the paper's FE column) | RMS coupled (Table-2 %) | RMS paper form (Table-2 %) | NRMSE coupled | NRMSE paper form |"
    );
    let _ = writeln!(o, "|---|---|---:|---:|---:|---:|---:|");
    for (gc, gp) in tc.groups.iter().zip(&tp.groups) {
        for (rc, rp) in gc.rows.iter().zip(&gp.rows) {
            let u = &rc.unit;
            let _ = writeln!(
                o,
                "| {} | {} | {} {u} | {} {u} ({}) | {} {u} ({}) | {} | {} |",
                gc.quantity,
                rc.component,
                fmt_sig(rc.rms_reference, 4),
                fmt_sig(rc.rms_model, 4),
                pct(rc.rms_model, rc.rms_reference),
                fmt_sig(rp.rms_model, 4),
                pct(rp.rms_model, rp.rms_reference),
                opt(rc.nrmse, 3),
                opt(rp.nrmse, 3),
            );
        }
        let u = &gc.unit;
        let _ = writeln!(
            o,
            "| {q} | ‖{q}‖ (vector) | {} {u} | {} {u} ({}) | {} {u} ({}) | {} | {} |",
            fmt_sig(gc.rms_norm_reference, 4),
            fmt_sig(gc.rms_norm_model, 4),
            pct(gc.rms_norm_model, gc.rms_norm_reference),
            fmt_sig(gp.rms_norm_model, 4),
            pct(gp.rms_norm_model, gp.rms_norm_reference),
            opt(gc.vector_nrmse, 3),
            opt(gp.vector_nrmse, 3),
            q = gc.quantity,
        );
    }
}

pub(crate) fn image(o: &mut String, f: &FigureOut) {
    // Paths are relative and use '/' on every platform.
    let path: Vec<String> = f
        .path
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let _ = writeln!(o, "![{}]({})\n", esc(&f.alt), path.join("/"));
}

pub(crate) fn tolerance_text(t: &[Tolerance]) -> String {
    t.iter()
        .map(|x| {
            format!(
                "{}{} ≤ {}",
                x.metric.formula(),
                x.scale.label(),
                fmt_trim(x.value, 2)
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

pub(crate) fn esc(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

/// A relative drift as text: below 1e-12 it is round-off, whose digits depend on the
/// machine's libm (FMA or not), so only its bucket is printed and the report stays
/// byte-identical across machines.
pub(crate) fn fmt_drift(x: f64) -> String {
    if x.abs() < 1e-12 {
        "<1e-12".into()
    } else {
        fmt_sig(x, 3)
    }
}
