//! A sweep axis, `PATH=FROM:TO:N`: N values from FROM to TO (both included, evenly
//! spaced) of the fixture field PATH.

/// A malformed axis, naming the text given.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("--param {text}: {message}")]
pub struct AxisError {
    /// The text as given.
    pub text: String,
    /// What is wrong.
    pub message: String,
}

/// One axis of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The field path (`case[unfold-te0.01].interval_s`).
    pub path: String,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of values, ≥ 2.
    pub n: usize,
}

/// Most values on one axis (a 2-D sweep of 1000 × 1000 points is already a million runs).
pub const MAX_POINTS_PER_AXIS: usize = 1000;

impl Axis {
    /// Parse `PATH=FROM:TO:N`.
    pub fn parse(text: &str) -> Result<Axis, AxisError> {
        let bad = |message: String| AxisError {
            text: text.into(),
            message,
        };
        let (path, range) = text.rsplit_once('=').ok_or_else(|| {
            bad("expected PATH=FROM:TO:N, e.g. case[unfold-te0.01].interval_s=0:0.5:51".into())
        })?;
        let path = path.trim();
        if path.is_empty() {
            return Err(bad("the field path is empty".into()));
        }
        let parts: Vec<&str> = range.split(':').map(str::trim).collect();
        let [from, to, n] = parts[..] else {
            return Err(bad(format!(
                "`{range}` is not FROM:TO:N (three numbers separated by `:`)"
            )));
        };
        let num = |what: &str, s: &str| -> Result<f64, AxisError> {
            let x: f64 = s
                .parse()
                .map_err(|_| bad(format!("{what} `{s}` is not a number")))?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(bad(format!("{what} {s} is not finite")))
            }
        };
        let (from, to) = (num("FROM", from)?, num("TO", to)?);
        let n: usize = n
            .parse()
            .map_err(|_| bad(format!("N `{n}` is not a whole number of points")))?;
        if n < 2 {
            return Err(bad(format!("N = {n}: a sweep needs at least 2 points")));
        }
        if n > MAX_POINTS_PER_AXIS {
            return Err(bad(format!(
                "N = {n}: at most {MAX_POINTS_PER_AXIS} points per axis"
            )));
        }
        if from == to {
            return Err(bad(format!(
                "FROM and TO are both {from}: the range is empty"
            )));
        }
        Ok(Axis {
            path: path.into(),
            from,
            to,
            n,
        })
    }

    /// The values: (FROM·(N−1−i) + TO·i)/(N−1), so that round values land on round
    /// numbers (0:0.2:51 gives exactly 0.08 at i = 20).
    pub fn values(&self) -> Vec<f64> {
        let m = (self.n - 1) as f64;
        (0..self.n)
            .map(|i| (self.from * (m - i as f64) + self.to * i as f64) / m)
            .collect()
    }

    /// The axis as given: `PATH=FROM:TO:N`.
    pub fn text(&self) -> String {
        format!("{}={}:{}:{}", self.path, self.from, self.to, self.n)
    }
}

/// Every point of the grid of `axes` (one or two), the first axis outermost.
pub fn points(axes: &[Axis]) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = vec![Vec::new()];
    for a in axes {
        let vals = a.values();
        out = out
            .into_iter()
            .flat_map(|p| {
                vals.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push(*v);
                    q
                })
            })
            .collect();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_parse_and_land_on_round_values() {
        let a = Axis::parse("case[unfold-te0.01].interval_s=0:0.5:51").unwrap();
        assert_eq!(a.path, "case[unfold-te0.01].interval_s");
        let v = a.values();
        assert_eq!(
            (v.len(), v[0], v[1], v[40], v[50]),
            (51, 0.0, 0.01, 0.4, 0.5)
        );
        let e = Axis::parse("case[expand-te0.01].interval_s=0:0.2:51")
            .unwrap()
            .values();
        assert_eq!((e[20], e[50]), (0.08, 0.2));
        let d = Axis::parse("unfold.damping_per_s=20:10:3")
            .unwrap()
            .values();
        assert_eq!(d, vec![20.0, 15.0, 10.0]);
    }

    #[test]
    fn bad_axes_name_the_text_and_the_fault() {
        for (text, needle) in [
            ("unfold.damping_per_s", "expected PATH=FROM:TO:N"),
            ("=0:1:3", "path is empty"),
            ("x=0:1", "not FROM:TO:N"),
            ("x=a:1:3", "FROM `a` is not a number"),
            ("x=0:inf:3", "TO inf is not finite"),
            ("x=0:1:1", "at least 2 points"),
            ("x=0:1:2.5", "not a whole number"),
            ("x=1:1:3", "range is empty"),
            ("x=0:1:100000", "at most 1000"),
        ] {
            let e = Axis::parse(text).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--param {text}:")), "{e}");
            assert!(e.contains(needle), "{text}: {e}");
        }
    }

    #[test]
    fn a_two_axis_grid_is_row_major() {
        let a = Axis::parse("a=0:1:2").unwrap();
        let b = Axis::parse("b=10:30:3").unwrap();
        assert_eq!(
            points(&[a, b]),
            vec![
                vec![0.0, 10.0],
                vec![0.0, 20.0],
                vec![0.0, 30.0],
                vec![1.0, 10.0],
                vec![1.0, 20.0],
                vec![1.0, 30.0]
            ]
        );
    }
}
