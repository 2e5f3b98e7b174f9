//! The conservation audit (docs/physics.md §5): momentum, angular momentum about the system CoM,
//! energy with the potential recomputed from the body states, quaternion norms — and
//! tolerances that carry their scale.

use nalgebra::{Matrix3, Vector3, Vector6};
use serde::Serialize;
use spinsat_scenario::{BodyState, Case, ModelKind, Scenario, Trajectory, body_name};

use crate::error::CompareError;
use crate::kinematics::{hinge_angle_rad, relative, rotation_vector, tie_stretch, unit};
use crate::metrics::ratio;
use crate::resample::validate;

mod flight;
mod summary;
mod tolerance;

pub use flight::{FlightAudit, SeparationCheck, StageAudit, audit_flight, effective_mass_kg};
pub use summary::{AuditSummary, DECADE_FLOOR, Figure};
pub use tolerance::{
    AuditMetric, Scale, Tolerance, Verdict, analytic_tolerances, reference_tolerances,
};

/// The per-sample quantities of an audit.
#[derive(Clone, Debug, PartialEq)]
pub struct AuditSeries {
    /// Times, s.
    pub t_s: Vec<f64>,
    /// P = Σ m_i v_i, N·s.
    pub momentum_n_s: Vec<Vector3<f64>>,
    /// H = Σ (R_i J_i ω_i + m_i (r_i − c) × (v_i − v_c)) about the system CoM c, N·m·s.
    pub angular_momentum_n_m_s: Vec<Vector3<f64>>,
    /// Σ ½ m_i |v_i|² + ½ ω_iᵀ J_i ω_i, J.
    pub kinetic_j: Vec<f64>,
    /// Spring and stop potential recomputed from the body states, J.
    pub potential_j: Vec<f64>,
    /// The model's own `e_spring` column, J (only for the consistency figure).
    pub reported_spring_j: Vec<f64>,
}

impl AuditSeries {
    /// Total energy E = kinetic + recomputed potential, J.
    pub fn energy_j(&self) -> Vec<f64> {
        self.kinetic_j
            .iter()
            .zip(&self.potential_j)
            .map(|(k, v)| k + v)
            .collect()
    }
}

/// One episode of rising energy: from a running minimum to the highest point before the
/// energy falls below that minimum again.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EnergyRise {
    /// Time of the minimum the rise starts from, s.
    pub t_from_s: f64,
    /// Time of the highest point of the episode, s.
    pub t_to_s: f64,
    /// E(t_to) − E(t_from), J.
    pub rise_j: f64,
    /// rise / E(0).
    pub rise_rel: f64,
}

/// Result of [`audit`]. Absolute figures carry their unit in the name; the relative ones
/// are methods (0/0 = 0, x/0 = ∞).
#[derive(Clone, Debug, PartialEq)]
pub struct Audit {
    /// `unfold` or `expand`.
    pub model: &'static str,
    /// Case name.
    pub case: String,
    /// Number of samples.
    pub samples: usize,
    /// First time, s.
    pub t_start_s: f64,
    /// Last time, s.
    pub t_end_s: f64,
    /// P(0), N·s.
    pub p0_n_s: Vector3<f64>,
    /// Momentum scale Σ_i m_i max_t |v_i| over every body, N·s.
    pub momentum_scale_n_s: f64,
    /// max_t |P − P(0)|, N·s.
    pub max_dp_n_s: f64,
    /// Where it occurs, s.
    pub t_max_dp_s: f64,
    /// H(0), N·m·s.
    pub h0_n_m_s: Vector3<f64>,
    /// max_t |H − H(0)|, N·m·s.
    pub max_dh_n_m_s: f64,
    /// Where it occurs, s.
    pub t_max_dh_s: f64,
    /// E(0), J.
    pub e0_j: f64,
    /// Largest energy rise max_t (E(t) − min_{s≤t} E(s)), J.
    pub max_rise_j: f64,
    /// Time of the minimum that rise starts from, s.
    pub rise_from_s: f64,
    /// Time the rise reaches its top, s.
    pub rise_to_s: f64,
    /// max_t |E − E(0)|, J.
    pub max_de_j: f64,
    /// Where it occurs, s.
    pub t_max_de_s: f64,
    /// max over every body and sample of ||q| − 1|.
    pub max_q_norm_error: f64,
    /// The body where it occurs (`sat`, `ips1`, …).
    pub q_norm_body: String,
    /// Where it occurs, s.
    pub t_q_norm_s: f64,
    /// max_t |e_spring(reported) − potential(recomputed)|, J.
    pub max_spring_mismatch_j: f64,
    /// Where it occurs, s.
    pub t_spring_mismatch_s: f64,
    /// The per-sample quantities.
    pub series: AuditSeries,
}

