//! [`Trajectory`]: the time samples every model produces, and its CSV interchange format
//! (docs/format.md). Any program that writes this CSV can be compared against the reference.
//!
//! Columns: `t`; for body `sat` and each `ips1..ipsN`: `<b>_rx <b>_ry <b>_rz <b>_vx <b>_vy
//! <b>_vz <b>_qw <b>_qx <b>_qy <b>_qz <b>_wx <b>_wy <b>_wz`; then (model U) `alpha1
//! alpha1_dot …`; then `fd_x fd_y fd_z md_x md_y md_z`; then `e_spring`. SI units,
//! radians, quaternions scalar first (body → N), positions and velocities in N, angular
//! velocities in each body's own frame, F_d and M_d in B0.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use nalgebra::{Quaternion, Vector3};
use rayon::prelude::*;

use crate::error::TrajectoryError;

/// State of one rigid body at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState {
    /// CoM position in N, m.
    pub r_m: Vector3<f64>,
    /// CoM velocity in N, m/s.
    pub v_m_s: Vector3<f64>,
    /// Attitude, body → N, Hamilton, scalar first. Stored as written (not renormalized), so
    /// the audit sees the model's own drift of |q|.
    pub q: Quaternion<f64>,
    /// Angular velocity in the body's own frame, rad/s.
    pub w_rad_s: Vector3<f64>,
}

/// Hinge angle and rate of one IPS (model U).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HingeState {
    /// α_k, rad (0 = deployed).
    pub alpha_rad: f64,
    /// α̇_k, rad/s.
    pub alpha_dot_rad_s: f64,
}

/// One time sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t_s: f64,
    /// Body states: the satellite first, then IPS 1..n.
    pub bodies: Vec<BodyState>,
    /// Hinge states of IPS 1..n (model U), empty otherwise.
    pub hinges: Vec<HingeState>,
    /// Disturbance force on the satellite F_d, in B0, N.
    pub fd_n: Vector3<f64>,
    /// Disturbance torque on the satellite about its CoM M_d, in B0, N·m.
    pub md_n_m: Vector3<f64>,
    /// Spring and stop potential energy, J.
    pub e_spring_j: f64,
}

/// A simulated history: samples with strictly increasing time, every sample with the same
/// number of bodies and hinges.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// The samples, time strictly increasing.
    pub samples: Vec<Sample>,
}

const BODY_FIELDS: [&str; 13] = [
    "rx", "ry", "rz", "vx", "vy", "vz", "qw", "qx", "qy", "qz", "wx", "wy", "wz",
];
const LOAD_FIELDS: [&str; 6] = ["fd_x", "fd_y", "fd_z", "md_x", "md_y", "md_z"];

/// The exact CSV header for `n_ips` IPS, with or without hinge columns.
pub fn csv_header(n_ips: usize, hinges: bool) -> Vec<String> {
    Columns {
        ips_states: n_ips,
        hinges: if hinges { n_ips } else { 0 },
        e_spring: true,
    }
    .names()
}

/// CSV name of body `b` (0 = `sat`, k = `ips<k>`).
pub fn body_name(b: usize) -> String {
    if b == 0 {
        "sat".into()
    } else {
        format!("ips{b}")
    }
}

impl Trajectory {
    /// Number of IPS (bodies minus the satellite); 0 for an empty trajectory.
    pub fn n_ips(&self) -> usize {
        self.samples.first().map_or(0, |s| s.bodies.len() - 1)
    }

    /// Whether the trajectory carries hinge columns (model U).
    pub fn has_hinges(&self) -> bool {
        self.samples.first().is_some_and(|s| !s.hinges.is_empty())
    }

    /// The time column, s.
    pub fn times_s(&self) -> Vec<f64> {
        self.samples.iter().map(|s| s.t_s).collect()
    }

    /// Write the CSV to any writer.
    pub fn write_csv_to(&self, mut out: impl Write) -> Result<(), TrajectoryError> {
        let io_err = |source| TrajectoryError::Io {
            path: PathBuf::from("<output>"),
            source,
        };
        let mut rows = RowFormatter::default();
        for part in rows.format(&self.samples)? {
            out.write_all(&part).map_err(io_err)?;
        }
        if let Some(header) = rows.header_if_nothing_written() {
            out.write_all(&header).map_err(io_err)?;
        }
        Ok(())
    }

