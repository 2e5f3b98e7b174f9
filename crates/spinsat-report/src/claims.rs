//! The paper's claims (docs/physics.md §9) as data, the measures they are compared with, the
//! order-of-magnitude verdict, and the paragraph on what cannot hold at once.

use std::fmt::Write;

use spinsat_scenario::ModelKind;

use spinsat_compare::{fmt_sig, fmt_trim};

/// What a claim is about; each has one measure, stated in the table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Quantity {
    Duration,
    Er,
    Ev,
    EvTight,
    Ea,
    Ew,
    Fd,
    FdTight,
    Md,
    Impulse,
    AngularImpulse,
}

impl Quantity {
    pub(crate) fn label(self) -> &'static str {
        match self {
            Quantity::Duration => "deployment duration",
            Quantity::Er => "e_r",
            Quantity::Ev => "e_v",
            Quantity::EvTight => "e_v at tightening",
            Quantity::Ea => "e_a",
            Quantity::Ew => "e_ω",
            Quantity::Fd => "F_d",
            Quantity::FdTight => "F_d at tightening",
            Quantity::Md => "M_d",
            Quantity::Impulse => "impulse",
            Quantity::AngularImpulse => "angular impulse",
        }
    }

    pub(crate) fn unit(self) -> &'static str {
        match self {
            Quantity::Duration => "s",
            Quantity::Er => "m",
            Quantity::Ev | Quantity::EvTight => "m/s",
            Quantity::Ea => "deg",
            Quantity::Ew => "rev/s",
            Quantity::Fd | Quantity::FdTight => "N",
            Quantity::Md => "N·m",
            Quantity::Impulse => "N·s",
            Quantity::AngularImpulse => "N·m·s",
        }
    }

    /// How it is measured from a trajectory, for model `model`.
    pub(crate) fn measure(self, model: ModelKind) -> &'static str {
        let e = model == ModelKind::Expand;
        match self {
            Quantity::Duration if e => "first release → every tie stays taut",
            Quantity::Duration => "first release → every |α_k| ≤ 2 % of α0 for good",
            Quantity::Er => "max‖e_r‖",
            Quantity::Ev if e => "max‖e_v‖ outside the stop pulses",
            Quantity::Ev => "max‖e_v‖",
            Quantity::EvTight => "max‖e_v‖ during the stop pulses",
            Quantity::Ea => "max‖e_a‖, angles unwrapped",
            Quantity::Ew => "max‖e_ω‖",
            Quantity::Fd if e => "max‖F_d‖ outside the stop pulses",
            Quantity::Fd => "max‖F_d‖",
            Quantity::FdTight => "max‖F_d‖ during the stop pulses",
            Quantity::Md if e => "max‖M_d‖ outside the stop pulses",
            Quantity::Md => "max‖M_d‖",
            Quantity::Impulse => "‖∫F_d dt‖, B0 components (the paper's)",
            Quantity::AngularImpulse => "‖∫M_d dt‖, B0 components (the paper's)",
        }
    }
}

/// One claim: the quantity and the paper's value (an order of magnitude, or the
/// duration); `None` where the paper states nothing for this working condition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Claim {
    pub quantity: Quantity,
    pub value: Option<f64>,
}

/// The paper's statements about one working condition.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PaperCase {
    /// The paper's deviation figure and disturbance figure.
    pub figures: (u32, u32),
    pub claims: Vec<Claim>,
}

