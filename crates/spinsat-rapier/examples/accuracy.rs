//! The model-E reference against another trajectory of the same case (the coupled analytic
//! model, written by `spinsat run --model coupled`), measured from the CSV rows alone: stop
//! pulse onsets, impulses and peaks, F_d / M_d NRMSE outside the pulse windows, e_ω NRMSE.
//!
//! ```text
//! spinsat run --case expand-te0.01 --model coupled     --csv DIR/expand-te0.01.coupled.csv
//! spinsat run --case expand-te0.01 --model free-flight --csv DIR/expand-te0.01.free-flight.csv
//! cargo run --release -p spinsat-rapier --example accuracy -- DIR [CASE ...]
//! ```
//!
//! DIR holds `CASE.coupled.csv` and `CASE.free-flight.csv` for every CASE (default: every
//! model-E case of the paper fixture), and optionally `CASE.reference.csv`; without it the
//! reference is computed here at the default settings.
//!
//! Everything is recomputed from the body states with the fixture's stop law: the tension
//! of IPS k is T = k_stop δ + c_stop δ̇ while the tie is taut (δ > 0 and T > 0, the row at a
//! tightening holding the value just after it, δ = 0). A pulse runs from the tightening to
//! the slackening (T's zero, from a cubic through the last four taut rows), or to the last
//! event row (a tightening's window of dense rows) if the tie stays taut; its impulse is the
//! integral of piecewise cubics through the rows, its peak the largest value of those cubics.
//! Both trajectories have their pulse rows at the same offsets from their own onsets, so the
//! quadrature errors cancel in the comparison. NRMSE = RMS‖x − x_ref‖ / RMS‖x_ref‖,
//! time-weighted (trapezoid) over the rows at the same instants in both trajectories and
//! the dense rows after each pair of matched onsets at the same offset from their onset
//! (1e-5 s apart), the coupled model being x_ref; "outside the pulse windows" leaves out the rows from 20 µs
//! before a pulse of either trajectory to 20 µs after its end. e_ω = ω0 − ω0 of the free
//! flight (the same free flight for both).

use std::path::{Path, PathBuf};
use std::time::Instant;

use nalgebra::{UnitQuaternion, Vector3};
use spinsat_scenario::{Case, ModelKind, Sample, Scenario, Trajectory};

/// One stop pulse seen in the rows.
#[derive(Clone, Copy, Debug)]
struct RowPulse {
    ips: usize,
    onset_s: f64,
    end_s: f64,
    slackens: bool,
    impulse_n_s: f64,
    peak_n: f64,
}

/// (δ, T if taut) of IPS k at a row.
fn tie(scenario: &Scenario, k: usize, s: &Sample) -> (f64, f64) {
    let e = &scenario.expand;
    let sat = &s.bodies[0];
    let ips = &s.bodies[k + 1];
    let q0 = UnitQuaternion::from_quaternion(sat.q);
    let a = scenario.expand_tie_point_m(k);
    let a_n = sat.r_m + q0 * a;
    let u = ips.r_m - a_n;
    let len = u.norm();
    let u_hat = u / len;
    let v_a = sat.v_m_s + q0 * sat.w_rad_s.cross(&a);
    let delta = len - e.tie_length_m;
    let rate = u_hat.dot(&(ips.v_m_s - v_a));
    (
        delta,
        e.stop_stiffness_n_per_m * delta + e.stop_damping_n_s_per_m * rate,
    )
}

/// Lagrange polynomial through (t_i, y_i) evaluated at t.
fn lagrange(ts: &[f64], ys: &[f64], t: f64) -> f64 {
    let mut acc = 0.0;
    for i in 0..ts.len() {
        let mut w = 1.0;
        for j in 0..ts.len() {
            if i != j {
                w *= (t - ts[j]) / (ts[i] - ts[j]);
            }
        }
        acc += w * ys[i];
    }
    acc
}

/// ∫ over [a, b] of the cubic through the given points (Gauss–Legendre, 3 nodes: exact).
fn cubic_integral(ts: &[f64], ys: &[f64], a: f64, b: f64) -> f64 {
    let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
    let x = (0.6f64).sqrt();
    h * (5.0 * lagrange(ts, ys, m - h * x)
        + 8.0 * lagrange(ts, ys, m)
        + 5.0 * lagrange(ts, ys, m + h * x))
        / 9.0
}