impl Audit {
    /// max |P − P(0)| / Σ m_i max_t |v_i|.
    pub fn momentum_drift_rel(&self) -> f64 {
        ratio(self.max_dp_n_s, self.momentum_scale_n_s)
    }

    /// max |H − H(0)| / |H(0)|.
    pub fn angular_momentum_drift_rel(&self) -> f64 {
        ratio(self.max_dh_n_m_s, self.h0_n_m_s.norm())
    }

    /// Largest energy rise / E(0).
    pub fn energy_rise_rel(&self) -> f64 {
        ratio(self.max_rise_j, self.e0_j)
    }

    /// max |E − E(0)| / E(0).
    pub fn energy_drift_rel(&self) -> f64 {
        ratio(self.max_de_j, self.e0_j)
    }

    /// max |e_spring − recomputed potential| / E(0).
    pub fn spring_mismatch_rel(&self) -> f64 {
        ratio(self.max_spring_mismatch_j, self.e0_j)
    }

    /// The metric in the given scale (Absolute: in the metric's unit).
    pub fn value(&self, metric: AuditMetric, scale: Scale) -> f64 {
        let raw = match metric {
            AuditMetric::MomentumDrift => self.max_dp_n_s,
            AuditMetric::AngularMomentumDrift => self.max_dh_n_m_s,
            AuditMetric::EnergyRise => self.max_rise_j,
            AuditMetric::EnergyDrift => self.max_de_j,
            AuditMetric::QuaternionNorm => self.max_q_norm_error,
            AuditMetric::SpringEnergyMismatch => self.max_spring_mismatch_j,
        };
        let den = match scale {
            Scale::Absolute => return raw,
            Scale::RelativeToMomentumScale => self.momentum_scale_n_s,
            Scale::RelativeToH0 => self.h0_n_m_s.norm(),
            Scale::RelativeToE0 => self.e0_j,
        };
        ratio(raw, den)
    }

    /// Episodes in which the energy climbs above its running minimum by more than
    /// `min_rise_rel`·E(0) (see [`EnergyRise`]). With damping there should be none; an
    /// integrator or a model that creates energy shows up here with its instants.
    pub fn energy_rises(&self, min_rise_rel: f64) -> Vec<EnergyRise> {
        let e = self.series.energy_j();
        let t = &self.series.t_s;
        let mut out = Vec::new();
        let mut i_min = 0;
        let mut open: Option<(usize, usize, f64)> = None; // (from, peak, rise)
        for i in 0..e.len() {
            if e[i] < e[i_min] {
                if let Some((from, peak, rise)) = open.take() {
                    out.push(self.rise(t, from, peak, rise));
                }
                i_min = i;
                continue;
            }
            let rise = e[i] - e[i_min];
            if ratio(rise, self.e0_j) > min_rise_rel {
                match open {
                    None => open = Some((i_min, i, rise)),
                    Some((from, _, best)) if rise > best => open = Some((from, i, rise)),
                    Some(_) => {}
                }
            }
        }
        if let Some((from, peak, rise)) = open {
            out.push(self.rise(t, from, peak, rise));
        }
        out
    }

