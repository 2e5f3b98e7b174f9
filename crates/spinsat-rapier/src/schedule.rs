//! Step scheduling: a uniform step grid n·dt, cut short to land exactly on every required
//! instant (output rows, releases, located stop events).

/// The uniform step grid.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Clock {
    pub dt_s: f64,
    /// Two instants closer than this are the same instant, s (besides the rounding of the
    /// instants themselves, see [`Clock::tol_at`]).
    pub tol_s: f64,
}

impl Clock {
    pub fn new(dt_s: f64) -> Clock {
        Clock {
            dt_s,
            tol_s: 1e-9 * dt_s,
        }
    }

    /// The tolerance at instant `t_s`: `tol_s`, but never below a few ulps of `t_s`.
    pub fn tol_at(&self, t_s: f64) -> f64 {
        self.tol_s.max(16.0 * f64::EPSILON * t_s.abs())
    }

    /// End of the next step from `t_s`: the next grid point beyond `t_s` (by more than the
    /// tolerance), or `hard_s` if it comes first (or within the tolerance of that grid point).
    pub fn next_end(&self, t_s: f64, hard_s: f64) -> f64 {
        let tol = self.tol_at(t_s);
        let mut n = (t_s / self.dt_s).floor();
        while n * self.dt_s <= t_s + tol {
            n += 1.0;
        }
        let grid = n * self.dt_s;
        if hard_s <= grid + tol && hard_s > t_s + tol {
            hard_s
        } else {
            grid
        }
    }
}

/// Merge `extra` instants into a sorted list, keeping the existing instants where two are
/// within `tol_s`.
pub(crate) fn insert_times(sorted: &mut Vec<f64>, extra: &[f64], tol_s: f64) {
    for &t in extra {
        let i = sorted.partition_point(|&s| s < t);
        let near_prev = i > 0 && t - sorted[i - 1] <= tol_s;
        let near_next = i < sorted.len() && sorted[i] - t <= tol_s;
        if !near_prev && !near_next {
            sorted.insert(i, t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_always_advance() {
        // Small steps at large times: the grid point just reached may round below t.
        let clock = Clock::new(1e-8);
        let mut t = 0.1;
        for _ in 0..10_000 {
            let next = clock.next_end(t, f64::INFINITY);
            assert!(next > t && next - t < 1.5e-8, "{t} -> {next}");
            t = next;
        }
    }

    #[test]
    fn hard_stops_are_hit_exactly() {
        let clock = Clock::new(1e-5);
        assert_eq!(clock.next_end(0.0, 3e-6), 3e-6);
        assert_eq!(clock.next_end(3e-6, 2e-5), 1e-5);
        // A hard stop within the tolerance of the grid point replaces it.
        assert_eq!(
            clock.next_end(0.0, 1e-5 * (1.0 + 1e-12)),
            1e-5 * (1.0 + 1e-12)
        );
        // A hard stop that is (within tolerance) now does not produce an empty step.
        assert_eq!(clock.next_end(1e-5, 1e-5), 2e-5);
    }

    #[test]
    fn near_equal_instants_merge() {
        let mut t = vec![0.0, 0.011, 0.012];
        insert_times(&mut t, &[0.011 + 1e-17, 0.0115], 1e-12);
        assert_eq!(t, vec![0.0, 0.011, 0.0115, 0.012]);
    }
}