/// The four rows of `idx` whose cubic serves the interval [idx[i], idx[i+1]].
fn stencil(n: usize, i: usize) -> std::ops::Range<usize> {
    let lo = i.saturating_sub(1).min(n.saturating_sub(4));
    lo..(lo + 4).min(n)
}

fn pulses(scenario: &Scenario, traj: &Trajectory) -> Vec<RowPulse> {
    let s = &traj.samples;
    let mut out = Vec::new();
    for k in 0..scenario.ips.count {
        let tt: Vec<(f64, f64)> = s.iter().map(|x| tie(scenario, k, x)).collect();
        // Taut: δ > 0 (an event row's δ = 0 within rounding) and T > 0.
        let taut = |i: usize| tt[i].0 > -1e-9 && tt[i].1 > 0.0;
        let mut i = 1;
        while i < s.len() {
            if !taut(i) || taut(i - 1) {
                i += 1;
                continue;
            }
            let start = i;
            let mut end = i;
            while end + 1 < s.len() && taut(end + 1) {
                end += 1;
            }
            // Onset: the event row (δ = 0), else δ's zero between the rows.
            let onset_s = if tt[start].0.abs() < 1e-9 {
                s[start].t_s
            } else {
                let (d0, d1) = (tt[start - 1].0, tt[start].0);
                s[start - 1].t_s + (s[start].t_s - s[start - 1].t_s) * d0 / (d0 - d1)
            };
            // Dense rows only: stop where the row spacing opens up (end of the event window).
            let step = s[start + 1].t_s - s[start].t_s;
            let mut last = start;
            while last < end && s[last + 1].t_s - s[last].t_s <= 1.5 * step {
                last += 1;
            }
            let slackens = last == end && end + 1 < s.len();
            let ts: Vec<f64> = (start..=last).map(|j| s[j].t_s).collect();
            let ys: Vec<f64> = (start..=last).map(|j| tt[j].1).collect();
            let n = ts.len();
            let mut impulse = 0.0;
            let mut peak = ys.iter().copied().fold(f64::MIN, f64::max);
            for j in 0..n.saturating_sub(1) {
                let r = stencil(n, j);
                impulse += cubic_integral(&ts[r.clone()], &ys[r.clone()], ts[j], ts[j + 1]);
                for m in 1..20 {
                    let t = ts[j] + (ts[j + 1] - ts[j]) * m as f64 / 20.0;
                    peak = peak.max(lagrange(&ts[r.clone()], &ys[r.clone()], t));
                }
            }
            let mut end_s = ts[n - 1];
            if slackens && n >= 4 {
                // The tail: from the last taut row to the zero of the cubic of the last four.
                let r = n - 4..n;
                let (mut a, mut b) = (ts[n - 1], s[last + 1].t_s);
                if lagrange(&ts[r.clone()], &ys[r.clone()], b) < 0.0 {
                    for _ in 0..100 {
                        let m = 0.5 * (a + b);
                        if lagrange(&ts[r.clone()], &ys[r.clone()], m) > 0.0 {
                            a = m
                        } else {
                            b = m
                        }
                    }
                    end_s = 0.5 * (a + b);
                    impulse += cubic_integral(&ts[r.clone()], &ys[r], ts[n - 1], end_s);
                }
            }
            out.push(RowPulse {
                ips: k + 1,
                onset_s,
                end_s,
                slackens,
                impulse_n_s: impulse,
                peak_n: peak,
            });
            i = end + 1;
        }
    }
    out
}

/// Rows of `a` and `b` to compare, as index pairs in time order: the rows at the same
/// instants, and the dense rows after each pair of matched onsets at the same offset from
/// their own onset (`onsets`: (onset in a, onset in b)).
fn paired_rows(
    a: &Trajectory,
    b: &Trajectory,
    onsets: &[(f64, f64)],
    step: f64,
) -> Vec<(usize, usize)> {
    let find = |t: &Trajectory, x: f64| {
        let i = t.samples.partition_point(|s| s.t_s < x - 1e-9);
        (i < t.samples.len() && (t.samples[i].t_s - x).abs() <= 1e-9).then_some(i)
    };
    let mut out = Vec::new();
    for (i, s) in a.samples.iter().enumerate() {
        if let Some(j) = find(b, s.t_s).filter(|&j| (b.samples[j].t_s - s.t_s).abs() <= 1e-12) {
            out.push((i, j));
        }
    }
    for &(ta, tb) in onsets {
        for k in 0..=100 {
            let off = k as f64 * step;
            if let (Some(i), Some(j)) = (find(a, ta + off), find(b, tb + off)) {
                out.push((i, j));
            }
        }
    }
    out.sort();
    out.dedup_by_key(|p| p.0);
    out
}