    /// Write the CSV to `path` atomically (a temporary file in the same directory, renamed
    /// into place): an interrupted or failed write leaves any previous file intact.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), TrajectoryError> {
        let mut out = CsvStream::create(path)?;
        out.push(&self.samples)?;
        out.finish()
    }

    /// Read a CSV file.
    pub fn read_csv(path: impl AsRef<Path>) -> Result<Trajectory, TrajectoryError> {
        let path = path.as_ref();
        let file = std::fs::File::open(path).map_err(|source| TrajectoryError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Trajectory::read_csv_from(file, path)
    }

    /// Read a CSV from any reader; `path` names it in errors. Columns are found by name
    /// (extra columns are ignored); the number of IPS is the number of `ips<k>_rx` columns
    /// and the hinge columns are read when `alpha1` is present. Every column of the format
    /// is required, `e_spring` included: see [`Trajectory::read_csv_partial_from`] for files
    /// that hold only part of it.
    pub fn read_csv_from(input: impl Read, path: &Path) -> Result<Trajectory, TrajectoryError> {
        let (traj, columns) = Trajectory::read_csv_partial_from(input, path)?;
        if !columns.e_spring {
            return Err(TrajectoryError::MissingColumn {
                path: path.to_path_buf(),
                column: "e_spring".into(),
            });
        }
        Ok(traj)
    }

    /// Read a CSV file that may hold only part of the format (see [`Columns`]).
    pub fn read_csv_partial(
        path: impl AsRef<Path>,
    ) -> Result<(Trajectory, Columns), TrajectoryError> {
        let path = path.as_ref();
        let file = std::fs::File::open(path).map_err(|source| TrajectoryError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Trajectory::read_csv_partial_from(file, path)
    }

    /// Read a CSV that may hold only part of the format: `t`, the 13 state columns of `sat`
    /// and `fd_x … md_z` are required; the IPS states (`ips<k>_*`, 13 columns per IPS, IPS
    /// 1..n without gaps), the hinge columns (`alpha<k>`, `alpha<k>_dot`) and `e_spring`
    /// are optional, each group all or nothing. What the file held is returned beside the
    /// trajectory: a sample has the satellite plus `columns.ips_states` bodies, and
    /// `e_spring_j` is 0 when the column is absent.
    pub fn read_csv_partial_from(
        input: impl Read,
        path: &Path,
    ) -> Result<(Trajectory, Columns), TrajectoryError> {
        let p = || path.to_path_buf();
        let mut r = csv::ReaderBuilder::new()
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(input);
        let header: Vec<String> = r
            .headers()
            .map_err(|source| TrajectoryError::Csv { path: p(), source })?
            .iter()
            // A byte-order mark is not part of the first column's name.
            .map(|h| h.trim_start_matches('\u{feff}').to_string())
            .collect();
        let has = |name: &str| header.iter().any(|h| h == name);
        let n_ips = (1..).take_while(|k| has(&format!("ips{k}_rx"))).count();
        let n_hinges = (1..).take_while(|k| has(&format!("alpha{k}"))).count();
        let columns = Columns {
            ips_states: n_ips,
            hinges: n_hinges,
            e_spring: has("e_spring"),
        };
        let expected = columns.names();
        let mut index = Vec::with_capacity(expected.len());
        for col in &expected {
            match header.iter().position(|h| h == col) {
                Some(i) => index.push(i),
                None => {
                    return Err(TrajectoryError::MissingColumn {
                        path: p(),
                        column: col.clone(),
                    });
                }
            }
        }

        let mut samples = Vec::new();
        let mut previous = f64::NEG_INFINITY;
        let mut record = csv::StringRecord::new();
        let mut values = vec![0.0; expected.len()];
        loop {
            match r.read_record(&mut record) {
                Ok(false) => break,
                Ok(true) => {}
                Err(source) => return Err(TrajectoryError::Csv { path: p(), source }),
            }
            let line = record.position().map_or(0, |pos| pos.line());
            if record.len() != header.len() {
                return Err(TrajectoryError::Ragged {
                    path: p(),
                    line,
                    found: record.len(),
                    expected: header.len(),
                });
            }
            for (slot, (&i, name)) in values.iter_mut().zip(index.iter().zip(&expected)) {
                let cell = &record[i];
                *slot = match cell.parse::<f64>() {
                    Ok(x) if x.is_finite() => x,
                    _ => {
                        return Err(TrajectoryError::BadCell {
                            path: p(),
                            line,
                            column: name.clone(),
                            value: cell.to_string(),
                        });
                    }
                };
            }
            let t_s = values[0];
            if t_s <= previous {
                return Err(TrajectoryError::NonIncreasingTime {
                    path: p(),
                    line,
                    t_s,
                    previous_s: previous,
                });
            }
            previous = t_s;
            let mut it = values[1..].iter().copied();
            let next3 = |it: &mut dyn Iterator<Item = f64>| {
                Vector3::new(
                    it.next().unwrap_or_default(),
                    it.next().unwrap_or_default(),
                    it.next().unwrap_or_default(),
                )
            };
            let mut bodies = Vec::with_capacity(n_ips + 1);
            for _ in 0..=n_ips {
                let r_m = next3(&mut it);
                let v_m_s = next3(&mut it);
                let q = Quaternion::new(
                    it.next().unwrap_or_default(),
                    it.next().unwrap_or_default(),
                    it.next().unwrap_or_default(),
                    it.next().unwrap_or_default(),
                );
                let w_rad_s = next3(&mut it);
                bodies.push(BodyState {
                    r_m,
                    v_m_s,
                    q,
                    w_rad_s,
                });
            }
            let hinges_k = (0..n_hinges)
                .map(|_| HingeState {
                    alpha_rad: it.next().unwrap_or_default(),
                    alpha_dot_rad_s: it.next().unwrap_or_default(),
                })
                .collect();
            let fd_n = next3(&mut it);
            let md_n_m = next3(&mut it);
            let e_spring_j = if columns.e_spring {
                it.next().unwrap_or_default()
            } else {
                0.0
            };
            samples.push(Sample {
                t_s,
                bodies,
                hinges: hinges_k,
                fd_n,
                md_n_m,
                e_spring_j,
            });
        }
        if samples.is_empty() {
            return Err(TrajectoryError::NoRows { path: p() });
        }
        Ok((Trajectory { samples }, columns))
    }
}

/// Which of the trajectory format's column groups a file holds. `t`, the 13 state columns
/// of `sat` and `fd_x … md_z` are always there; the rest is optional for files written by
/// other programs (a minimal file is enough to judge e_ω, F_d and M_d).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Columns {
    /// Number of IPS whose 13 state columns are present (`ips1_rx` … `ipsN_wz`).
    pub ips_states: usize,
    /// Number of IPS whose hinge columns are present (`alpha<k>`, `alpha<k>_dot`).
    pub hinges: usize,
    /// Whether `e_spring` is present.
    pub e_spring: bool,
}