impl PaperCase {
    pub(crate) fn duration_s(&self) -> Option<f64> {
        self.claims
            .iter()
            .find(|c| c.quantity == Quantity::Duration)
            .and_then(|c| c.value)
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

/// docs/physics.md §9 for a working condition of `model` with release interval `te_s`; `None` when
/// the paper has no such condition.
pub(crate) fn paper_case(model: ModelKind, te_s: f64) -> Option<PaperCase> {
    use Quantity::*;
    let c = |quantity, value: Option<f64>| Claim { quantity, value };
    match model {
        ModelKind::Unfold => {
            let (figures, duration) = if close(te_s, 0.01) {
                ((6, 7), 0.59)
            } else if close(te_s, 0.4) {
                ((8, 9), 1.2)
            } else {
                return None;
            };
            Some(PaperCase {
                figures,
                claims: vec![
                    c(Duration, Some(duration)),
                    c(Er, Some(1e-2)),
                    c(Ev, Some(1e-2)),
                    c(Ea, Some(1e0)),
                    c(Ew, Some(1e-1)),
                    c(Fd, Some(1e1)),
                    c(Md, Some(1e1)),
                    c(Impulse, Some(1e-1)),
                    c(AngularImpulse, Some(1e-1)),
                ],
            })
        }
        ModelKind::Expand => {
            let (figures, duration) = if close(te_s, 0.01) {
                ((10, 11), 0.14)
            } else if close(te_s, 0.08) {
                ((12, 13), 0.22)
            } else {
                return None;
            };
            Some(PaperCase {
                figures,
                claims: vec![
                    c(Duration, Some(duration)),
                    c(Er, Some(1e-2)),
                    c(Ev, Some(1e-1)),
                    c(EvTight, Some(1e0)),
                    c(Ea, Some(1e-2)),
                    c(Ew, Some(1e-3)),
                    c(Fd, Some(1e2)),
                    c(FdTight, Some(1e5)),
                    c(Md, Some(1e1)),
                    c(Impulse, None),
                    c(AngularImpulse, None),
                ],
            })
        }
    }
}

/// The measured counterpart of every [`Quantity`] for one model run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Measures {
    pub duration_s: Option<f64>,
    pub er: f64,
    pub ev: f64,
    pub ev_tight: Option<f64>,
    pub ea: f64,
    pub ew: f64,
    pub fd: f64,
    pub fd_tight: Option<f64>,
    pub md: f64,
    pub impulse: f64,
    pub angular_impulse: f64,
}

impl Measures {
    pub(crate) fn get(&self, q: Quantity) -> Option<f64> {
        match q {
            Quantity::Duration => self.duration_s,
            Quantity::Er => Some(self.er),
            Quantity::Ev => Some(self.ev),
            Quantity::EvTight => self.ev_tight,
            Quantity::Ea => Some(self.ea),
            Quantity::Ew => Some(self.ew),
            Quantity::Fd => Some(self.fd),
            Quantity::FdTight => self.fd_tight,
            Quantity::Md => Some(self.md),
            Quantity::Impulse => Some(self.impulse),
            Quantity::AngularImpulse => Some(self.angular_impulse),
        }
    }
}

/// An order of magnitude as the paper writes it: `1e-2` for a power of ten.
pub(crate) fn order(v: f64) -> String {
    let k = v.log10().round();
    if (v / 10f64.powf(k) - 1.0).abs() < 1e-9 {
        format!("1e{}", k as i64)
    } else {
        fmt_sig(v, 2)
    }
}

/// The paper's value as text: `≈ 0.59 s` for the duration, `~1e-2 m` for an order.
pub(crate) fn claim_text(c: &Claim) -> String {
    match (c.quantity, c.value) {
        (_, None) => "not stated".into(),
        (Quantity::Duration, Some(v)) => format!("≈ {} s", fmt_trim(v, 3)),
        (q, Some(v)) => format!("~{} {}", order(v), q.unit()),
    }
}

/// A measured value as text, 3 significant figures.
pub(crate) fn measured_text(q: Quantity, v: Option<f64>) -> String {
    match v {
        None if q == Quantity::Duration => "not settled".into(),
        None => "—".into(),
        Some(x) => format!("{} {}", fmt_sig(x, 3), q.unit()),
    }
}

/// log10(measured / claimed), when both are positive.
pub(crate) fn decades(measured: Option<f64>, claimed: Option<f64>) -> Option<f64> {
    match (measured, claimed) {
        (Some(m), Some(c)) if m.abs() > 0.0 && c > 0.0 => Some((m.abs() / c).log10()),
        _ => None,
    }
}

/// Whether the measured value is of the claimed order: |log10(measured/claimed)| < 0.5.
pub(crate) fn same_order(measured: Option<f64>, claimed: Option<f64>) -> bool {
    decades(measured, claimed).is_some_and(|d| d.abs() < 0.5)
}

/// `same order` when |log10(measured/claimed)| < 0.5, else `×10^k` with k the rounded
/// decade; for the duration the signed percentage beside it.
pub(crate) fn verdict(q: Quantity, measured: Option<f64>, claimed: Option<f64>) -> String {
    let Some(c) = claimed else {
        return "no claim".into();
    };
    let Some(m) = measured else {
        return if q == Quantity::Duration {
            "not settled".into()
        } else {
            "not measured".into()
        };
    };
    if m == 0.0 {
        return "zero".into();
    }
    let d = (m.abs() / c).log10();
    let base = if d.abs() < 0.5 {
        "same order".to_string()
    } else {
        format!("×10^{}", d.round() as i64)
    };
    if q == Quantity::Duration {
        format!("{base} ({:+.0} %)", (m - c) / c * 100.0)
    } else {
        base
    }
}

/// What the paragraph on inconsistencies needs from one case.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct CaseFacts {
    pub name: String,
    pub model: ModelKind,
    pub te_s: f64,
    pub n_ips: usize,
    pub paper: PaperCase,
    pub coupled: Measures,
    pub paper_form: Measures,
    /// Spin rate change predicted by conservation of H_x between the stowed and the
    /// deployed composite, ω_x0·(J_x,stowed/J_x,deployed − 1), rev/s.
    pub predicted_dw_rev_s: f64,
    /// The same relative to ω_x0.
    pub predicted_dw_rel: f64,
    /// e_ω,x at the end of the run, rev/s: coupled, paper form.
    pub end_ewx_rev_s: (f64, f64),
    /// Roll (spin phase) deviation at the end, unwrapped, deg: coupled, paper form.
    pub end_roll_deg: (f64, f64),
    /// The end of the run, s.
    pub t_end_s: f64,
    /// Vector NRMSE of e_ω against the reference: coupled, paper form.
    pub ew_nrmse: (Option<f64>, Option<f64>),
    /// Model E: the largest tie stretch rate δ̇ at a tightening onset (coupled), m/s.
    pub max_onset_rate_m_s: Option<f64>,
    /// m_k / m0.
    pub mass_ratio: f64,
    /// The largest ‖e_v‖ of the coupled model, m/s.
    pub ev_max_m_s: f64,
}