/// Time-weighted RMS of `f` over the rows `t` (trapezoid; only intervals whose two ends
/// are kept count).
fn rms(t: &[f64], keep: &[bool], f: &[f64]) -> f64 {
    let (mut acc, mut span) = (0.0, 0.0);
    for i in 0..t.len().saturating_sub(1) {
        if keep[i] && keep[i + 1] {
            let dt = t[i + 1] - t[i];
            acc += 0.5 * (f[i] + f[i + 1]) * dt;
            span += dt;
        }
    }
    if span > 0.0 { (acc / span).sqrt() } else { 0.0 }
}

fn nrmse(t: &[f64], keep: &[bool], x: &[Vector3<f64>], r: &[Vector3<f64>]) -> f64 {
    let d: Vec<f64> = x
        .iter()
        .zip(r)
        .map(|(a, b)| (a - b).norm_squared())
        .collect();
    let n: Vec<f64> = r.iter().map(|b| b.norm_squared()).collect();
    rms(t, keep, &d) / rms(t, keep, &n)
}

#[derive(Debug, Default)]
struct Accuracy {
    pulses: (usize, usize),
    onset_max_s: f64,
    impulse_max_rel: f64,
    peak_max_rel: f64,
    fd_nrmse_outside: f64,
    md_nrmse_outside: f64,
    fd_nrmse_all: f64,
    e_omega_nrmse: f64,
}

fn accuracy(
    scenario: &Scenario,
    reference: &Trajectory,
    coupled: &Trajectory,
    free_flight: &Trajectory,
) -> Accuracy {
    let pr = pulses(scenario, reference);
    let pc = pulses(scenario, coupled);
    if std::env::var_os("ACCURACY_PULSES").is_some() {
        for (p, q) in pr.iter().zip(&pc) {
            eprintln!(
                "ips{} onset {:.9} / {:.9} ({:+.3e} s), end {:.9} / {:.9}, impulse {:.6} / {:.6} ({:+.2e}), peak {:.3} / {:.3} ({:+.2e})",
                p.ips,
                p.onset_s,
                q.onset_s,
                p.onset_s - q.onset_s,
                p.end_s,
                q.end_s,
                p.impulse_n_s,
                q.impulse_n_s,
                p.impulse_n_s / q.impulse_n_s - 1.0,
                p.peak_n,
                q.peak_n,
                p.peak_n / q.peak_n - 1.0
            );
        }
    }
    let mut a = Accuracy {
        pulses: (pr.len(), pc.len()),
        ..Default::default()
    };
    for k in 1..=scenario.ips.count {
        let r = pr.iter().filter(|p| p.ips == k);
        let c = pc.iter().filter(|p| p.ips == k);
        for (p, q) in r.zip(c) {
            a.onset_max_s = a.onset_max_s.max((p.onset_s - q.onset_s).abs());
            a.impulse_max_rel = a
                .impulse_max_rel
                .max(((p.impulse_n_s - q.impulse_n_s) / q.impulse_n_s).abs());
            a.peak_max_rel = a.peak_max_rel.max(((p.peak_n - q.peak_n) / q.peak_n).abs());
        }
    }
    let mut onsets = Vec::new();
    for k in 1..=scenario.ips.count {
        let r = pr.iter().filter(|p| p.ips == k);
        let c = pc.iter().filter(|p| p.ips == k);
        onsets.extend(r.zip(c).map(|(p, q)| (p.onset_s, q.onset_s)));
    }
    let rows = paired_rows(reference, coupled, &onsets, 1e-5);
    let t: Vec<f64> = rows
        .iter()
        .map(|&(i, _)| reference.samples[i].t_s)
        .collect();
    let windows: Vec<(f64, f64)> = pr
        .iter()
        .chain(&pc)
        .map(|p| {
            // A tie that stays taut: its transient lasts ten decay times (≈ 1.4 ms).
            let end = if p.slackens {
                p.end_s
            } else {
                p.end_s.max(p.onset_s + 1.5e-3)
            };
            (p.onset_s - 2e-5, end + 2e-5)
        })
        .collect();
    let outside: Vec<bool> = t
        .iter()
        .map(|&x| !windows.iter().any(|&(a, b)| x >= a && x <= b))
        .collect();
    let all = vec![true; t.len()];
    let col = |traj: &Trajectory, f: &dyn Fn(&Sample) -> Vector3<f64>, pick: usize| {
        rows.iter()
            .map(|&(i, j)| f(&traj.samples[if pick == 0 { i } else { j }]))
            .collect::<Vec<_>>()
    };
    let fd = |s: &Sample| s.fd_n;
    let md = |s: &Sample| s.md_n_m;
    let (fr, fc) = (col(reference, &fd, 0), col(coupled, &fd, 1));
    let (mr, mc) = (col(reference, &md, 0), col(coupled, &md, 1));
    a.fd_nrmse_outside = nrmse(&t, &outside, &fr, &fc);
    if std::env::var_os("ACCURACY_ROWS").is_some() {
        let mut worst: Vec<(f64, f64)> = (0..t.len())
            .filter(|&i| outside[i])
            .map(|i| ((fr[i] - fc[i]).norm(), t[i]))
            .collect();
        worst.sort_by(|a, b| b.0.total_cmp(&a.0));
        for (d, x) in worst.iter().take(12) {
            eprintln!("  outside row {x:.6}: |ΔF_d| {d:.3e} N");
        }
    }
    a.md_nrmse_outside = nrmse(&t, &outside, &mr, &mc);
    a.fd_nrmse_all = nrmse(&t, &all, &fr, &fc);
    // e_ω on the rows at the free flight's instants (its base-grid rows).
    let ff_at = |x: f64| -> Option<Vector3<f64>> {
        let i = free_flight.samples.partition_point(|s| s.t_s < x - 1e-12);
        free_flight
            .samples
            .get(i)
            .filter(|s| (s.t_s - x).abs() <= 1e-12)
            .map(|s| s.bodies[0].w_rad_s)
    };
    let (mut tw, mut er, mut ec) = (Vec::new(), Vec::new(), Vec::new());
    for &(i, j) in &rows {
        let x = reference.samples[i].t_s;
        if let Some(w) = ff_at(x).filter(|_| (coupled.samples[j].t_s - x).abs() <= 1e-12) {
            tw.push(x);
            er.push(reference.samples[i].bodies[0].w_rad_s - w);
            ec.push(coupled.samples[j].bodies[0].w_rad_s - w);
        }
    }
    let keep = vec![true; tw.len()];
    a.e_omega_nrmse = nrmse(&tw, &keep, &er, &ec);
    a
}

