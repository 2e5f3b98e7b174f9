//! Step scheduling: a uniform step grid n·dt, cut short to land exactly on every required
//! instant (output rows, releases, located stop events).

/// The uniform step grid.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Clock {
    pub dt_s: f64,
    /// Two instants closer than this are the same instant, s.
    pub tol_s: f64,
}

impl Clock {
    pub fn new(dt_s: f64) -> Clock {
        Clock {
            dt_s,
            tol_s: 1e-9 * dt_s,
        }
    }

    /// End of the next step from `t_s`: the next grid point, or `hard_s` if it comes first
    /// (or within the tolerance of the grid point).
    pub fn next_end(&self, t_s: f64, hard_s: f64) -> f64 {
        let n = ((t_s + self.tol_s) / self.dt_s).floor() + 1.0;
        let grid = n * self.dt_s;
        if hard_s <= grid + self.tol_s {
            hard_s
        } else {
            grid
        }
    }

    pub fn same(&self, a_s: f64, b_s: f64) -> bool {
        (a_s - b_s).abs() <= self.tol_s
    }
}

/// Sort instants and merge those closer than `tol_s` (keeping the smallest of each cluster).
pub(crate) fn merge_times(mut times: Vec<f64>, tol_s: f64) -> Vec<f64> {
    times.sort_by(f64::total_cmp);
    let mut out: Vec<f64> = Vec::with_capacity(times.len());
    for t in times {
        match out.last() {
            Some(&last) if t - last <= tol_s => {}
            _ => out.push(t),
        }
    }
    out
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
