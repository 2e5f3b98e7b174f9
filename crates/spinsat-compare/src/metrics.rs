//! Metrics: RMS, the paper's Table-2 percentage, NRMSE, peaks, impulses, the disturbance
//! and deviation tables, and the integral form of the load consistency of docs/physics.md §3.

use nalgebra::Vector3;
use serde::Serialize;
use spinsat_scenario::{Case, Scenario, Trajectory};

use crate::deviation::{Deviations, deviations_unchecked};
use crate::error::CompareError;
use crate::events::{EVENT_SNAP_S, load_breaks_s};
use crate::kinematics::unit;
use crate::resample::{common_grid_named, sample_at_unchecked, validate};
use crate::series::{Peak, Series, difference, on_common_grid};

/// `num / den`, with 0/0 = 0 and x/0 = ∞ (so a vanishing scale never hides a defect).
pub(crate) fn ratio(num: f64, den: f64) -> f64 {
    if den > 0.0 {
        num / den
    } else if num == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

/// The paper's Table-2 figure: |RMS_model − RMS_ref| / RMS_ref · 100 (%). `None` when the
/// reference RMS is zero. It compares magnitudes only: a signal with the right RMS and
/// the wrong phase or shape scores 0 %.
pub fn table2_percent(rms_model: f64, rms_reference: f64) -> Option<f64> {
    (rms_reference > 0.0).then(|| (rms_model - rms_reference).abs() / rms_reference * 100.0)
}

/// NRMSE = RMS(model − reference) / RMS(reference) on the common grid (union of both
/// sample times inside the overlap). Sees phase and shape. Fails with
/// [`CompareError::ZeroReference`] when the reference is identically zero.
pub fn nrmse(model: &Series<f64>, reference: &Series<f64>) -> Result<f64, CompareError> {
    let (m, r) = on_common_grid(model, reference)?;
    let rr = r.rms()?;
    if rr == 0.0 {
        return Err(CompareError::ZeroReference {
            what: "NRMSE".into(),
        });
    }
    Ok(difference(&m, &r)?.rms()? / rr)
}

/// Vector NRMSE = RMS‖x_model − x_ref‖ / RMS‖x_ref‖ on the common grid.
pub fn vector_nrmse(
    model: &Series<Vector3<f64>>,
    reference: &Series<Vector3<f64>>,
) -> Result<f64, CompareError> {
    let (m, r) = on_common_grid(model, reference)?;
    let rr = r.rms()?;
    if rr == 0.0 {
        return Err(CompareError::ZeroReference {
            what: "vector NRMSE".into(),
        });
    }
    Ok(difference(&m, &r)?.rms()? / rr)
}

/// One component of a comparison (one row of a Table-2-style table).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ComponentRow {
    /// Component name (`Fx`, `My`, `e_roll`, …).
    pub component: String,
    /// Unit of the RMS values.
    pub unit: String,
    /// RMS of the model's component.
    pub rms_model: f64,
    /// RMS of the reference's component.
    pub rms_reference: f64,
    /// RMS of the difference (model − reference).
    pub rms_difference: f64,
    /// Table-2 figure |RMS_m − RMS_r| / RMS_r · 100 (%); `None` for a zero reference.
    pub percent_diff: Option<f64>,
    /// NRMSE = RMS(c_m − c_r) / RMS(c_r); `None` for a zero reference.
    pub nrmse: Option<f64>,
}

/// A vector quantity compared component by component and as a vector.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VectorComparison {
    /// Quantity name (`F_d`, `M_d`, `e_r`, …).
    pub quantity: String,
    /// Unit of the RMS values.
    pub unit: String,
    /// The three components.
    pub rows: Vec<ComponentRow>,
    /// RMS‖x_model‖.
    pub rms_norm_model: f64,
    /// RMS‖x_ref‖.
    pub rms_norm_reference: f64,
    /// RMS‖x_m − x_r‖ / RMS‖x_r‖; `None` for a zero reference.
    pub vector_nrmse: Option<f64>,
    /// Start of the common window, s.
    pub t_start_s: f64,
    /// End of the common window, s.
    pub t_end_s: f64,
    /// Samples of the common grid.
    pub nodes: usize,
}

/// A Table-2-style comparison of one or more vector quantities over one window.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table {
    /// Window start, s.
    pub t_start_s: f64,
    /// Window end, s.
    pub t_end_s: f64,
    /// Number of grid samples in the window.
    pub nodes: usize,
    /// The compared quantities.
    pub groups: Vec<VectorComparison>,
}