fn read(path: &Path) -> Result<Trajectory, Box<dyn std::error::Error>> {
    Trajectory::read_csv(path).map_err(|e| format!("{}: {e}", path.display()).into())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(dir) = args.first().map(PathBuf::from) else {
        eprintln!("usage: accuracy DIR [CASE ...]   (see the example's docs)");
        std::process::exit(2);
    };
    let scenario = Scenario::paper();
    let cases: Vec<&Case> = if args.len() > 1 {
        args[1..]
            .iter()
            .map(|c| scenario.case(c))
            .collect::<Result<_, _>>()?
    } else {
        scenario
            .cases
            .iter()
            .filter(|c| c.model == ModelKind::Expand)
            .collect()
    };
    println!(
        "| case | pulses (ref, coupled) | onset max (s) | impulse max (rel) | peak max (rel) | F_d NRMSE outside pulses | M_d NRMSE outside pulses | F_d NRMSE all rows | e_ω NRMSE |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|");
    for case in cases {
        let file = |what: &str| dir.join(format!("{}.{what}.csv", case.name));
        let coupled = read(&file("coupled"))?;
        let free_flight = read(&file("free-flight"))?;
        let reference = if file("reference").exists() {
            read(&file("reference"))?
        } else {
            let t0 = Instant::now();
            let r = spinsat_rapier::simulate(&scenario, case, &Default::default())?;
            eprintln!(
                "{}: reference in {:.2} s",
                case.name,
                t0.elapsed().as_secs_f64()
            );
            r
        };
        let a = accuracy(&scenario, &reference, &coupled, &free_flight);
        println!(
            "| {} | {}, {} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {:.3e} |",
            case.name,
            a.pulses.0,
            a.pulses.1,
            a.onset_max_s,
            a.impulse_max_rel,
            a.peak_max_rel,
            a.fd_nrmse_outside,
            a.md_nrmse_outside,
            a.fd_nrmse_all,
            a.e_omega_nrmse
        );
    }
    Ok(())
}