    fn rise(&self, t: &[f64], from: usize, peak: usize, rise: f64) -> EnergyRise {
        EnergyRise {
            t_from_s: t[from],
            t_to_s: t[peak],
            rise_j: rise,
            rise_rel: ratio(rise, self.e0_j),
        }
    }

    /// A summary that snapshots stably: physical scales to 3 significant figures and
    /// every drift figure both as `{:.2e}` and as its decade (see [`Figure`]).
    pub fn summary(&self) -> AuditSummary {
        AuditSummary {
            model: self.model.into(),
            case: self.case.clone(),
            samples: self.samples,
            t_end_s: format!("{:.3e}", self.t_end_s),
            e0_j: format!("{:.3e}", self.e0_j),
            h0_n_m_s: format!("{:.3e}", self.h0_n_m_s.norm()),
            momentum_scale_n_s: format!("{:.3e}", self.momentum_scale_n_s),
            momentum_drift_rel: Figure::of(self.momentum_drift_rel()),
            angular_momentum_drift_rel: Figure::of(self.angular_momentum_drift_rel()),
            energy_rise_rel: Figure::of(self.energy_rise_rel()),
            energy_drift_rel: Figure::of(self.energy_drift_rel()),
            quaternion_norm_error: Figure::of(self.max_q_norm_error),
            spring_energy_mismatch_rel: Figure::of(self.spring_mismatch_rel()),
        }
    }
}

/// Body `b` of the audit: the satellite and IPS (`n` of them with the satellite), then the
/// covers.
fn name(b: usize, n: usize) -> String {
    if b < n {
        body_name(b)
    } else {
        spinsat_scenario::cover_name(b - n)
    }
}

/// Mass and central inertia (in the body's own frame) of every body of `model`.
fn bodies(scenario: &Scenario, model: ModelKind) -> Vec<(f64, Matrix3<f64>)> {
    let mut out = vec![(scenario.satellite.mass_kg, scenario.satellite.inertia_kg_m2)];
    for k in 0..scenario.ips.count {
        let mp = match model {
            ModelKind::Unfold => scenario.unfold_pack_mass_properties(k),
            ModelKind::Expand => scenario.expand_ips_mass_properties_of(k),
        };
        out.push((mp.mass_kg, mp.inertia_kg_m2));
    }
    out
}

/// Audits the conservation laws of `traj` (a run of `case` in `scenario`).
///
/// * P = Σ m_i v_i;
/// * H = Σ (R_i J_i ω_i + m_i (r_i − c) × (v_i − v_c)) about the system CoM c (v_c = P/M);
/// * E = Σ (½ m_i |v_i|² + ½ ω_iᵀ J_i ω_i) + V, with V recomputed from the body states
///   and the fixture's laws, every IPS counted (locked ones too): model U
///   V = Σ ½ I_h K α_k², α_k the rotation about x of δq_k = q0* ⊗ qk; model E
///   V = Σ ½ [Δ_k; θ_k]ᵀ K [Δ_k; θ_k] + ½ k_stop δ_k² (δ_k > 0), with
///   Δ_k = R_kᵀ(r_k − r0) − δR_kᵀ ξ_k, θ_k the shortest-arc rotation vector of δq_k and
///   δ_k the tie stretch.
///
/// Mass properties: satellite `satellite.inertia_kg_m2`, U packs
/// `unfold_pack_mass_properties(k)` in Bk, E spheres `expand_ips_mass_properties_of(k)`,
/// each IPS as the case has it (its `[[case.ips]]` mass, spring and damper factors).
/// Rotation matrices use the normalized quaternions; ||q| − 1| is reported on the
/// quaternions as written.
pub fn audit(scenario: &Scenario, case: &Case, traj: &Trajectory) -> Result<Audit, CompareError> {
    audit_with(scenario, case, traj, None)
}