impl Table {
    /// The row of `component` (e.g. `"Fx"`).
    pub fn row(&self, component: &str) -> Option<&ComponentRow> {
        self.rows().find(|r| r.component == component)
    }

    /// The group of `quantity` (e.g. `"F_d"`).
    pub fn group(&self, quantity: &str) -> Option<&VectorComparison> {
        self.groups.iter().find(|g| g.quantity == quantity)
    }

    /// Every component row, group by group.
    pub fn rows(&self) -> impl Iterator<Item = &ComponentRow> {
        self.groups.iter().flat_map(|g| g.rows.iter())
    }
}

/// Compares two vector series on their common grid (the union of both sample times
/// inside the overlap): per component the RMS of each, the Table-2 percentage and NRMSE,
/// and the vector NRMSE.
pub fn compare_vectors(
    model: &Series<Vector3<f64>>,
    reference: &Series<Vector3<f64>>,
    quantity: &str,
    components: [&str; 3],
    unit: &str,
) -> Result<VectorComparison, CompareError> {
    let (m, r) = on_common_grid(model, reference)?;
    let d = difference(&m, &r)?;
    let mut rows = Vec::with_capacity(3);
    for (i, name) in components.iter().enumerate() {
        let rms_model = m.component(i).rms()?;
        let rms_reference = r.component(i).rms()?;
        let rms_difference = d.component(i).rms()?;
        rows.push(ComponentRow {
            component: (*name).into(),
            unit: unit.into(),
            rms_model,
            rms_reference,
            rms_difference,
            percent_diff: table2_percent(rms_model, rms_reference),
            nrmse: (rms_reference > 0.0).then(|| rms_difference / rms_reference),
        });
    }
    let (rms_norm_model, rms_norm_reference) = (m.rms()?, r.rms()?);
    let rms_norm_diff = d.rms()?;
    Ok(VectorComparison {
        quantity: quantity.into(),
        unit: unit.into(),
        rows,
        rms_norm_model,
        rms_norm_reference,
        vector_nrmse: (rms_norm_reference > 0.0).then(|| rms_norm_diff / rms_norm_reference),
        t_start_s: m.start_s(),
        t_end_s: m.end_s(),
        nodes: m.len(),
    })
}

/// The disturbance loads of one trajectory as jump-aware series (see [`crate::series`]):
/// F_d and M_d in B0 as written, and rotated into N (R0·F_d, R0·M_d) for the
/// momentum-balance check. All four share one grid: the trajectory's rows plus any break
/// that falls strictly between rows.
#[derive(Clone, Debug, PartialEq)]
pub struct Loads {
    /// F_d in B0, N.
    pub fd_b0_n: Series<Vector3<f64>>,
    /// M_d in B0 (about the satellite CoM), N·m.
    pub md_b0_n_m: Series<Vector3<f64>>,
    /// R0·F_d, in N, N.
    pub fd_inertial_n: Series<Vector3<f64>>,
    /// R0·M_d, in N, N·m.
    pub md_inertial_n_m: Series<Vector3<f64>>,
    /// The instants marked as jumps, s.
    pub breaks_s: Vec<f64>,
}

impl Loads {
    /// The loads of `traj` with jumps at `breaks_s` (empty: plain linear interpolation and
    /// trapezoid, as the rows are written). A break within [`EVENT_SNAP_S`] of a row marks
    /// that row.
    pub fn from_trajectory(traj: &Trajectory, breaks_s: &[f64]) -> Result<Loads, CompareError> {
        Self::from_trajectory_named(traj, breaks_s, "trajectory")
    }

