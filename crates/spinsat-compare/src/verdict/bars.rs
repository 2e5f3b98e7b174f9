//! The measures of a verdict and their bars.

use serde::Serialize;
use spinsat_scenario::ModelKind;

use crate::error::CompareError;

/// A measure of the verdict table. Its key (`e-omega`, `pulse-onset`, …) names it on the
/// command line (`--bar pulse-onset=2e-7`) and in JSON.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Measure {
    /// Vector NRMSE of e_ω = ω0 − ω0,ff.
    EOmega,
    /// Vector NRMSE of F_d over the whole trace.
    Fd,
    /// Vector NRMSE of M_d over the whole trace.
    Md,
    /// Largest |α_k − α_k,ref| over the rows and hinges, rad (model U).
    HingeAngle,
    /// Vector NRMSE of F_d outside the stop-pulse windows (model E).
    FdOutsidePulses,
    /// Vector NRMSE of M_d outside the stop-pulse windows (model E).
    MdOutsidePulses,
    /// Number of pulses left unpaired, over all ties, when the pulses of each IPS are paired
    /// by onset (each the other's nearest, model E): the pulses one file has and the other
    /// has not.
    PulseCount,
    /// Largest |Δ onset| of a pulse, s (model E).
    PulseOnset,
    /// Largest relative difference of a pulse impulse ∫T dt (model E).
    PulseImpulse,
    /// Largest relative difference of a pulse peak tension (model E).
    PulsePeak,
    /// Largest |Δθ| of the composite on board, rad (a flight).
    Nutation,
    /// Largest |Δ(ω0·x̂)| over the largest |ω0·x̂| of the reference (a flight).
    SpinRate,
    /// Largest ‖Δv‖ of a departed cover's CoM over its separation speed (a flight).
    CoverVelocity,
    /// Largest ‖Δω‖ of a departed cover over its largest ‖ω‖ (a flight).
    CoverRate,
}

impl Measure {
    /// Every measure, in table order.
    pub const ALL: [Measure; 14] = [
        Measure::EOmega,
        Measure::Fd,
        Measure::Md,
        Measure::HingeAngle,
        Measure::PulseCount,
        Measure::PulseOnset,
        Measure::PulseImpulse,
        Measure::PulsePeak,
        Measure::FdOutsidePulses,
        Measure::MdOutsidePulses,
        Measure::Nutation,
        Measure::SpinRate,
        Measure::CoverVelocity,
        Measure::CoverRate,
    ];

    /// The key on the command line and in JSON.
    pub fn key(self) -> &'static str {
        match self {
            Measure::EOmega => "e-omega",
            Measure::Fd => "fd",
            Measure::Md => "md",
            Measure::HingeAngle => "hinge-angle",
            Measure::FdOutsidePulses => "fd-outside-pulses",
            Measure::MdOutsidePulses => "md-outside-pulses",
            Measure::PulseCount => "pulse-count",
            Measure::PulseOnset => "pulse-onset",
            Measure::PulseImpulse => "pulse-impulse",
            Measure::PulsePeak => "pulse-peak",
            Measure::Nutation => "nutation",
            Measure::SpinRate => "spin-rate",
            Measure::CoverVelocity => "cover-velocity",
            Measure::CoverRate => "cover-rate",
        }
    }

    /// The measure of `key`.
    pub fn from_key(key: &str) -> Option<Measure> {
        Measure::ALL.into_iter().find(|m| m.key() == key)
    }

    /// What it is, for the table.
    pub fn label(self) -> &'static str {
        match self {
            Measure::EOmega => "e_ω NRMSE",
            Measure::Fd => "F_d NRMSE",
            Measure::Md => "M_d NRMSE",
            Measure::HingeAngle => "max |Δα|",
            Measure::FdOutsidePulses => "F_d NRMSE outside the pulses",
            Measure::MdOutsidePulses => "M_d NRMSE outside the pulses",
            Measure::PulseCount => "pulses unmatched",
            Measure::PulseOnset => "pulse onset, max |Δt|",
            Measure::PulseImpulse => "pulse impulse, max rel. diff.",
            Measure::PulsePeak => "pulse peak, max rel. diff.",
            Measure::Nutation => "nutation θ, max |Δθ|",
            Measure::SpinRate => "spin rate, max rel. diff.",
            Measure::CoverVelocity => "cover CoM velocity, max |Δv|/ΔV",
            Measure::CoverRate => "cover rate, max rel. diff.",
        }
    }

    /// Unit of its value ("" for a ratio or a count).
    pub fn unit(self) -> &'static str {
        match self {
            Measure::HingeAngle | Measure::Nutation => "rad",
            Measure::PulseOnset => "s",
            _ => "",
        }
    }

    /// Whether the measure is judged for `model` by default (the whole-trace F_d and M_d
    /// NRMSE of model E are shown only: see the module docs). The flight measures apply to
    /// both models (their lines appear in a flight's verdict only).
    pub fn applies_to(self, model: ModelKind) -> bool {
        if self.is_flight() {
            return true;
        }
        match model {
            ModelKind::Unfold => matches!(
                self,
                Measure::EOmega | Measure::Fd | Measure::Md | Measure::HingeAngle
            ),
            ModelKind::Expand => !matches!(self, Measure::HingeAngle),
        }
    }

    /// Whether it is one of a whole flight's measures.
    pub fn is_flight(self) -> bool {
        matches!(
            self,
            Measure::Nutation | Measure::SpinRate | Measure::CoverVelocity | Measure::CoverRate
        )
    }

    /// Whether it is an NRMSE (what `--tolerance` sets).
    pub fn is_nrmse(self) -> bool {
        matches!(
            self,
            Measure::EOmega
                | Measure::Fd
                | Measure::Md
                | Measure::FdOutsidePulses
                | Measure::MdOutsidePulses
        )
    }
}

