//! Numbers in messages, as a person writes them.

/// A number as a person writes it: plain for ordinary magnitudes (1e-4 ≤ |x| < 1e6),
/// else with an exponent (`1e-12`, not `0.000000000001`).
pub fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// A time in seconds to nine significant digits, as [`num`] writes it: enough to place an
/// event to a nanosecond in a one-second run without the round-off tail
/// (`0.0921185643`, not `0.09211856428911996`).
pub fn secs(t: f64) -> String {
    if !t.is_finite() || t == 0.0 {
        return format!("{t}");
    }
    let rounded: f64 = format!("{t:.8e}").parse().unwrap_or(t);
    num(rounded)
}

/// Bytes as kB, MB, GB, … (powers of 1000, one decimal).
pub fn bytes(n: f64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut x = n;
    let mut u = 0;
    while x >= 1000.0 && u + 1 < units.len() {
        x /= 1000.0;
        u += 1;
    }
    format!("{x:.1} {}", units[u])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_written() {
        assert_eq!(num(1e-12), "1e-12");
        assert_eq!(num(0.25), "0.25");
        assert_eq!(num(2e12), "2e12");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(secs(0.09211856428911996), "0.0921185643");
        assert_eq!(secs(2.0), "2");
        assert_eq!(secs(1.3e-8), "1.3e-8");
        assert_eq!(bytes(1.2e15), "1.2 PB");
        assert_eq!(bytes(999.0), "999.0 B");
    }
}
