//! The verdict table as markdown (for people) and as JSON (for another team's CI).

use std::fmt::Write;

use super::{Line, Status, VerdictTable};
use crate::render::fmt_sig;

fn value_text(l: &Line, x: f64) -> String {
    let u = l.measure.unit();
    if l.measure == super::Measure::PulseCount {
        format!("{x}")
    } else if u.is_empty() {
        fmt_sig(x, 3)
    } else {
        format!("{} {u}", fmt_sig(x, 3))
    }
}

impl VerdictTable {
    /// The verdict as a markdown table: measure, value, bar, outcome, detail; then the
    /// identity checks that could not be made.
    pub fn render_markdown(&self) -> String {
        let mut o = String::new();
        let _ = writeln!(
            o,
            "Verdict of {} against {} (case `{}`, model {}; compared on {}):\n",
            self.subject,
            self.reference,
            self.case,
            self.model.as_str(),
            self.grid
        );
        let _ = writeln!(o, "| measure | value | bar | verdict | detail |");
        let _ = writeln!(o, "|---|---:|---:|---|---|");
        for l in &self.lines {
            let value = l.value.map_or_else(|| "—".into(), |x| value_text(l, x));
            let bar = l.bar.map_or_else(
                || "—".into(),
                |b| {
                    let u = l.measure.unit();
                    if l.measure == super::Measure::PulseCount {
                        format!("≤ {b}")
                    } else if u.is_empty() {
                        format!("≤ {b:e}")
                    } else {
                        format!("≤ {b:e} {u}")
                    }
                },
            );
            let status = match l.status {
                Status::Pass => "pass",
                Status::Fail => "**FAIL**",
                Status::Shown => "shown",
                Status::NotComputed => "not computed",
            };
            let _ = writeln!(
                o,
                "| {} | {value} | {bar} | {status} | {} |",
                l.measure.label().replace('|', "\\|"),
                l.detail.replace('|', "\\|")
            );
        }
        if !self.not_checked.is_empty() {
            let _ = writeln!(o, "\nNot checked: {}.", self.not_checked.join("; "));
        }
        let failed: Vec<&str> = self.failures().map(|l| l.measure.label()).collect();
        let _ = writeln!(
            o,
            "\n{}",
            if failed.is_empty() {
                "Verdict: pass.".to_string()
            } else {
                format!("Verdict: FAIL ({}).", failed.join(", "))
            }
        );
        o
    }

    /// The verdict as JSON: case, model, files, grid, `passed`, and one object per line
    /// (`measure` key, `label`, `value`, `bar`, `unit`, `status`, `detail`); values not
    /// computed are `null`.
    pub fn to_json(&self) -> String {
        #[derive(serde::Serialize)]
        struct JsonLine<'a> {
            measure: &'static str,
            label: &'static str,
            value: Option<f64>,
            bar: Option<f64>,
            unit: &'static str,
            status: Status,
            detail: &'a str,
        }
        #[derive(serde::Serialize)]
        struct Json<'a> {
            case: &'a str,
            model: &'static str,
            subject: &'a str,
            reference: &'a str,
            grid: &'a str,
            passed: bool,
            lines: Vec<JsonLine<'a>>,
            not_checked: &'a [String],
        }
        let json = Json {
            case: &self.case,
            model: self.model.as_str(),
            subject: &self.subject,
            reference: &self.reference,
            grid: &self.grid,
            passed: self.passed(),
            lines: self
                .lines
                .iter()
                .map(|l| JsonLine {
                    measure: l.measure.key(),
                    label: l.measure.label(),
                    value: l.value.filter(|x| x.is_finite()),
                    bar: l.bar,
                    unit: l.measure.unit(),
                    status: l.status,
                    detail: &l.detail,
                })
                .collect(),
            not_checked: &self.not_checked,
        };
        serde_json::to_string_pretty(&json).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}
