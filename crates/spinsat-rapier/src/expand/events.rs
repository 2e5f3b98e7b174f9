//! Stop events: the switching function of each tie and the Illinois location of the step
//! length at which it changes sign.

use super::law::Connection;
use super::sim::ExpandSim;

/// Which way a tie may switch during a step, with the function whose zero is the event
/// (negative before, positive after).
#[derive(Clone, Copy, Debug)]
pub(super) enum Switch {
    /// Slack, δ ≤ 0: tightening when δ crosses 0.
    StretchUp,
    /// Slack, δ > 0 but k δ + c δ̇ ≤ 0: tightening when the would-be tension crosses 0.
    TensionUp,
    /// Taut: slackening when the tension falls to 0.
    TensionDown,
}

impl Switch {
    pub(super) fn of(c: &Connection, taut: bool) -> Switch {
        if taut {
            Switch::TensionDown
        } else if c.delta_m <= 0.0 {
            Switch::StretchUp
        } else {
            Switch::TensionUp
        }
    }

    /// The event function (≤ 0 before, > 0 once the tie has switched).
    pub(super) fn value(self, c: &Connection) -> f64 {
        match self {
            Switch::StretchUp => {
                if c.delta_m > 0.0 && c.tension_if_taut_n <= 0.0 {
                    // Over-stretched but moving inwards: not taut (yet).
                    -f64::MIN_POSITIVE
                } else {
                    c.delta_m
                }
            }
            Switch::TensionUp => {
                if c.delta_m <= 0.0 {
                    c.delta_m.min(-f64::MIN_POSITIVE)
                } else {
                    c.tension_if_taut_n
                }
            }
            Switch::TensionDown => -c.tension_if_taut_n.min(c.delta_m * 1e30),
        }
    }
}

/// Smallest step length in (0, h_max] at which `f` turns positive (f(0) ≤ 0 < f(h_max)),
/// by the Illinois variant of regula falsi; returns the positive side of the final bracket.
pub(super) fn illinois(
    sim: &mut ExpandSim,
    mut f: impl FnMut(&mut ExpandSim, f64) -> f64,
    f_start: f64,
    h_max: f64,
    tol_s: f64,
) -> f64 {
    let (mut a, mut fa) = (0.0, f_start);
    let (mut b, mut fb) = (h_max, f(sim, h_max));
    if fb <= 0.0 {
        return h_max;
    }
    let mut side = 0;
    for _ in 0..100 {
        if b - a <= tol_s {
            break;
        }
        let mut c = if fb - fa > 0.0 {
            b - fb * (b - a) / (fb - fa)
        } else {
            0.5 * (a + b)
        };
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let fc = f(sim, c);
        if fc > 0.0 {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
    }
    b
}