/// The bars of the judged measures (a measure without a bar is shown, not judged).
#[derive(Clone, Debug, PartialEq)]
pub struct Bars {
    model: Option<ModelKind>,
    bars: Vec<(Measure, f64)>,
}

impl Bars {
    /// No bar at all: every measure is shown only.
    pub fn none() -> Bars {
        Bars {
            model: None,
            bars: Vec::new(),
        }
    }

    /// The default bars of `model`: a few times the agreement that the coupled analytic
    /// model reaches against the rapier reference at their default settings (measured by
    /// the gate tests on the default fixture, where the reference's own error, measured
    /// against a finer run, is of the same order), and orders of magnitude below what the
    /// published ("paper") formulation or a model with one wrong term gives:
    /// * model U — e_ω, F_d, M_d NRMSE ≤ 1e-6 and max |Δα| ≤ 1e-6 rad: measured 1.4e-7,
    ///   2.8e-7, 1.5e-7 and 5e-8 rad; the paper form is at 0.6–1.
    /// * model E — e_ω NRMSE ≤ 1e-6 (measured 1.2e-7–1.7e-7); every pulse matched; onsets
    ///   within 1e-7 s (measured 1.3e-8–3.1e-8 s); impulses within 2e-5 and peaks within
    ///   3e-5 (measured 3.2e-6 and 7.0e-6); F_d, M_d NRMSE outside the pulse windows ≤
    ///   1e-4 (measured 1.4e-5 and 6.6e-6). A model that damps dΔ/dt instead of Δ̇ fails
    ///   every one of them against the reference goldens (e_ω 1.5e-3–2.6e-3, onsets
    ///   5e-5–1.2e-4 s, impulses 7e-4–1.8e-3, peaks 1.1e-3–1.6e-3, loads outside the pulses
    ///   1.5e-3–2.3e-3); the paper form is at e_ω ≈ 1.
    pub fn default_for(model: ModelKind) -> Bars {
        let bars = match model {
            ModelKind::Unfold => vec![
                (Measure::EOmega, 1e-6),
                (Measure::Fd, 1e-6),
                (Measure::Md, 1e-6),
                (Measure::HingeAngle, 1e-6),
            ],
            ModelKind::Expand => vec![
                (Measure::EOmega, 1e-6),
                (Measure::PulseCount, 0.0),
                (Measure::PulseOnset, 1e-7),
                (Measure::PulseImpulse, 2e-5),
                (Measure::PulsePeak, 3e-5),
                (Measure::FdOutsidePulses, 1e-4),
                (Measure::MdOutsidePulses, 1e-4),
            ],
        };
        Bars {
            model: Some(model),
            bars,
        }
    }

