//! Errors of fixture parsing/validation and of the trajectory CSV format.

use std::path::PathBuf;

/// A fixture that could not be read, parsed or validated. Every variant names the file
/// (its path, or `<embedded paper.toml>`), and where it can the field path
/// (`case[2].interval_s`) and the offending value.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read the fixture")]
    Io {
        /// The fixture's name.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file holds nothing but whitespace and comments.
    #[error(
        "{file}: the fixture is empty (expected [satellite], [ips], [unfold], [expand] and [[case]] tables)"
    )]
    Empty {
        /// The fixture's name.
        file: String,
    },
    /// The file is not valid TOML.
    #[error("{file}:{line}:{column}: TOML syntax error: {message}")]
    Syntax {
        /// The fixture's name.
        file: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// A field is missing, unknown, of the wrong type or has an invalid value.
    #[error("{file}: {path}: {message}")]
    Field {
        /// The fixture's name.
        file: String,
        /// Dotted field path, e.g. `case[2].interval_s`.
        path: String,
        /// What is wrong, with the offending value.
        message: String,
    },
    /// A case name that the fixture does not define.
    #[error("{file}: no case named `{name}`; the fixture defines: {known}")]
    UnknownCase {
        /// The fixture's name.
        file: String,
        /// The name asked for.
        name: String,
        /// The names the fixture has, comma separated.
        known: String,
    },
}

/// A trajectory CSV that could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum TrajectoryError {
    /// An I/O error reading or writing `path`.
    #[error("{path}: cannot read or write the file")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The CSV layer failed (malformed quoting, invalid UTF-8, …).
    #[error("{path}: not a readable CSV file")]
    Csv {
        /// The file.
        path: PathBuf,
        /// The CSV error.
        source: csv::Error,
    },
    /// The header lacks a column the format requires.
    #[error(
        "{path}: missing column `{column}` (a spinsat trajectory has t, the 13 state columns of sat and of every ips<k>, alpha<k> and alpha<k>_dot for model U, fd_x..md_z and e_spring; see docs/format.md)"
    )]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The first missing column.
        column: String,
    },
    /// A cell is not a finite number.
    #[error("{path}: line {line}, column `{column}`: `{value}` is not a finite number")]
    BadCell {
        /// The file.
        path: PathBuf,
        /// 1-based line in the file (the header is line 1).
        line: u64,
        /// Column name.
        column: String,
        /// The cell's text.
        value: String,
    },
    /// A row has a different number of fields than the header.
    #[error("{path}: line {line} has {found} fields, the header has {expected}")]
    Ragged {
        /// The file.
        path: PathBuf,
        /// 1-based line in the file.
        line: u64,
        /// Fields in the row.
        found: usize,
        /// Fields in the header.
        expected: usize,
    },
    /// The time column does not increase strictly.
    #[error(
        "{path}: line {line}, column `t`: time {t_s} s does not increase (previous row: {previous_s} s)"
    )]
    NonIncreasingTime {
        /// The file.
        path: PathBuf,
        /// 1-based line in the file.
        line: u64,
        /// The time on this line.
        t_s: f64,
        /// The time on the previous line.
        previous_s: f64,
    },
    /// The file has a header but no data rows.
    #[error("{path}: the trajectory has no rows")]
    NoRows {
        /// The file.
        path: PathBuf,
    },
    /// The trajectory handed to the writer is inconsistent.
    #[error("trajectory sample at t = {t_s} s: {message}")]
    Inconsistent {
        /// Time of the sample.
        t_s: f64,
        /// What does not fit.
        message: String,
    },
}