    pub(crate) fn from_trajectory_named(
        traj: &Trajectory,
        breaks_s: &[f64],
        what: &str,
    ) -> Result<Loads, CompareError> {
        validate(traj, what)?;
        let t = traj.times_s();
        let mut fd = Vec::with_capacity(t.len());
        let mut md = Vec::with_capacity(t.len());
        let mut fdn = Vec::with_capacity(t.len());
        let mut mdn = Vec::with_capacity(t.len());
        for s in &traj.samples {
            let r0 = unit(&s.bodies[0].q).ok_or_else(|| CompareError::DegenerateQuaternion {
                what: what.into(),
                body: "sat".into(),
                t_s: s.t_s,
            })?;
            fd.push(s.fd_n);
            md.push(s.md_n_m);
            fdn.push(r0 * s.fd_n);
            mdn.push(r0 * s.md_n_m);
        }
        let mk = |v: Vec<Vector3<f64>>| -> Result<Series<Vector3<f64>>, CompareError> {
            Series::new(t.clone(), v)?.mark_breaks(breaks_s, EVENT_SNAP_S)
        };
        Ok(Loads {
            fd_b0_n: mk(fd)?,
            md_b0_n_m: mk(md)?,
            fd_inertial_n: mk(fdn)?,
            md_inertial_n_m: mk(mdn)?,
            breaks_s: breaks_s.to_vec(),
        })
    }

    /// The loads of `traj` with jumps at the instants where they really jump in `case`:
    /// every release and, for model E, every tightening of a stop tie (δ crossing 0
    /// upward, detected from the body states; see [`crate::events::load_breaks_s`]).
    pub fn from_case(
        scenario: &Scenario,
        case: &Case,
        traj: &Trajectory,
    ) -> Result<Loads, CompareError> {
        let breaks = load_breaks_s(scenario, case, traj)?;
        Self::from_trajectory(traj, &breaks)
    }

    /// The loads on [t0_s, t1_s].
    pub fn window(&self, t0_s: f64, t1_s: f64) -> Result<Loads, CompareError> {
        Ok(Loads {
            fd_b0_n: self.fd_b0_n.window(t0_s, t1_s)?,
            md_b0_n_m: self.md_b0_n_m.window(t0_s, t1_s)?,
            fd_inertial_n: self.fd_inertial_n.window(t0_s, t1_s)?,
            md_inertial_n_m: self.md_inertial_n_m.window(t0_s, t1_s)?,
            breaks_s: self
                .breaks_s
                .iter()
                .copied()
                .filter(|b| *b >= t0_s && *b <= t1_s)
                .collect(),
        })
    }
}

/// Table-2-style comparison of the disturbance F_d (Fx, Fy, Fz) and M_d (Mx, My, Mz) of
/// `model` against `reference`, rows as written (linear interpolation, plain trapezoid).
/// For model E (stop tightenings) and releases use [`disturbance_table_loads`] with
/// [`Loads::from_case`]: the rows hold the value just *after* each jump, so a plain
/// trapezoid smears every jump over the base step before it.
pub fn disturbance_table(
    model: &Trajectory,
    reference: &Trajectory,
) -> Result<Table, CompareError> {
    let m = Loads::from_trajectory_named(model, &[], "model")?;
    let r = Loads::from_trajectory_named(reference, &[], "reference")?;
    disturbance_table_loads(&m, &r)
}

/// Table-2-style comparison of the disturbance loads (jump-aware, see [`Loads`]).
pub fn disturbance_table_loads(model: &Loads, reference: &Loads) -> Result<Table, CompareError> {
    disturbance_table_of(
        [&model.fd_b0_n, &model.md_b0_n_m],
        [&reference.fd_b0_n, &reference.md_b0_n_m],
    )
}

/// Table-2-style comparison of (F_d, M_d) series of a model and a reference.
pub fn disturbance_table_of(
    model: [&Series<Vector3<f64>>; 2],
    reference: [&Series<Vector3<f64>>; 2],
) -> Result<Table, CompareError> {
    let f = compare_vectors(model[0], reference[0], "F_d", ["Fx", "Fy", "Fz"], "N")?;
    let m = compare_vectors(model[1], reference[1], "M_d", ["Mx", "My", "Mz"], "N·m")?;
    Ok(Table {
        t_start_s: f.t_start_s,
        t_end_s: f.t_end_s,
        nodes: f.nodes,
        groups: vec![f, m],
    })
}

fn three_way_grid(
    model: &Trajectory,
    reference: &Trajectory,
    free_flight: &Trajectory,
) -> Result<Vec<f64>, CompareError> {
    validate(model, "model")?;
    validate(reference, "reference")?;
    validate(free_flight, "free flight")?;
    common_grid_named(&[
        ("model", model),
        ("reference", reference),
        ("free flight", free_flight),
    ])
}

