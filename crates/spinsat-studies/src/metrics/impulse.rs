//! The impulses of a run while its rows stream past: the jump-aware trapezoid of
//! `spinsat_compare::Series::integral` on the four load series (F_d and M_d in the body and
//! the inertial frame), keeping three rows, with every load break marked as
//! `Series::mark_breaks` marks it.

use nalgebra::Vector3;
use spinsat_compare::EVENT_SNAP_S;

/// The loads of one row, as `Loads` holds them.
#[derive(Clone, Copy, Debug)]
pub(super) struct LoadRow {
    pub(super) t: f64,
    pub(super) fd: Vector3<f64>,
    pub(super) md: Vector3<f64>,
    pub(super) fdn: Vector3<f64>,
    pub(super) mdn: Vector3<f64>,
}

/// A gap between two rows: whether its end row is a jump, and the earliest break
/// strictly inside it (later breaks in the same gap change nothing: the samples
/// `mark_breaks` inserts all hold the later row's value).
#[derive(Clone, Copy, Debug, Default)]
struct Gap {
    jump_at_end: bool,
    insert: Option<f64>,
}

fn gap_integral<V>(a: V, b: V, ta: f64, tb: f64, gap: &Gap) -> V
where
    V: Copy + std::ops::Add<Output = V> + std::ops::Mul<f64, Output = V>,
{
    match gap.insert {
        Some(x) => a * (x - ta) + b * (tb - x),
        None if gap.jump_at_end => a * (tb - ta),
        None => (a + b) * (0.5 * (tb - ta)),
    }
}

/// The jump-aware trapezoid of `spinsat_compare::Series::integral` on the four load
/// series, one gap behind the rows: a break found at row j may still mark row j − 1, so
/// the gap ending at row j − 1 is integrated when row j + 1 arrives.
#[derive(Default)]
pub(super) struct Integrals {
    first_t: Option<f64>,
    /// Rows j − 2, j − 1, j.
    older: Option<LoadRow>,
    prev: Option<LoadRow>,
    last: Option<LoadRow>,
    /// Gaps (j − 2, j − 1) and (j − 1, j).
    gap_prev: Gap,
    gap_last: Gap,
    pub(super) fd: Vector3<f64>,
    pub(super) md: Vector3<f64>,
    pub(super) fdn: Vector3<f64>,
    pub(super) mdn: Vector3<f64>,
}

impl Integrals {
    fn integrate(&mut self, a: LoadRow, b: LoadRow, gap: Gap) {
        self.fd += gap_integral(a.fd, b.fd, a.t, b.t, &gap);
        self.md += gap_integral(a.md, b.md, a.t, b.t, &gap);
        self.fdn += gap_integral(a.fdn, b.fdn, a.t, b.t, &gap);
        self.mdn += gap_integral(a.mdn, b.mdn, a.t, b.t, &gap);
    }

    pub(super) fn push(&mut self, row: LoadRow) {
        if let (Some(a), Some(b)) = (self.older, self.prev) {
            self.integrate(a, b, self.gap_prev);
        }
        self.first_t.get_or_insert(row.t);
        self.older = self.prev;
        self.prev = self.last;
        self.last = Some(row);
        self.gap_prev = self.gap_last;
        self.gap_last = Gap::default();
    }

    /// A break at `b`, marked as `Series::mark_breaks` marks it: on the nearest row within
    /// `EVENT_SNAP_S`, else as a sample inserted between two rows; at or before the first
    /// row, ignored. `b` must lie after row j − 2 and at most a snap after row j.
    pub(super) fn mark(&mut self, b: f64) {
        let (Some(t0), Some(last)) = (self.first_t, self.last) else {
            return;
        };
        if b <= t0 + EVENT_SNAP_S {
            return;
        }
        let Some(prev) = self.prev else { return };
        if b <= prev.t {
            self.gap_prev.jump_at_end = true;
        } else if b <= last.t {
            let (d_left, d_right) = (b - prev.t, last.t - b);
            if d_right <= EVENT_SNAP_S && d_right <= d_left {
                self.gap_last.jump_at_end = true;
            } else if d_left <= EVENT_SNAP_S {
                self.gap_prev.jump_at_end = true;
            } else {
                self.gap_last.insert = Some(self.gap_last.insert.map_or(b, |x| x.min(b)));
            }
        } else {
            self.gap_last.jump_at_end = true;
        }
    }

    pub(super) fn finish(&mut self) {
        if let (Some(a), Some(b)) = (self.older, self.prev) {
            self.integrate(a, b, self.gap_prev);
        }
        if let (Some(a), Some(b)) = (self.prev, self.last) {
            self.integrate(a, b, self.gap_last);
        }
        self.older = None;
        self.prev = None;
    }
}
