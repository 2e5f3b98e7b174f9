//! The stepping loop of model U, shared by both joint kinds and the stowed flight: steps on
//! the clock's grid cut short at every release, scheduled action (a cover separation, a
//! scheduled latch) and output row; a row's loads from the satellite's momentum change over
//! the step after it; hinges latched where their angle changes sign (docs/physics.md §10).

use nalgebra::Vector3;
use spinsat_scenario::{BodyState, HingeState, Sample};

use super::{UnfoldSim, internal};
use crate::ReferenceError;
use crate::model::{Inertial, UnfoldModel};
use crate::run::{RowFlags, RunOutput, check_states, unit};
use crate::schedule::Clock;

/// Hinge angle and rate from the body states: δq = q0*⊗q_k is a rotation about x by α, and
/// α̇ = x̂·(ω_k − δRᵀω_0).
pub(crate) fn hinge_state(sat: &BodyState, pack: &BodyState) -> HingeState {
    let dq = unit(&sat.q).inverse() * unit(&pack.q);
    let alpha_rad = 2.0 * dq.quaternion().i.atan2(dq.quaternion().w);
    let alpha_rad = wrap_pi(alpha_rad);
    let w_rel = pack.w_rad_s - dq.inverse() * sat.w_rad_s;
    HingeState {
        alpha_rad,
        alpha_dot_rad_s: w_rel.x,
    }
}

fn wrap_pi(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = a - tau * (a / tau).round();
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

/// Satellite disturbance (F_d, M_d in B0) from its momentum change over one step:
/// F_d = R0ᵀ m0 (v0⁺ − v0)/h, M_d = J0 ω̇0 + ω0 × J0 ω0 with ω̇0 = R0ᵀ(R0⁺ω0⁺ − R0ω0)/h
/// (the rate of the satellite's own momenta, lock loads included).
pub(crate) fn loads_from_momentum(
    sat: &Inertial,
    before: &BodyState,
    after: &BodyState,
    h_s: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let q0 = unit(&before.q);
    let q1 = unit(&after.q);
    let a_n = (after.v_m_s - before.v_m_s) / h_s;
    let wdot_n = (q1 * after.w_rad_s - q0 * before.w_rad_s) / h_s;
    let wdot_b = q0.inverse() * wdot_n;
    let j = &sat.inertia_kg_m2;
    let w = &before.w_rad_s;
    let fd = q0.inverse() * (a_n * sat.mass_kg);
    let md = j * wdot_b + w.cross(&(j * w));
    (fd, md)
}

/// Run model U at one step size, producing a row at every instant of `outputs` (sorted,
/// containing 0 and the end).
pub(crate) fn run(
    model: &UnfoldModel,
    kind: crate::JointKind,
    outputs: &[f64],
    dt_s: f64,
    substeps: usize,
    progress: &dyn Fn(f64),
) -> Result<RunOutput, ReferenceError> {
    let span = Span::whole(outputs)?;
    match kind {
        crate::JointKind::Multibody => {
            let mut sim = super::MultibodySim::new(model, &model.initial, dt_s, substeps)?;
            drive(&mut sim, model, outputs, dt_s, span, progress)
        }
        crate::JointKind::Impulse => {
            let mut sim = super::ImpulseSim::new(model, dt_s, substeps);
            drive(&mut sim, model, outputs, dt_s, span, progress)
        }
    }
}

/// The time span one drive covers: from `t0_s` with the rows of `outputs` it serves, to
/// `t_end_s`. Stepping never goes beyond `stop_s` (the end of a stage): a row there is
/// measured over the last step before it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Span {
    pub t0_s: f64,
    pub t_end_s: f64,
    pub stop_s: f64,
}

impl Span {
    /// The whole case: from 0 to the last output (one step beyond it for its loads).
    pub fn whole(outputs: &[f64]) -> Result<Span, ReferenceError> {
        let end = *outputs
            .last()
            .ok_or_else(|| internal("no output instants"))?;
        Ok(Span {
            t0_s: 0.0,
            t_end_s: end,
            stop_s: f64::INFINITY,
        })
    }
}

/// A row waiting for its loads (the momentum change over the step that follows it).
struct Pending {
    t_s: f64,
    bodies: Vec<BodyState>,
    hinges: Vec<HingeState>,
    released: Vec<bool>,
    extras: Vec<BodyState>,
    /// Satellite state at the start of the step whose momentum change gives the loads.
    from: BodyState,
    /// Steps still to skip before measuring (the release transient of impulse joints).
    skip: usize,
}