    /// The default bars of a flight of `model`: [`Bars::default_for`] and the flight's
    /// measures, each a few times the agreement of the coupled model with the reference
    /// through the flight's stages, measured on the default fixture's flights — model U to
    /// 8 s (the gate flies its first 4 s) and model E to 2 s (the gate's), E also to 12 s — by `cargo run
    /// --release --example flight_reference -- --case flight-unfold --end 8 --wrong` (and
    /// `--case flight-expand --end 2`, `--end 12 --halving`):
    ///
    /// | measure | bar | U, 8 s | E, 2 s | E, 12 s | m_c ΔV (U 8 s / E 2 s) | cover 1 mass +1 % (U 8 s / E 2 s) |
    /// |---|---:|---:|---:|---:|---:|---:|
    /// | θ, max \|Δθ\| (rad) | 2e-8 | 4.2e-9 | 1.7e-9 | 4.9e-8 | 4.3e-9 / 1.7e-9 | **2.6e-7** / **2.6e-7** |
    /// | spin rate | 1e-7 | 1.0e-8 | 2.3e-8 | 2.3e-8 | 1.5e-8 / 2.7e-8 | 9.7e-9 / 2.2e-8 |
    /// | cover CoM velocity / ΔV | 5e-6 | 9.9e-7 | 9.9e-7 | 9.9e-7 | **3.2e-3** / **3.2e-3** | **5.3e-4** / **5.3e-4** |
    /// | cover rate | 2e-7 | 3.3e-8 | 8.1e-9 | 7.1e-8 | 3.3e-8 / 9.4e-9 | **1.6e-6** / **1.6e-6** |
    ///
    /// The wrong models fail by 640× (m_c ΔV: the covers' velocity) and by 106×, 13× and
    /// 7.8× (the cover's mass: the covers' velocity, θ, the covers' rate); their e_ω, F_d
    /// and M_d fail too for the mass. The spin rate is the satellite's, which neither error
    /// moves (a radial impulse has no moment about x, and the covers leave co-rotating):
    /// its bar stands on the agreement alone, ten times U's and four times E's. For model E
    /// θ and the spin rate are taken outside the stop pulses' windows (see
    /// `flight_lines`).
    ///
    /// The reference's own error grows with the flight's length: halving its step divides
    /// the differences at 12 s of model E by 4.1 (θ), 3.9 (cover velocity) and 4.6 (cover
    /// rate) — its O(h²) error after the extrapolation, not the model's — and θ reaches
    /// 4.9e-8 rad there. Judge a flight longer than ≈ 10 s at bars of its own (`--bar`, as
    /// the thorough tier's long flights are; examples/flight_reference.rs measures them).
    pub fn default_for_flight(model: ModelKind) -> Bars {
        let mut b = Bars::default_for(model);
        b.bars.extend([
            (Measure::Nutation, 2e-8),
            (Measure::SpinRate, 1e-7),
            (Measure::CoverVelocity, 5e-6),
            (Measure::CoverRate, 2e-7),
        ]);
        b
    }

    /// The bar of `measure`, if it is judged.
    pub fn get(&self, measure: Measure) -> Option<f64> {
        self.bars.iter().find(|(m, _)| *m == measure).map(|x| x.1)
    }

    /// The judged measures and their bars.
    pub fn iter(&self) -> impl Iterator<Item = (Measure, f64)> + '_ {
        self.bars.iter().copied()
    }

    /// Judge `measure` against `bar` (a finite number ≥ 0; 0 only for the pulse count).
    /// A measure that does not apply to the bars' model is an error.
    pub fn set(&mut self, measure: Measure, bar: f64) -> Result<(), CompareError> {
        let bad = |message: String| CompareError::InvalidInput {
            what: format!("bar `{}`", measure.key()),
            message,
        };
        let ok = bar.is_finite() && (bar > 0.0 || (bar == 0.0 && measure == Measure::PulseCount));
        if !ok {
            return Err(bad(format!(
                "must be a finite number > 0{}, got {bar}",
                if measure == Measure::PulseCount {
                    " (or 0)"
                } else {
                    ""
                }
            )));
        }
        if let Some(model) = self.model
            && !measure.applies_to(model)
        {
            return Err(bad(format!(
                "does not apply to model {} (its measures: {})",
                model.as_str(),
                Measure::ALL
                    .iter()
                    .filter(|m| m.applies_to(model))
                    .map(|m| m.key())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        match self.bars.iter_mut().find(|(m, _)| *m == measure) {
            Some(slot) => slot.1 = bar,
            None => self.bars.push((measure, bar)),
        }
        Ok(())
    }

    /// Every judged NRMSE bar set to `bar` (what `--tolerance` does).
    pub fn set_nrmse(&mut self, bar: f64) -> Result<(), CompareError> {
        let nrmse: Vec<Measure> = self
            .bars
            .iter()
            .map(|(m, _)| *m)
            .filter(|m| m.is_nrmse())
            .collect();
        for m in nrmse {
            self.set(m, bar)?;
        }
        Ok(())
    }

    /// Apply `key=value` (e.g. `pulse-onset=2e-7`).
    pub fn set_assignment(&mut self, text: &str) -> Result<(), CompareError> {
        let bad = |message: String| CompareError::InvalidInput {
            what: format!("--bar {text}"),
            message,
        };
        let (key, value) = text
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=VALUE, e.g. pulse-onset=2e-7".into()))?;
        let measure = Measure::from_key(key.trim()).ok_or_else(|| {
            bad(format!(
                "unknown measure `{}`; known: {}",
                key.trim(),
                Measure::ALL
                    .iter()
                    .map(|m| m.key())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?;
        let bar: f64 = value
            .trim()
            .parse()
            .map_err(|_| bad(format!("`{}` is not a number", value.trim())))?;
        self.set(measure, bar)
    }
}
