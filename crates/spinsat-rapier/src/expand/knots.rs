//! The states a run computed at its step ends (*knots*), and a row between two of them: the
//! cubic through the nearest knots of the same smooth segment.

use spinsat_scenario::BodyState;

use crate::run::RowFlags;

/// Knots of the interpolant of a row: a cubic (a quintic measured no better).
pub(super) const STENCIL: usize = 4;

/// The state at a step end.
pub(super) struct Knot {
    pub(super) t_s: f64,
    pub(super) bodies: Vec<BodyState>,
    /// The regime from here on (after an event or a release here).
    pub(super) flags: RowFlags,
    /// Segment of the step that ends here (`u64::MAX`: not known, the first knot of a replay).
    pub(super) seg_in: u64,
    /// Segment of the step that starts here.
    pub(super) seg_out: u64,
    /// The step that ends here was cut short to end on a located stop event.
    pub(super) cut: bool,
}

/// The knots a row at `t_s` is interpolated from, out of the knots of its segment `seg`
/// (in time order): the [`STENCIL`] nearest, as centred as the segment allows.
pub(super) fn stencil(mut members: Vec<&Knot>, t_s: f64, seg: u64, tiny_s: f64) -> Vec<&Knot> {
    // A step cut short to end on an event is a partial step: where a tie is taut (stiff,
    // with symplectic Euler's staggered velocity) its end is off the run's smooth
    // trajectory by the partial step's O(τ²a), a tension error of order (ω_n τ)²·T. Rows
    // before such an event come from the regular steps.
    if let Some(last) = members.last()
        && last.cut
        && last.seg_in == seg
        && last.t_s > t_s
        && members.len() > 2
    {
        members.pop();
    }
    let pos = members.partition_point(|k| k.t_s < t_s);
    let lo = pos
        .saturating_sub(STENCIL / 2)
        .min(members.len().saturating_sub(STENCIL));
    let mut nodes: Vec<&Knot> = Vec::with_capacity(STENCIL);
    for k in &members[lo..(lo + STENCIL).min(members.len())] {
        // A step shortened to next to nothing (a hard stop or an event within a hair of a
        // grid point) gives two knots at almost one instant: keep one.
        if let Some(prev) = nodes.last()
            && k.t_s - prev.t_s <= tiny_s
        {
            continue;
        }
        nodes.push(k);
    }
    nodes
}

/// Lagrange interpolation of every component of the body states at `t_s`; quaternions
/// renormalized.
pub(super) fn interpolate(nodes: &[&Knot], t_s: f64) -> Vec<BodyState> {
    let w: Vec<f64> = (0..nodes.len())
        .map(|i| {
            (0..nodes.len())
                .filter(|&j| j != i)
                .map(|j| (t_s - nodes[j].t_s) / (nodes[i].t_s - nodes[j].t_s))
                .product()
        })
        .collect();
    (0..nodes[0].bodies.len())
        .map(|b| {
            let mut s = BodyState {
                r_m: Default::default(),
                v_m_s: Default::default(),
                q: nalgebra::Quaternion::new(0.0, 0.0, 0.0, 0.0),
                w_rad_s: Default::default(),
            };
            for (node, wi) in nodes.iter().zip(&w) {
                let x = &node.bodies[b];
                s.r_m += x.r_m * *wi;
                s.v_m_s += x.v_m_s * *wi;
                s.q.coords += x.q.coords * *wi;
                s.w_rad_s += x.w_rad_s * *wi;
            }
            s.q = s.q / s.q.norm();
            s
        })
        .collect()
}

#[cfg(test)]
mod interpolation_tests {
    use super::*;
    use crate::expand::law::connection;
    use crate::expand::step::Stepper;
    use crate::model::ExpandModel;
    use spinsat_scenario::Scenario;

    /// Worst errors of the rows interpolated as the sampler does at a knot, from the other
    /// knots of its segment — a row two steps away from its nearest knots, against what the
    /// run computed there: (position, m; velocity, relative; tension of a taut tie,
    /// relative), in the slack flight, the pulses, the ramps and the taut whirl.
    fn leave_one_out(dt_s: f64, end_s: f64) -> (f64, f64, f64) {
        let scenario = Scenario::paper();
        let case = scenario.case("expand-te0.01").unwrap().clone();
        let m = ExpandModel::new(&scenario, &case);
        let mut st = Stepper::new(&m, dt_s, 1000, end_s);
        let (mut dr, mut dv, mut dt) = (0.0f64, 0.0f64, 0.0f64);
        loop {
            st.prepare();
            if st.at_end() {
                break;
            }
            st.advance().unwrap();
            let n = st.knots.len();
            if n < 5 {
                continue;
            }
            // The knot two steps back, once two more of its segment follow it.
            let mid = &st.knots[n - 3];
            let seg = mid.seg_in;
            if mid.seg_out != seg || st.knots[n - 1].seg_in != seg {
                continue;
            }
            let members: Vec<&Knot> = st
                .knots
                .iter()
                .enumerate()
                .filter(|&(i, k)| i != n - 3 && (k.seg_in == seg || k.seg_out == seg))
                .map(|(_, k)| k)
                .collect();
            let nodes = stencil(members, mid.t_s, seg, 1e-9 * dt_s);
            if nodes.len() < STENCIL {
                continue;
            }
            let got = interpolate(&nodes, mid.t_s);
            for (k, (a, b)) in got.iter().zip(&mid.bodies).enumerate() {
                dr = dr.max((a.r_m - b.r_m).norm());
                dv = dv.max((a.v_m_s - b.v_m_s).norm() / b.v_m_s.norm().max(1.0));
                if k > 0 && mid.flags.taut[k - 1] {
                    let t = |x: &[BodyState]| {
                        connection(&m, k - 1, &x[0], &x[k], true).tension_if_taut_n
                    };
                    let (ta, tb) = (t(&got), t(&mid.bodies));
                    dt = dt.max((ta - tb).abs() / tb.abs().max(1.0));
                }
            }
        }
        (dr, dv, dt)
    }

    #[test]
    fn interpolated_rows_are_what_the_run_computed() {
        // Bars: a leave-one-out row is two steps from its nearest knots, so its error is
        // about 7 times a row's between two knots (the cubic's error ∝ Π|t − t_i|). The fine
        // run of the default pair: positions to 1e-13 of their metre, velocities to 1e-9;
        // the tie's tension, k_stop = 1e8 N/m times the stretch, to 1e-7. The coarse run
        // (weight 1/9 in the extrapolation) to 1e-4 of the tension, where its stiff tie
        // (ω_n·h ≈ 0.7) is least smooth — the end of a ramp.
        for (dt_s, bars) in [(1e-5, [1e-11, 1e-8, 1e-7]), (1e-4, [1e-9, 1e-6, 1e-4])] {
            let (dr, dv, dt) = leave_one_out(dt_s, 0.15);
            println!("dt {dt_s:e}: position {dr:.2e} m, velocity {dv:.2e}, tension {dt:.2e}");
            assert!(
                dr < bars[0] && dv < bars[1] && dt < bars[2],
                "{dt_s:e}: {dr:e} {dv:e} {dt:e}"
            );
        }
    }
}