/// [`audit`] with the covers of a flight counted among the bodies (`covers[i]` beside row
/// i, in the fixture's cover order, their inertia [`Scenario::cover_mass_properties`]): P,
/// H and the kinetic energy are of every body, on board or gone (docs/physics.md §11).
pub(crate) fn audit_with(
    scenario: &Scenario,
    case: &Case,
    traj: &Trajectory,
    covers: Option<&[Vec<BodyState>]>,
) -> Result<Audit, CompareError> {
    validate(traj, "trajectory")?;
    let scenario = &scenario.for_case(case);
    let expected = scenario.ips.count + 1;
    let found = traj.samples[0].bodies.len();
    if found != expected {
        return Err(CompareError::BodyCount {
            what: "trajectory".into(),
            expected,
            found,
            detail: format!(
                "the satellite and the scenario's {} IPS",
                scenario.ips.count
            ),
        });
    }
    let mut props = bodies(scenario, case.model);
    let n_covers = covers.map_or(0, |c| c.first().map_or(0, Vec::len));
    if let Some(c) = covers
        && (c.len() != traj.samples.len() || n_covers != scenario.covers.len())
    {
        return Err(CompareError::BodyCount {
            what: "covers".into(),
            expected: scenario.covers.len(),
            found: n_covers,
            detail: format!(
                "one state per cover of the fixture beside each of the {} rows ({} given)",
                traj.samples.len(),
                c.len()
            ),
        });
    }
    for c in 0..n_covers {
        let (mp, _) = scenario.cover_mass_properties(c);
        props.push((mp.mass_kg, mp.inertia_kg_m2));
    }
    let n_bodies = props.len();
    let total_mass: f64 = props.iter().map(|(m, _)| m).sum();
    let n = traj.samples.len();
    let mut series = AuditSeries {
        t_s: Vec::with_capacity(n),
        momentum_n_s: Vec::with_capacity(n),
        angular_momentum_n_m_s: Vec::with_capacity(n),
        kinetic_j: Vec::with_capacity(n),
        potential_j: Vec::with_capacity(n),
        reported_spring_j: Vec::with_capacity(n),
    };
    let mut vmax = vec![0.0_f64; n_bodies];
    let (mut max_q, mut q_body, mut t_q) = (0.0_f64, 0usize, traj.samples[0].t_s);
    let springs: Vec<f64> = (0..scenario.ips.count)
        .map(|k| scenario.unfold_hinge_spring_of(k).0)
        .collect();
    let k6: Vec<_> = (0..scenario.ips.count)
        .map(|k| scenario.expand.stiffness * scenario.ips.spring_scale_of(k))
        .collect();
    let k_stop = scenario.expand.stop_stiffness_n_per_m;
    for (row, s) in traj.samples.iter().enumerate() {
        let all: Vec<BodyState> = s
            .bodies
            .iter()
            .chain(covers.map_or(&[][..], |c| &c[row][..]))
            .copied()
            .collect();
        let mut rot = Vec::with_capacity(n_bodies);
        for (b, body) in all.iter().enumerate() {
            let q = unit(&body.q).ok_or_else(|| CompareError::DegenerateQuaternion {
                what: "trajectory".into(),
                body: name(b, expected),
                t_s: s.t_s,
            })?;
            let qe = (body.q.norm() - 1.0).abs();
            if qe > max_q {
                (max_q, q_body, t_q) = (qe, b, s.t_s);
            }
            vmax[b] = vmax[b].max(body.v_m_s.norm());
            rot.push(q);
        }
        let p: Vector3<f64> = all.iter().zip(&props).map(|(b, (m, _))| b.v_m_s * *m).sum();
        let c: Vector3<f64> = all
            .iter()
            .zip(&props)
            .map(|(b, (m, _))| b.r_m * *m)
            .sum::<Vector3<f64>>()
            / total_mass;
        let vc = p / total_mass;
        let mut h = Vector3::zeros();
        let mut ke = 0.0;
        for ((b, (m, j)), q) in all.iter().zip(&props).zip(&rot) {
            let jw = j * b.w_rad_s;
            h += q * jw + (b.r_m - c).cross(&(b.v_m_s - vc)) * *m;
            ke += 0.5 * m * b.v_m_s.norm_squared() + 0.5 * b.w_rad_s.dot(&jw);
        }
        let mut pe = 0.0;
        for k in 0..scenario.ips.count {
            let dq = relative(&rot[0], &rot[k + 1]);
            match case.model {
                ModelKind::Unfold => {
                    let alpha = hinge_angle_rad(&dq);
                    pe += 0.5 * springs[k] * alpha * alpha;
                }
                ModelKind::Expand => {
                    let (sat, ips) = (&s.bodies[0], &s.bodies[k + 1]);
                    let xi = scenario.expand_anchor_m(k);
                    let delta = rot[k + 1].inverse() * (ips.r_m - sat.r_m - rot[0] * xi);
                    let theta = rotation_vector(&dq);
                    let x = Vector6::new(delta.x, delta.y, delta.z, theta.x, theta.y, theta.z);
                    pe += 0.5 * x.dot(&(k6[k] * x));
                    if let Some((d, _)) = tie_stretch(scenario, k, sat, ips)
                        && d > 0.0
                    {
                        pe += 0.5 * k_stop * d * d;
                    }
                }
            }
        }
        series.t_s.push(s.t_s);
        series.momentum_n_s.push(p);
        series.angular_momentum_n_m_s.push(h);
        series.kinetic_j.push(ke);
        series.potential_j.push(pe);
        series.reported_spring_j.push(s.e_spring_j);
    }
    let t = &series.t_s;
    let argmax = |f: &dyn Fn(usize) -> f64| -> (f64, f64) {
        (0..n)
            .map(|i| (f(i), t[i]))
            .fold((0.0, t[0]), |a, b| if b.0 > a.0 { b } else { a })
    };
    let (p0, h0) = (series.momentum_n_s[0], series.angular_momentum_n_m_s[0]);
    let (max_dp, t_dp) = argmax(&|i| (series.momentum_n_s[i] - p0).norm());
    let (max_dh, t_dh) = argmax(&|i| (series.angular_momentum_n_m_s[i] - h0).norm());
    let e = series.energy_j();
    let e0 = e[0];
    let (max_de, t_de) = argmax(&|i| (e[i] - e0).abs());
    let (max_mis, t_mis) = argmax(&|i| (series.reported_spring_j[i] - series.potential_j[i]).abs());
    let (mut i_min, mut best) = (0usize, (0.0_f64, 0usize, 0usize));
    for i in 0..n {
        if e[i] < e[i_min] {
            i_min = i;
        }
        let rise = e[i] - e[i_min];
        if rise > best.0 {
            best = (rise, i_min, i);
        }
    }
    let momentum_scale: f64 = props.iter().zip(&vmax).map(|((m, _), v)| m * v).sum();
    Ok(Audit {
        model: case.model.as_str(),
        case: case.name.clone(),
        samples: n,
        t_start_s: t[0],
        t_end_s: t[n - 1],
        p0_n_s: p0,
        momentum_scale_n_s: momentum_scale,
        max_dp_n_s: max_dp,
        t_max_dp_s: t_dp,
        h0_n_m_s: h0,
        max_dh_n_m_s: max_dh,
        t_max_dh_s: t_dh,
        e0_j: e0,
        max_rise_j: best.0,
        rise_from_s: t[best.1],
        rise_to_s: t[best.2],
        max_de_j: max_de,
        t_max_de_s: t_de,
        max_q_norm_error: max_q,
        q_norm_body: name(q_body, expected),
        t_q_norm_s: t_q,
        max_spring_mismatch_j: max_mis,
        t_spring_mismatch_s: t_mis,
        series,
    })
}