impl Columns {
    /// What an in-memory trajectory holds: every group its samples carry, `e_spring`
    /// included.
    pub fn of(traj: &Trajectory) -> Columns {
        Columns {
            ips_states: traj.n_ips(),
            hinges: traj.samples.first().map_or(0, |s| s.hinges.len()),
            e_spring: true,
        }
    }

    /// The column names, in the format's order.
    pub fn names(&self) -> Vec<String> {
        let mut h = vec!["t".to_string()];
        for b in 0..=self.ips_states {
            let name = body_name(b);
            h.extend(BODY_FIELDS.iter().map(|f| format!("{name}_{f}")));
        }
        for k in 1..=self.hinges {
            h.push(format!("alpha{k}"));
            h.push(format!("alpha{k}_dot"));
        }
        h.extend(LOAD_FIELDS.iter().map(|s| s.to_string()));
        if self.e_spring {
            h.push("e_spring".into());
        }
        h
    }
}

/// Checks rows as they come (one layout for all, strictly increasing time, finite values)
/// and formats them as CSV text; the header goes before the first row.
///
/// Written by hand rather than through `csv::Writer`: every field is a column name or a
/// number, neither of which ever needs quoting, and formatting is the larger part of
/// `spinsat run` for model U (callgrind: a `String` per field was half of it, the csv
/// writer's per-field state machine a quarter of the rest). Numbers are the shortest
/// decimal that parses back to the same f64 (ryu), so a trajectory reads back bit for bit;
/// the round-trip tests hold the format to the csv reader.
#[derive(Default)]
struct RowFormatter {
    /// (number of IPS, hinge columns, column names), from the first row.
    layout: Option<(usize, bool, Vec<String>)>,
    previous_t: Option<f64>,
}