/// Where on a step of length `h` the cubic Hermite through (α, α̇) at its ends crosses
/// zero, as a fraction of the step (α(0) > 0 ≥ α(h)); bisection, 60 halvings.
fn crossing(start: (f64, f64), end: (f64, f64), h: f64) -> f64 {
    let (a0, d0, a1, d1) = (start.0, start.1 * h, end.0, end.1 * h);
    let at = |s: f64| {
        let (s2, s3) = (s * s, s * s * s);
        (2.0 * s3 - 3.0 * s2 + 1.0) * a0
            + (s3 - 2.0 * s2 + s) * d0
            + (-2.0 * s3 + 3.0 * s2) * a1
            + (s3 - s2) * d1
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if at(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Drive `sim` over `span`, serving the rows of `outputs` inside it.
pub(crate) fn drive(
    sim: &mut dyn UnfoldSim,
    model: &UnfoldModel,
    outputs: &[f64],
    dt_s: f64,
    span: Span,
    progress: &dyn Fn(f64),
) -> Result<RunOutput, ReferenceError> {
    let clock = Clock::new(dt_s);
    let end_s = span.t_end_s;
    let mut released: Vec<bool> = (0..model.n)
        .map(|k| model.release_s[k] < span.t0_s - clock.tol_at(span.t0_s))
        .collect();
    let mut latched = vec![false; model.n];
    let mut out = RunOutput::default();
    let mut t_s = span.t0_s;
    let mut next_out = outputs.partition_point(|&t| t < t_s - clock.tol_at(t_s));
    let mut pending: Option<Pending> = None;
    let report_every = ((end_s / dt_s) as u64 / 200).max(1);
    let sign = if model.alpha0_rad < 0.0 { -1.0 } else { 1.0 };
    let mut alphas_before: Vec<(f64, f64)> = Vec::new();
    let mut t_before = t_s;
    loop {
        // A stage ends at its stop: what happens there is the next stage's.
        if t_s >= span.stop_s - clock.tol_at(span.stop_s) {
            break;
        }
        let mut released_now = false;
        for (k, done) in released.iter_mut().enumerate() {
            if !*done && model.release_s[k] <= t_s + clock.tol_at(t_s) {
                sim.release(k)?;
                *done = true;
                released_now = true;
            }
        }
        sim.act(t_s, clock.tol_at(t_s))?;
        // Latches scheduled at this instant (a Richardson pair's common instants).
        if model.latch && !model.latch_at_s.is_empty() {
            for k in 0..model.n {
                if released[k]
                    && !latched[k]
                    && (model.latch_at_s[k] - t_s).abs() <= clock.tol_at(t_s)
                {
                    sim.lock(k)?;
                    latched[k] = true;
                }
            }
        }
        let now = sim.bodies();
        check_states(t_s, &now)?;
        // Latches located on the step just taken: α changed sign (docs/physics.md §10).
        if model.latch && model.latch_at_s.is_empty() && !alphas_before.is_empty() {
            for k in 0..model.n {
                let hs = hinge_state(&now[0], &now[k + 1]);
                let end = (hs.alpha_rad * sign, hs.alpha_dot_rad_s * sign);
                let (start, h) = (alphas_before[k], t_s - t_before);
                if released[k] && !latched[k] && start.0 > 0.0 && end.0 <= 0.0 {
                    out.latches
                        .push((k, t_before + h * crossing(start, end, h)));
                    sim.lock(k)?;
                    latched[k] = true;
                }
            }
        }
        let now = sim.bodies();
        alphas_before = (0..model.n)
            .map(|k| {
                let hs = hinge_state(&now[0], &now[k + 1]);
                (hs.alpha_rad * sign, hs.alpha_dot_rad_s * sign)
            })
            .collect();
        t_before = t_s;
        if next_out < outputs.len()
            && outputs[next_out] <= end_s + clock.tol_at(end_s)
            && outputs[next_out] <= t_s + clock.tol_at(t_s)
        {
            let hinges: Vec<HingeState> =
                now[1..].iter().map(|p| hinge_state(&now[0], p)).collect();
            pending = Some(Pending {
                t_s: outputs[next_out],
                from: now[0],
                bodies: now.clone(),
                hinges,
                released: released.clone(),
                extras: sim.extras(),
                skip: if released_now {
                    sim.release_transient_steps()
                } else {
                    0
                },
            });
            next_out += 1;
        }
        let next_release = (0..model.n)
            .filter(|&k| !released[k])
            .map(|k| model.release_s[k])
            .fold(f64::INFINITY, f64::min);
        let next_latch = if model.latch && !model.latch_at_s.is_empty() {
            (0..model.n)
                .filter(|&k| !latched[k] && model.latch_at_s[k] > t_s + clock.tol_at(t_s))
                .map(|k| model.latch_at_s[k])
                .fold(f64::INFINITY, f64::min)
        } else {
            f64::INFINITY
        };
        let next_output = outputs
            .get(next_out)
            .copied()
            .filter(|&t| t <= end_s + clock.tol_at(end_s))
            .unwrap_or(f64::INFINITY);
        let hard = next_release
            .min(next_output)
            .min(next_latch)
            .min(sim.next_action_s(t_s + clock.tol_at(t_s)))
            .min(span.stop_s);
        let t_next = clock.next_end(t_s, hard);
        let h_s = t_next - t_s;
        sim.step(h_s);
        out.steps += 1;
        model.deadline.check(out.steps, t_next)?;
        if out.steps % report_every == 0 {
            progress((t_next / end_s).min(1.0));
        }
        if let Some(mut p) = pending.take() {
            let after = sim.bodies();
            // Skip only while no row is due at the end of this step.
            let row_due = next_output <= t_next + clock.tol_at(t_next);
            if p.skip > 0 && !row_due {
                p.skip -= 1;
                p.from = after[0];
                pending = Some(p);
            } else {
                let (fd_n, md_n_m) = loads_from_momentum(&model.satellite, &p.from, &after[0], h_s);
                let alphas: Vec<f64> = p.hinges.iter().map(|h| h.alpha_rad).collect();
                out.samples.push(Sample {
                    t_s: p.t_s,
                    e_spring_j: model.spring_energy_j(&alphas),
                    bodies: p.bodies,
                    hinges: p.hinges,
                    fd_n,
                    md_n_m,
                });
                out.extras.push(p.extras);
                out.flags.push(RowFlags {
                    released: p.released,
                    taut: Vec::new(),
                });
            }
        }
        t_s = t_next;
        let served = next_out >= outputs.len() || outputs[next_out] > end_s + clock.tol_at(end_s);
        if served && pending.is_none() && span.stop_s.is_infinite() {
            break;
        }
    }
    progress(1.0);
    Ok(out)
}