/// Table-2-style comparison of the deviations from free flight of `model` and of
/// `reference` (both against the same `free_flight`), on the union of the three grids:
/// e_r (m), e_v (m/s), e_a (deg; yaw, pitch, roll), e_ω (rev/s).
pub fn deviation_table(
    model: &Trajectory,
    reference: &Trajectory,
    free_flight: &Trajectory,
) -> Result<Table, CompareError> {
    let grid = three_way_grid(model, reference, free_flight)?;
    let dm = deviations_unchecked(model, free_flight, &grid, "model")?;
    let dr = deviations_unchecked(reference, free_flight, &grid, "reference")?;
    deviation_table_of(&dm, &dr)
}

/// Table-2-style comparison of two sets of deviations (see [`deviation_table`]), on the
/// union of their grids.
pub fn deviation_table_of(dm: &Deviations, dr: &Deviations) -> Result<Table, CompareError> {
    let er = compare_vectors(&dm.e_r_m, &dr.e_r_m, "e_r", ["e_rx", "e_ry", "e_rz"], "m")?;
    let ev = compare_vectors(
        &dm.e_v_m_s,
        &dr.e_v_m_s,
        "e_v",
        ["e_vx", "e_vy", "e_vz"],
        "m/s",
    )?;
    let ea = compare_vectors(
        &dm.e_a_deg,
        &dr.e_a_deg,
        "e_a",
        ["e_yaw", "e_pitch", "e_roll"],
        "deg",
    )?;
    let ew = compare_vectors(
        &dm.e_w_rev_s(),
        &dr.e_w_rev_s(),
        "e_w",
        ["e_wx", "e_wy", "e_wz"],
        "rev/s",
    )?;
    Ok(Table {
        t_start_s: er.t_start_s,
        t_end_s: er.t_end_s,
        nodes: er.nodes,
        groups: vec![er, ev, ea, ew],
    })
}

/// Vector NRMSE of e_ω: RMS‖e_ω,model − e_ω,ref‖ / RMS‖e_ω,ref‖, both deviations taken
/// against the same `free_flight`, on the union of the three grids.
pub fn e_omega_nrmse(
    model: &Trajectory,
    reference: &Trajectory,
    free_flight: &Trajectory,
) -> Result<f64, CompareError> {
    let grid = three_way_grid(model, reference, free_flight)?;
    let dm = deviations_unchecked(model, free_flight, &grid, "model")?;
    let dr = deviations_unchecked(reference, free_flight, &grid, "reference")?;
    vector_nrmse(&dm.e_w_rad_s, &dr.e_w_rad_s).map_err(|e| match e {
        CompareError::ZeroReference { .. } => CompareError::ZeroReference {
            what: "e_ω NRMSE (the reference's e_ω)".into(),
        },
        e => e,
    })
}

/// Peaks of a vector signal: per component the sample with the largest |x_c| (signed),
/// and the sample with the largest norm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct VectorPeaks {
    /// Per component (x, y, z).
    pub components: [Peak; 3],
    /// Of the norm.
    pub norm: Peak,
}

/// Peaks of a vector series.
pub fn peaks(series: &Series<Vector3<f64>>) -> VectorPeaks {
    VectorPeaks {
        components: [0, 1, 2].map(|i| series.component(i).peak_abs()),
        norm: series.peak_norm(),
    }
}

/// Peaks of the disturbance loads.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LoadPeaks {
    /// F_d (B0), N.
    pub force_n: VectorPeaks,
    /// M_d (B0), N·m.
    pub torque_n_m: VectorPeaks,
}

/// Peaks of F_d and M_d.
pub fn load_peaks(loads: &Loads) -> LoadPeaks {
    LoadPeaks {
        force_n: peaks(&loads.fd_b0_n),
        torque_n_m: peaks(&loads.md_b0_n_m),
    }
}

/// The time integral of one load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impulse {
    /// ∫x dt of the components in B0 (the paper's figure; B0 rotates, so this is not a
    /// momentum change).
    pub b0: Vector3<f64>,
    /// ‖∫x dt‖ (B0).
    pub b0_norm: f64,
    /// ∫R0·x dt, in N: for F_d the satellite's momentum change m0·Δv0, for M_d the change
    /// of its own angular momentum R0·J0·ω0.
    pub inertial: Vector3<f64>,
    /// ‖∫R0·x dt‖.
    pub inertial_norm: f64,
    /// ∫‖x‖ dt.
    pub of_norm: f64,
}

