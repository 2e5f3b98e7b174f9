//! A whole flight's history (docs/physics.md §11): the [`Trajectory`] of the satellite and
//! its IPS, and beside each row the states of the covers — rigid with B0 until they
//! separate, free bodies after. In the CSV the covers are the column group `cover<c>_*`
//! (13 columns each, as a body's), after the trajectory's own columns (docs/format.md): a
//! reader of trajectories ignores them.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use nalgebra::{Quaternion, Vector3};

use crate::error::TrajectoryError;
use crate::trajectory::{BodyState, Trajectory};

const FIELDS: [&str; 13] = [
    "rx", "ry", "rz", "vx", "vy", "vz", "qw", "qx", "qy", "qz", "wx", "wy", "wz",
];

/// CSV name of cover `c` (0-based): `cover1`, `cover2`, ….
pub fn cover_name(c: usize) -> String {
    format!("cover{}", c + 1)
}

/// A flight: the trajectory and, per row, the state of every cover.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FlightTrajectory {
    /// The satellite and the IPS (every column of docs/format.md).
    pub trajectory: Trajectory,
    /// Per row of `trajectory`, the covers' states (the same number in every row).
    pub covers: Vec<Vec<BodyState>>,
}

impl FlightTrajectory {
    /// Number of covers; 0 for an empty flight.
    pub fn n_covers(&self) -> usize {
        self.covers.first().map_or(0, Vec::len)
    }

    fn check(&self) -> Result<(), TrajectoryError> {
        let rows = self.trajectory.samples.len();
        if self.covers.len() != rows {
            return Err(TrajectoryError::Inconsistent {
                t_s: self.trajectory.samples.last().map_or(0.0, |s| s.t_s),
                message: format!(
                    "{} rows of cover states for {rows} rows of the trajectory",
                    self.covers.len()
                ),
            });
        }
        let n = self.n_covers();
        for (s, c) in self.trajectory.samples.iter().zip(&self.covers) {
            if c.len() != n {
                return Err(TrajectoryError::Inconsistent {
                    t_s: s.t_s,
                    message: format!("{} covers, the first row has {n}", c.len()),
                });
            }
        }
        Ok(())
    }

    /// Write the CSV (the trajectory's columns, then the covers') to any writer.
    pub fn write_csv_to(&self, mut out: impl Write) -> Result<(), TrajectoryError> {
        self.check()?;
        let io_err = |source| TrajectoryError::Io {
            path: PathBuf::from("<output>"),
            source,
        };
        let mut base = Vec::new();
        self.trajectory.write_csv_to(&mut base)?;
        let n = self.n_covers();
        let mut num = ryu::Buffer::new();
        for (i, line) in base.split(|&b| b == b'\n').enumerate() {
            if line.is_empty() {
                continue;
            }
            out.write_all(line).map_err(io_err)?;
            let mut tail = Vec::new();
            if i == 0 {
                for c in 0..n {
                    for f in FIELDS {
                        tail.extend_from_slice(format!(",{}_{f}", cover_name(c)).as_bytes());
                    }
                }
            } else {
                let row = &self.covers[i - 1];
                let t_s = self.trajectory.samples[i - 1].t_s;
                for b in row {
                    for x in values(b) {
                        if !x.is_finite() {
                            return Err(TrajectoryError::Inconsistent {
                                t_s,
                                message: format!("a cover's state is {x}"),
                            });
                        }
                        tail.push(b',');
                        tail.extend_from_slice(num.format_finite(x).as_bytes());
                    }
                }
            }
            tail.push(b'\n');
            out.write_all(&tail).map_err(io_err)?;
        }
        Ok(())
    }

    /// Write the CSV to `path` atomically (nothing half-written on failure).
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), TrajectoryError> {
        let path = path.as_ref();
        let mut bytes = Vec::new();
        self.write_csv_to(&mut bytes)?;
        crate::io::write_atomic(path, &bytes).map_err(|source| TrajectoryError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Read a flight CSV: the trajectory (every column required) and the `cover<c>_*`
    /// groups, covers 1..m without gaps.
    pub fn read_csv(path: impl AsRef<Path>) -> Result<FlightTrajectory, TrajectoryError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| TrajectoryError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        FlightTrajectory::read_csv_from(&bytes[..], path)
    }

    /// [`FlightTrajectory::read_csv`] from any reader; `path` names it in errors.
    pub fn read_csv_from(mut input: impl Read, path: &Path) -> Result<Self, TrajectoryError> {
        let p = || path.to_path_buf();
        let mut bytes = Vec::new();
        input
            .read_to_end(&mut bytes)
            .map_err(|source| TrajectoryError::Io { path: p(), source })?;
        let trajectory = Trajectory::read_csv_from(&bytes[..], path)?;
        let mut r = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(&bytes[..]);
        let header: Vec<String> = r
            .headers()
            .map_err(|source| TrajectoryError::Csv { path: p(), source })?
            .iter()
            .map(|h| h.trim_start_matches('\u{feff}').to_string())
            .collect();
        let has = |name: &str| header.iter().any(|h| h == name);
        let n = (0..)
            .take_while(|&c| has(&format!("{}_rx", cover_name(c))))
            .count();
        let mut index = Vec::with_capacity(13 * n);
        for c in 0..n {
            for f in FIELDS {
                let name = format!("{}_{f}", cover_name(c));
                index.push(header.iter().position(|h| *h == name).ok_or_else(|| {
                    TrajectoryError::MissingColumn {
                        path: p(),
                        column: name.clone(),
                    }
                })?);
            }
        }
        let mut covers = Vec::with_capacity(trajectory.samples.len());
        for record in r.records() {
            let record = record.map_err(|source| TrajectoryError::Csv { path: p(), source })?;
            let line = record.position().map_or(0, |pos| pos.line());
            let mut v = Vec::with_capacity(index.len());
            for &i in &index {
                let cell = record.get(i).unwrap_or("");
                match cell.parse::<f64>() {
                    Ok(x) if x.is_finite() => v.push(x),
                    _ => {
                        return Err(TrajectoryError::BadCell {
                            path: p(),
                            line,
                            column: header[i].clone(),
                            value: cell.into(),
                        });
                    }
                }
            }
            covers.push(v.chunks(13).map(state).collect());
        }
        Ok(FlightTrajectory { trajectory, covers })
    }
}

fn values(b: &BodyState) -> [f64; 13] {
    [
        b.r_m.x,
        b.r_m.y,
        b.r_m.z,
        b.v_m_s.x,
        b.v_m_s.y,
        b.v_m_s.z,
        b.q.w,
        b.q.i,
        b.q.j,
        b.q.k,
        b.w_rad_s.x,
        b.w_rad_s.y,
        b.w_rad_s.z,
    ]
}

fn state(v: &[f64]) -> BodyState {
    BodyState {
        r_m: Vector3::new(v[0], v[1], v[2]),
        v_m_s: Vector3::new(v[3], v[4], v[5]),
        q: Quaternion::new(v[6], v[7], v[8], v[9]),
        w_rad_s: Vector3::new(v[10], v[11], v[12]),
    }
}