impl RowFormatter {
    /// Check `rows` and format them, in parallel blocks (in order); the first call also
    /// yields the header. Nothing is returned if any row is bad.
    fn format(&mut self, rows: &[Sample]) -> Result<Vec<Vec<u8>>, TrajectoryError> {
        let Some(first) = rows.first() else {
            return Ok(Vec::new());
        };
        let mut parts = Vec::new();
        if self.layout.is_none() {
            let n = first.bodies.len().saturating_sub(1);
            let hinges = !first.hinges.is_empty();
            let header = csv_header(n, hinges);
            parts.push(format!("{}\n", header.join(",")).into_bytes());
            self.layout = Some((n, hinges, header));
        }
        let Some((n, hinges, header)) = &self.layout else {
            unreachable!("the layout was set above");
        };
        let (n, hinges) = (*n, *hinges);
        let mut previous = self.previous_t.unwrap_or(f64::NEG_INFINITY);
        for s in rows {
            let bad = |message: String| TrajectoryError::Inconsistent {
                t_s: s.t_s,
                message,
            };
            if s.bodies.len() != n + 1 || s.hinges.len() != if hinges { n } else { 0 } {
                return Err(bad(format!(
                    "{} bodies and {} hinges, the first sample has {} and {}",
                    s.bodies.len(),
                    s.hinges.len(),
                    n + 1,
                    if hinges { n } else { 0 }
                )));
            }
            if s.t_s.partial_cmp(&previous) != Some(std::cmp::Ordering::Greater) {
                return Err(bad(format!(
                    "time does not increase (previous {previous} s)"
                )));
            }
            previous = s.t_s;
        }
        let format_block = |block: &[Sample]| -> Result<Vec<u8>, TrajectoryError> {
            let mut buf = Vec::with_capacity(block.len() * header.len() * 22);
            let mut vals: Vec<f64> = Vec::with_capacity(header.len());
            let mut num = ryu::Buffer::new();
            for s in block {
                vals.clear();
                vals.push(s.t_s);
                for b in &s.bodies {
                    vals.extend(b.r_m.iter().chain(b.v_m_s.iter()));
                    vals.extend([b.q.w, b.q.i, b.q.j, b.q.k]);
                    vals.extend(b.w_rad_s.iter());
                }
                for h in &s.hinges {
                    vals.extend([h.alpha_rad, h.alpha_dot_rad_s]);
                }
                vals.extend(s.fd_n.iter().chain(s.md_n_m.iter()));
                vals.push(s.e_spring_j);
                if let Some(i) = vals.iter().position(|x| !x.is_finite()) {
                    return Err(TrajectoryError::Inconsistent {
                        t_s: s.t_s,
                        message: format!("column `{}` is {}", header[i], vals[i]),
                    });
                }
                for (i, &x) in vals.iter().enumerate() {
                    if i > 0 {
                        buf.push(b',');
                    }
                    buf.extend_from_slice(num.format_finite(x).as_bytes());
                }
                buf.push(b'\n');
            }
            Ok(buf)
        };
        // Collected in order, so the error reported is the first bad row's.
        let blocks: Vec<Result<Vec<u8>, TrajectoryError>> =
            rows.par_chunks(256).map(format_block).collect();
        for b in blocks {
            parts.push(b?);
        }
        self.previous_t = Some(previous);
        Ok(parts)
    }

    /// The header of a trajectory without rows (the layout of an empty trajectory), if
    /// no row was formatted.
    fn header_if_nothing_written(&self) -> Option<Vec<u8>> {
        self.layout
            .is_none()
            .then(|| format!("{}\n", csv_header(0, false).join(",")).into_bytes())
    }
}

/// A trajectory CSV written while its rows are produced: rows go into a temporary file
/// beside the target, which replaces the target only at [`CsvStream::finish`]. Dropped
/// unfinished (a failed run), it leaves no file behind and any previous file intact.
///
/// `spinsat run` feeds it from the integrator, so formatting and writing overlap the
/// simulation instead of following it.
pub struct CsvStream {
    path: PathBuf,
    file: tempfile::NamedTempFile,
    rows: RowFormatter,
}