impl Impulse {
    fn of(b0: &Series<Vector3<f64>>, inertial: &Series<Vector3<f64>>) -> Impulse {
        let (ib, ii) = (b0.integral(), inertial.integral());
        Impulse {
            b0: ib,
            b0_norm: ib.norm(),
            inertial: ii,
            inertial_norm: ii.norm(),
            of_norm: b0.integral_norm(),
        }
    }
}

/// Impulse ∫F_d dt (N·s) and angular impulse ∫M_d dt (N·m·s) over a window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impulses {
    /// Window start, s.
    pub t_start_s: f64,
    /// Window end, s.
    pub t_end_s: f64,
    /// Of F_d, N·s.
    pub force_n_s: Impulse,
    /// Of M_d, N·m·s.
    pub torque_n_m_s: Impulse,
}

/// Impulse and angular impulse of `loads` over their whole span (jump-aware trapezoid).
pub fn impulses(loads: &Loads) -> Impulses {
    Impulses {
        t_start_s: loads.fd_b0_n.start_s(),
        t_end_s: loads.fd_b0_n.end_s(),
        force_n_s: Impulse::of(&loads.fd_b0_n, &loads.fd_inertial_n),
        torque_n_m_s: Impulse::of(&loads.md_b0_n_m, &loads.md_inertial_n_m),
    }
}

/// The integral form of the identities F_d = R0ᵀ m0 a0 and
/// M_d = J0 ω̇0 + ω0 × J0 ω0: ∫R0 F_d dt against m0 Δv0 and ∫R0 M_d dt against
/// Δ(R0 J0 ω0), each mismatch relative to ∫‖·‖ dt of the load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadConsistency {
    /// ∫R0 F_d dt, N·s.
    pub impulse_n_s: Vector3<f64>,
    /// m0 (v0(t_end) − v0(t_start)), N·s.
    pub momentum_change_n_s: Vector3<f64>,
    /// ‖∫R0 F_d dt − m0 Δv0‖ / ∫‖F_d‖ dt.
    pub force_mismatch_rel: f64,
    /// ∫R0 M_d dt, N·m·s.
    pub angular_impulse_n_m_s: Vector3<f64>,
    /// Δ(R0 J0 ω0), N·m·s.
    pub angular_momentum_change_n_m_s: Vector3<f64>,
    /// ‖∫R0 M_d dt − Δ(R0 J0 ω0)‖ / ∫‖M_d‖ dt.
    pub torque_mismatch_rel: f64,
}

/// Checks the reported loads against the satellite's own motion (see
/// [`LoadConsistency`]), over the span of `loads` (which must lie inside `traj`'s). Where
/// a load is round-off only (free flight F_d ~ 1e-14 N) its ratio compares noise with
/// noise and means nothing.
pub fn load_consistency(
    scenario: &Scenario,
    traj: &Trajectory,
    loads: &Loads,
) -> Result<LoadConsistency, CompareError> {
    validate(traj, "trajectory")?;
    let (t0, t1) = (loads.fd_b0_n.start_s(), loads.fd_b0_n.end_s());
    let s0 = sample_at_unchecked(traj, t0, "trajectory")?;
    let s1 = sample_at_unchecked(traj, t1, "trajectory")?;
    let m0 = scenario.satellite.mass_kg;
    let j0 = scenario.satellite.inertia_kg_m2;
    let h = |s: &spinsat_scenario::Sample| -> Result<Vector3<f64>, CompareError> {
        let r0 = unit(&s.bodies[0].q).ok_or_else(|| CompareError::DegenerateQuaternion {
            what: "trajectory".into(),
            body: "sat".into(),
            t_s: s.t_s,
        })?;
        Ok(r0 * (j0 * s.bodies[0].w_rad_s))
    };
    let imp = impulses(loads);
    let dp = (s1.bodies[0].v_m_s - s0.bodies[0].v_m_s) * m0;
    let dh = h(&s1)? - h(&s0)?;
    Ok(LoadConsistency {
        impulse_n_s: imp.force_n_s.inertial,
        momentum_change_n_s: dp,
        force_mismatch_rel: ratio((imp.force_n_s.inertial - dp).norm(), imp.force_n_s.of_norm),
        angular_impulse_n_m_s: imp.torque_n_m_s.inertial,
        angular_momentum_change_n_m_s: dh,
        torque_mismatch_rel: ratio(
            (imp.torque_n_m_s.inertial - dh).norm(),
            imp.torque_n_m_s.of_norm,
        ),
    })
}
