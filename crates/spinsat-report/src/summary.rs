//! Section 2 (summary of every run) and section 4 (the paper's claims against ours).

use std::fmt::Write;

use spinsat_compare::{Measure, analytic_tolerances, reference_tolerances};
use spinsat_scenario::{Pose, Scenario};

use crate::analysis::{CaseData, Role, Run};
use crate::case_section::CaseSummary;
use crate::claims::{self, CaseFacts, PaperCase};
use crate::markdown::{opt, tolerance_text};

pub(crate) fn spin_facts(scenario: &Scenario, d: &CaseData<'_>, paper: PaperCase) -> CaseFacts {
    let (_, _, js) = scenario.composite(d.case.model, Pose::Stowed);
    let (_, _, jd) = scenario.composite(d.case.model, Pose::Deployed);
    let w0 = scenario.satellite.omega0_rad_s.x;
    let rel = js[(0, 0)] / jd[(0, 0)] - 1.0;
    let end = |r: &Run<'_>| {
        let ew = r.dev.e_w_rev_s();
        let ewx = ew.values().last().map_or(0.0, |v| v.x);
        let roll = r.ea_unwrapped.values().last().map_or(0.0, |v| v.z);
        (ewx, roll)
    };
    let (c, p) = (end(d.coupled()), end(d.paper()));
    CaseFacts {
        name: d.case.name.clone(),
        model: d.case.model,
        te_s: d.case.interval_s,
        n_ips: scenario.ips.count,
        paper,
        coupled: d.coupled().measures,
        paper_form: d.paper().measures,
        predicted_dw_rev_s: w0 * rel / std::f64::consts::TAU,
        predicted_dw_rel: rel,
        end_ewx_rev_s: (c.0, p.0),
        end_roll_deg: (c.1, p.1),
        t_end_s: d.coupled().dev.e_w_rad_s.end_s(),
        ew_nrmse: d.ew_nrmse,
        max_onset_rate_m_s: d
            .coupled()
            .pulses
            .iter()
            .map(|p| p.onset_rate_m_s.abs())
            .reduce(f64::max),
        mass_ratio: scenario.ips.mass_kg / scenario.satellite.mass_kg,
        ev_max_m_s: d.coupled().dev.e_v_m_s.peak_norm().value,
    }
}

pub(crate) fn claims_section(o: &mut String, facts: &[CaseFacts], data: &[CaseData<'_>]) {
    let _ = writeln!(o, "## 4. The paper's claims vs ours\n");
    if facts.is_empty() {
        let _ = writeln!(
            o,
            "No case of this scenario is one of the paper's working conditions (U with te = 0.01 s or 0.4 s, E with te = 0.01 s or 0.08 s): nothing to compare.\n"
        );
        return;
    }
    let _ = writeln!(
        o,
        "One row per claim of the paper's §4 text (docs/physics.md §9). Verdict: \"same order\" when |log10(measured / claimed)| < 0.5, otherwise ×10^k with k the rounded decade; the duration also with its signed difference. Measured values to 3 significant figures; the measure used is stated per row (\"stop pulses\": from each tightening to its slackening, detected from the run's own states).\n"
    );
    let _ = writeln!(
        o,
        "| case | claim | measured as | paper | coupled | paper form | reference | verdict coupled | verdict paper form |"
    );
    let _ = writeln!(o, "|---|---|---|---|---:|---:|---:|---|---|");
    for f in facts {
        let reference = data
            .iter()
            .find(|d| d.case.name == f.name)
            .map(|d| d.reference().measures);
        for c in &f.paper.claims {
            let q = c.quantity;
            let (mc, mp) = (f.coupled.get(q), f.paper_form.get(q));
            let _ = writeln!(
                o,
                "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} |",
                f.name,
                q.label(),
                q.measure(f.model),
                claims::claim_text(c),
                claims::measured_text(q, mc),
                claims::measured_text(q, mp),
                claims::measured_text(q, reference.and_then(|r| r.get(q))),
                claims::verdict(q, mc, c.value),
                claims::verdict(q, mp, c.value),
            );
        }
    }
    let _ = writeln!(o);
    let _ = writeln!(o, "{}", claims::inconsistency_text(facts));
}

pub(crate) fn summary_section(o: &mut String, data: &[CaseData<'_>], summaries: &[CaseSummary]) {
    let _ = writeln!(o, "## 2. Summary\n");
    let _ = writeln!(
        o,
        "Conservation audit verdict of every run against its tolerances (details per case in section 3, \"Conservation audit\"), the verdict against the reference (the measures of `spinsat compare` at its default bars, section 3, \"Verdict against the reference\"), the e_ω NRMSE and the deployment duration.\n"
    );
    let _ = writeln!(
        o,
        "Audit tolerances — analytic models (coupled, paper form, free flight): {}. Reference (a first-order rapier integration, so looser): {}. ΔP is relative to the momentum scale Σ m_i max_t|v_i|, H is about the system CoM, the energy rise is max_t (E(t) − min_{{s≤t}} E(s)) with the spring and stop potential recomputed from the body states; max|E − E(0)|/E(0) (with damping the energy must fall) and the consistency of the reported e_spring are shown without a limit.\n",
        tolerance_text(&analytic_tolerances()),
        tolerance_text(&reference_tolerances())
    );
    let _ = writeln!(
        o,
        "| case | model | audit | verdict against the reference | e_ω NRMSE | duration (s) |"
    );
    let _ = writeln!(o, "|---|---|---|---|---:|---:|");
    for (d, s) in data.iter().zip(summaries) {
        for (role, pass) in &s.audits {
            let audit = if *pass { "pass" } else { "**FAIL**" };
            let (verdict, ew, dur) = match role {
                Role::Coupled | Role::Paper => {
                    let (v, r) = if *role == Role::Coupled {
                        (&d.verdicts.0, d.coupled())
                    } else {
                        (&d.verdicts.1, d.paper())
                    };
                    let (verdict, ew) = match v {
                        Ok(v) => {
                            let failed: Vec<&str> = v.failures().map(|l| l.measure.key()).collect();
                            let verdict = if failed.is_empty() {
                                "pass".to_string()
                            } else {
                                format!("**FAIL** ({})", failed.join(", "))
                            };
                            (verdict, v.value(Measure::EOmega))
                        }
                        Err(_) => ("cannot be judged".to_string(), None),
                    };
                    (verdict, opt(ew, 3), opt(r.duration.duration_s, 4))
                }
                Role::Reference => (
                    "—".into(),
                    "—".into(),
                    opt(d.reference().duration.duration_s, 4),
                ),
                Role::FreeFlight => ("—".into(), "—".into(), "—".into()),
            };
            let _ = writeln!(
                o,
                "| `{}` | {} | {audit} | {verdict} | {ew} | {dur} |",
                d.case.name,
                role.name()
            );
        }
    }
    let _ = writeln!(o);
}