impl CsvStream {
    /// Start a CSV for `path` (its directory is created if missing).
    pub fn create(path: impl AsRef<Path>) -> Result<CsvStream, TrajectoryError> {
        let path = path.as_ref().to_path_buf();
        let file = crate::io::temp_beside(&path).map_err(|source| TrajectoryError::Io {
            path: path.clone(),
            source,
        })?;
        Ok(CsvStream {
            path,
            file,
            rows: RowFormatter::default(),
        })
    }

    /// Append rows (checked: the same layout as the first row, time increasing across
    /// calls, finite values).
    pub fn push(&mut self, rows: &[Sample]) -> Result<(), TrajectoryError> {
        for part in self.rows.format(rows)? {
            self.file
                .write_all(&part)
                .map_err(|source| TrajectoryError::Io {
                    path: self.path.clone(),
                    source,
                })?;
        }
        Ok(())
    }

    /// Flush, sync and rename the file into place.
    pub fn finish(mut self) -> Result<(), TrajectoryError> {
        if let Some(header) = self.rows.header_if_nothing_written() {
            self.file
                .write_all(&header)
                .map_err(|source| TrajectoryError::Io {
                    path: self.path.clone(),
                    source,
                })?;
        }
        crate::io::persist(self.file, &self.path).map_err(|source| TrajectoryError::Io {
            path: self.path.clone(),
            source,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn sample(t: f64, n: usize, hinges: bool, seed: f64) -> Sample {
        let v = |a: f64| Vector3::new(seed * a, -seed / a, (seed * a).sin());
        Sample {
            t_s: t,
            bodies: (0..=n)
                .map(|b| BodyState {
                    r_m: v(1.0 + b as f64),
                    v_m_s: v(0.3),
                    q: Quaternion::new(0.1 * seed, 0.7, -1e-300, 3.0e-17),
                    w_rad_s: v(7.0),
                })
                .collect(),
            hinges: if hinges {
                (0..n)
                    .map(|k| HingeState {
                        alpha_rad: std::f64::consts::FRAC_PI_2 / (k + 1) as f64,
                        alpha_dot_rad_s: -seed,
                    })
                    .collect()
            } else {
                Vec::new()
            },
            fd_n: v(1e5),
            md_n_m: v(1e-9),
            e_spring_j: (seed / 100.0).exp(),
        }
    }

    #[test]
    fn header_is_spec_exact() {
        let h = csv_header(1, true);
        assert_eq!(h[0], "t");
        assert_eq!(&h[1..4], ["sat_rx", "sat_ry", "sat_rz"]);
        assert_eq!(&h[7..11], ["sat_qw", "sat_qx", "sat_qy", "sat_qz"]);
        assert_eq!(h[14], "ips1_rx");
        assert_eq!(&h[27..29], ["alpha1", "alpha1_dot"]);
        assert_eq!(
            &h[29..],
            ["fd_x", "fd_y", "fd_z", "md_x", "md_y", "md_z", "e_spring"]
        );
    }

    proptest! {
        /// Writing and reading back gives the very same bits, for any finite values.
        #[test]
        fn round_trip_is_bit_exact(seed in -1e3f64..1e3, n in 1usize..5, hinges: bool, dt in 1e-9f64..1.0) {
            let traj = Trajectory {
                samples: (0..4).map(|i| sample(i as f64 * dt + 0.1, n, hinges, seed + i as f64)).collect(),
            };
            let mut bytes = Vec::new();
            traj.write_csv_to(&mut bytes).unwrap();
            let back = Trajectory::read_csv_from(&bytes[..], Path::new("mem.csv")).unwrap();
            prop_assert_eq!(back.n_ips(), n);
            prop_assert_eq!(back.has_hinges(), hinges);
            for (a, b) in traj.samples.iter().zip(&back.samples) {
                prop_assert_eq!(a.t_s.to_bits(), b.t_s.to_bits());
                prop_assert_eq!(a, b);
            }
        }
    }

    #[test]
    fn writer_refuses_non_increasing_time() {
        let traj = Trajectory {
            samples: vec![sample(1.0, 1, false, 1.0), sample(1.0, 1, false, 2.0)],
        };
        let err = traj.write_csv_to(Vec::new()).unwrap_err();
        assert!(err.to_string().contains("does not increase"), "{err}");
    }
}
