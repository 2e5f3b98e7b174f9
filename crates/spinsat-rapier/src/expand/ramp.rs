//! The ramp of step lengths from the pulse step back to the base step after a stop pulse.

use crate::schedule::Clock;

/// The steps back from the pulse step to the base step after a stop pulse, ending on the
/// base grid: N steps of lengths h·(1 − λ(1 − ψ(i/N))), ψ(u) = ε^((1−u)²) with ε = 1/r_p —
/// growing geometrically from about the pulse step, then levelling off so that the last
/// steps join the base step without a kink; λ ≈ 1 makes them end on the grid.
///
/// Why: symplectic Euler's velocity runs half a step behind its position, so on a taut
/// tie that whirls with the satellite the stretch rate it sees is off by V·Ω·h/2 (V, Ω the
/// IPS's speed and whirl rate) and the stretch by −(c_stop/k_stop) times that — both first
/// order, and removed by the extrapolation as long as they follow the step smoothly.
/// Jumping from the pulse step back to the base step (or ending a ramp with a kink) makes
/// the taut tie ring with its stiff transient (ω_n·h ≈ 0.7 at the coarse step of the
/// default pair, far from the asymptotic regime); a ramp that is slow against the tie's
/// decay time and smooth at its end lets it follow. The ramp has the same profile in time
/// for both runs of a pair (step ∝ h), so the pair stays consistent.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Ramp {
    pub(super) end_s: f64,
    /// End of every step of the ramp, the last one `end_s`.
    pub(super) ends_s: std::sync::Arc<[f64]>,
}

impl Ramp {
    /// The ramp from `start_s` to the first base-grid point at least `length_s` later;
    /// `None` when there is nothing to ramp.
    pub(super) fn new(start_s: f64, clock: &Clock, fine: &Clock, length_s: f64) -> Option<Ramp> {
        let h = clock.dt_s;
        let eps = fine.dt_s / h;
        let end_s = ((start_s + length_s) / h).ceil() * h;
        let d = end_s - start_s;
        if eps > 0.5 || d < 3.0 * h {
            return None;
        }
        // A ramp of more steps than this is not worth its cost: the tie's decay time is
        // then 1e5 base steps or more, and the step at the base length is already slow
        // against it. (Without the bound, a fixture with an extreme stop made this
        // construction run for hours before the run's budget was ever checked.)
        const MAX_STEPS: f64 = 1e6;
        if d / h > MAX_STEPS {
            return None;
        }
        let psi = |u: f64| eps.powf((1.0 - u) * (1.0 - u));
        // Σ h_i = N h − λ h Σ(1 − ψ) = d; the smallest N with λ ≤ 1. n − deficit(n) grows
        // by ≈ ∫ψ > 0 a step, so the first N is found by doubling, then bisection: O(N log N)
        // evaluations of ψ, where counting up one by one was O(N²).
        let deficit = |n: usize| (0..n).map(|i| 1.0 - psi(i as f64 / n as f64)).sum::<f64>();
        let long_enough = |n: usize| (n as f64) * h - h * deficit(n) >= d;
        let mut lo = (d / h).ceil() as usize;
        let n = if long_enough(lo) {
            lo
        } else {
            let mut step = 1;
            let mut hi = lo + step;
            while !long_enough(hi) {
                lo = hi;
                step *= 2;
                hi = lo + step;
            }
            // long_enough(lo) is false, long_enough(hi) true.
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if long_enough(mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            hi
        };
        let lambda = (n as f64 * h - d) / (h * deficit(n));
        let mut t = start_s;
        let mut ends: Vec<f64> = (0..n)
            .map(|i| {
                t += h * (1.0 - lambda * (1.0 - psi(i as f64 / n as f64)));
                t
            })
            .collect();
        *ends.last_mut()? = end_s;
        Some(Ramp {
            end_s,
            ends_s: ends.into(),
        })
    }

    /// End of the ramp step that starts at `t_s`.
    pub(super) fn next_end(&self, t_s: f64, tol_s: f64) -> f64 {
        let i = self.ends_s.partition_point(|&e| e <= t_s + tol_s);
        self.ends_s.get(i).copied().unwrap_or(self.end_s)
    }
}

#[cfg(test)]
mod ramp_tests {
    use super::*;

    /// The construction costs O(N log N): a ramp of 1e5 base steps is built at once, and
    /// one beyond 1e6 is not built at all (it used to take hours, found by the fuzzing).
    #[test]
    fn long_ramps_are_built_at_once_or_not_at_all() {
        let (h, fine) = (Clock::new(1e-5), Clock::new(1e-8));
        let ramp = Ramp::new(0.0, &h, &fine, 1.0).unwrap();
        assert!(ramp.ends_s.len() > 100_000 && ramp.end_s >= 1.0);
        assert!(Ramp::new(0.0, &h, &fine, 1e3).is_none());
    }

    #[test]
    fn ramps_join_the_base_grid_smoothly_with_one_profile() {
        let (h, r_p) = (1e-4, 1000.0);
        let profile = |h: f64, start: f64| {
            let ramp = Ramp::new(start, &Clock::new(h), &Clock::new(h / r_p), 5.6e-3).unwrap();
            let mut t = vec![start];
            t.extend(ramp.ends_s.iter().copied());
            (ramp, t)
        };
        let (ramp, t) = profile(h, 0.1371234);
        let steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        // On the grid, at least the asked length later, from about the pulse step to h.
        assert_eq!(ramp.end_s, (ramp.end_s / h).round() * h);
        assert!(ramp.end_s >= 0.1371234 + 5.6e-3 && ramp.end_s < 0.1371234 + 5.6e-3 + h);
        assert!(
            steps[0] > 0.5 * h / r_p && steps[0] < 10.0 * h / r_p,
            "{}",
            steps[0]
        );
        assert!((steps[steps.len() - 1] / h - 1.0).abs() < 1e-3);
        // Growing — geometrically at first (r_p^(2/N) a step, N ≈ 100 here), where the steps
        // are tiny — and levelling off: no kink at the end.
        for w in steps.windows(2) {
            assert!(w[1] >= w[0] && w[1] < 1.2 * w[0], "{w:?}");
        }
        // The last growth ≈ 3·ln(r_p)/N², against 1.6 % of a geometric ramp stopping there.
        let k = steps.len();
        assert!(
            steps[k - 1] / steps[k - 2] - 1.0 < 3e-3,
            "{}",
            steps[k - 1] / steps[k - 2]
        );
        // The same profile in time for a step ten times smaller (step ∝ h at equal times).
        let (_, t10) = profile(h / 10.0, 0.1371234);
        for (i, &x) in t.iter().enumerate().skip(1).step_by(7) {
            let j = t10.partition_point(|&y| y < x).min(t10.len() - 1);
            let h10 = t10[j] - t10[j - 1];
            let ratio = steps[i - 1].max(steps[i.min(k - 1)]) / h10;
            assert!((5.0..20.0).contains(&ratio), "at {x}: {ratio}");
        }
    }
}