fn single(duration: Option<f64>, f: &CaseFacts) -> Option<f64> {
    duration.map(|d| d - (f.n_ips as f64 - 1.0) * f.te_s)
}

fn opt(x: Option<f64>, sig: usize) -> String {
    x.map_or_else(|| "—".into(), |v| fmt_sig(v, sig))
}

/// The paragraph(s) on what cannot hold at once (docs/physics.md §9), every number measured or
/// derived from the scenario.
pub(crate) fn inconsistency_text(facts: &[CaseFacts]) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "### What cannot hold at once\n\nThe paper's numbers are not all mutually consistent, and this report shows that rather than tune parameters to hide it. Every number below is measured from the trajectories or derived from the scenario.\n"
    );
    // 1. Durations → single-IPS times.
    for model in [ModelKind::Unfold, ModelKind::Expand] {
        let mine: Vec<&CaseFacts> = facts.iter().filter(|f| f.model == model).collect();
        if mine.len() < 2 {
            continue;
        }
        let name = match model {
            ModelKind::Unfold => "U",
            ModelKind::Expand => "E",
        };
        let mut parts = Vec::new();
        let (mut paper_t, mut ours_t) = (Vec::new(), Vec::new());
        for f in &mine {
            let (p, c) = (
                single(f.paper.duration_s(), f),
                single(f.coupled.duration_s, f),
            );
            paper_t.extend(p);
            ours_t.extend(c);
            parts.push(format!(
                "te = {} s: paper {} s, coupled {} s, paper form {} s",
                fmt_trim(f.te_s, 4),
                opt(p, 2),
                opt(c, 3),
                opt(single(f.paper_form.duration_s, f), 3),
            ));
        }
        let spread = |v: &[f64]| {
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                    (a.min(*x), b.max(*x))
                });
            (v.len() >= 2 && lo > 0.0).then(|| hi / lo)
        };
        let (sp, so) = (spread(&paper_t), spread(&ours_t));
        let conclusion = match (sp, so) {
            (Some(p), Some(c)) if p - 1.0 > 2.0 * (c - 1.0) => format!(
                "The paper's single-IPS times differ by a factor {}, the coupled model's by {}: each IPS is locked until its own release and then deploys in much the same way (only the slightly changed spin couples them), so the single-IPS time hardly depends on te, and no one set of parameters reproduces both of the paper's durations.",
                fmt_sig(p, 3),
                fmt_sig(c, 3)
            ),
            (Some(p), Some(c)) => format!(
                "The paper's single-IPS times differ by a factor {}, the coupled model's by {}.",
                fmt_sig(p, 3),
                fmt_sig(c, 3)
            ),
            _ => "A run that does not settle has no single-IPS time.".into(),
        };
        let _ = writeln!(
            o,
            "* **Durations ({name}).** The last IPS is released at (n − 1)·te, so a duration D implies a single-IPS deployment time D − (n − 1)·te — {}. {conclusion}",
            parts.join("; ")
        );
    }
    // 2. Spin.
    for f in facts {
        let claim = |q: Quantity| {
            f.paper
                .claims
                .iter()
                .find(|c| c.quantity == q)
                .and_then(|c| c.value)
        };
        let (claim_ew, claim_ea) = (claim(Quantity::Ew), claim(Quantity::Ea));
        let mut text = format!(
            "* **Spin (`{}`).** Moving the IPS outward raises J_x from the stowed to the deployed composite; conserving the spin-axis angular momentum changes the spin by {} % of ω_x0, Δω_x = {} rev/s. The coupled model ends with e_ω,x = {} rev/s (paper form {} rev/s).",
            f.name,
            fmt_sig(f.predicted_dw_rel * 100.0, 3),
            fmt_sig(f.predicted_dw_rev_s, 3),
            fmt_sig(f.end_ewx_rev_s.0, 3),
            fmt_sig(f.end_ewx_rev_s.1, 3),
        );
        if let Some(c) = claim_ew {
            let p = Some(f.predicted_dw_rev_s.abs());
            if same_order(p, Some(c)) {
                let _ = write!(text, " That is the paper's e_ω ~{} rev/s.", order(c));
            } else {
                let _ = write!(
                    text,
                    " A momentum-conserving model therefore cannot give the paper's e_ω ~{} rev/s ({}).",
                    order(c),
                    verdict(Quantity::Ew, p, Some(c))
                );
            }
        }
        let _ = write!(
            text,
            " The spin phase then drifts without bound: the roll deviation is {} deg at t = {} s (paper form {} deg) and grows by ≈ {} deg each second",
            fmt_sig(f.end_roll_deg.0, 3),
            fmt_trim(f.t_end_s, 4),
            fmt_sig(f.end_roll_deg.1, 3),
            fmt_sig(f.end_ewx_rev_s.0.abs() * 360.0, 3),
        );
        match claim_ea {
            Some(c) if !same_order(Some(f.end_roll_deg.0.abs()), Some(c)) => {
                let _ = write!(
                    text,
                    ", so no momentum-conserving model gives the paper's e_a ~{} deg either: the angle deviation is set by how long one looks.",
                    order(c)
                );
            }
            _ => text.push('.'),
        }
        let _ = writeln!(o, "{text}");
    }
    // 2b. Velocity at tightening (model E).
    for f in facts.iter().filter(|f| f.model == ModelKind::Expand) {
        let (Some(rate), Some(claim)) = (
            f.max_onset_rate_m_s,
            f.paper
                .claims
                .iter()
                .find(|c| c.quantity == Quantity::EvTight)
                .and_then(|c| c.value),
        ) else {
            continue;
        };
        let dv = f.mass_ratio * rate;
        let _ = writeln!(
            o,
            "* **Velocity at tightening (`{}`).** A tightening stops the outward motion of one IPS (tie stretch rate at most {} m/s at onset, measured); by momentum conservation the satellite's velocity changes per pulse by about (m_k/m0)·δ̇ ≈ {} m/s, and the coupled model's largest ‖e_v‖ over the whole run is {} m/s — not the paper's ~{} m/s at tightening{}.",
            f.name,
            fmt_sig(rate, 3),
            fmt_sig(dv, 3),
            fmt_sig(f.ev_max_m_s, 3),
            order(claim),
            if same_order(Some(f.ev_max_m_s), Some(claim)) {
                " (the same order after all)"
            } else {
                ""
            }
        );
    }
    // 3. Which claims only the paper form reproduces.
    let mut only_paper = Vec::new();
    let mut only_coupled = Vec::new();
    let (mut n_claims, mut n_coupled, mut n_paper) = (0, 0, 0);
    for f in facts {
        for c in f.paper.claims.iter().filter(|c| c.value.is_some()) {
            n_claims += 1;
            let cm = same_order(f.coupled.get(c.quantity), c.value);
            let pm = same_order(f.paper_form.get(c.quantity), c.value);
            n_coupled += usize::from(cm);
            n_paper += usize::from(pm);
            let tag = format!("{} `{}`", c.quantity.label(), f.name);
            if pm && !cm {
                only_paper.push(tag);
            } else if cm && !pm {
                only_coupled.push(tag);
            }
        }
    }
    let list = |v: &[String]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    let nr: Vec<String> = facts
        .iter()
        .map(|f| {
            format!(
                "`{}` coupled {}, paper form {}",
                f.name,
                opt(f.ew_nrmse.0, 3),
                opt(f.ew_nrmse.1, 3)
            )
        })
        .collect();
    let suggestion = if only_paper.is_empty() {
        "The paper form reproduces no claim that the coupled model misses."
    } else {
        "That the published equations reproduce numbers a momentum-conserving model cannot suggests that the paper's figures mix the two."
    };
    let _ = writeln!(
        o,
        "* **The paper form.** Of {n_claims} stated orders of magnitude, the coupled model matches {n_coupled} and the paper form (eqs. 9/12 as published, which do not conserve angular momentum) {n_paper}. Matched by the paper form only: {}. Matched by the coupled model only: {}. {suggestion} The reference decides between them: the vector NRMSE of e_ω against it is {}.",
        list(&only_paper),
        list(&only_coupled),
        nr.join("; ")
    );
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdict_rounds_decades() {
        assert_eq!(verdict(Quantity::Er, Some(0.02), Some(1e-2)), "same order");
        assert_eq!(verdict(Quantity::Er, Some(0.5), Some(1e-2)), "×10^2");
        assert_eq!(verdict(Quantity::Ew, Some(1e-4), Some(1e-2)), "×10^-2");
        assert_eq!(
            verdict(Quantity::Duration, Some(0.5), Some(0.59)),
            "same order (-15 %)"
        );
        assert_eq!(verdict(Quantity::Impulse, Some(1.0), None), "no claim");
    }

    #[test]
    fn claims_text() {
        let c = Claim {
            quantity: Quantity::Er,
            value: Some(1e-2),
        };
        assert_eq!(claim_text(&c), "~1e-2 m");
        let c = Claim {
            quantity: Quantity::Ea,
            value: Some(1.0),
        };
        assert_eq!(claim_text(&c), "~1e0 deg");
        let c = Claim {
            quantity: Quantity::Duration,
            value: Some(0.59),
        };
        assert_eq!(claim_text(&c), "≈ 0.59 s");
    }
}
