//! The one error type of this crate.

use std::path::PathBuf;

/// Everything that can go wrong while writing or reading output files.
///
/// Every variant names the file or the array concerned, so that the CLI can
/// print it as it is.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An operating-system error on a file or folder.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A value about to be written is NaN or infinite.
    #[error("{path}: array `{array}` has a non-finite value {value} at index {index}; nothing was written")]
    NonFinite {
        /// The file that was about to be written.
        path: PathBuf,
        /// The array (or column) holding the value; `points` for coordinates.
        array: String,
        /// Index of the offending entry (point, cell or row).
        index: usize,
        /// The value itself (NaN or +-inf).
        value: f64,
    },
    /// An array does not have one entry per point (or cell, or row).
    #[error("{path}: array `{array}` has {found} entries, expected {expected}")]
    Length {
        /// The file that was about to be written.
        path: PathBuf,
        /// The array concerned.
        array: String,
        /// The number of entries expected.
        expected: usize,
        /// The number of entries given.
        found: usize,
    },
    /// A cell refers to a point that does not exist.
    #[error("{path}: cell {cell} refers to point {point}, but there are only {points} points")]
    BadCell {
        /// The file that was about to be written.
        path: PathBuf,
        /// Index of the cell.
        cell: usize,
        /// The out-of-range point index.
        point: usize,
        /// Number of points.
        points: usize,
    },
    /// A name (array, column, part) that cannot be written as it is.
    #[error("{path}: invalid name `{name}`: {reason}")]
    BadName {
        /// The file that was about to be written.
        path: PathBuf,
        /// The offending name.
        name: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// vtkio refused to write or read a VTK file.
    #[error("{path}: VTK: {message}")]
    Vtk {
        /// The file concerned.
        path: PathBuf,
        /// vtkio's message.
        message: String,
    },
    /// A text file (CSV, PVD) that cannot be parsed.
    #[error("{path}:{line}: {message}")]
    Parse {
        /// The file concerned.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A column asked for by name is not in a table.
    #[error("{path}: no column `{name}` (columns: {available})")]
    MissingColumn {
        /// The file the table was read from.
        path: PathBuf,
        /// The name asked for.
        name: String,
        /// The names present, comma separated.
        available: String,
    },
    /// The plotting backend failed.
    #[error("{path}: plot: {message}")]
    Plot {
        /// The PNG file concerned.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
    /// The run folder exists and is not empty, and `force` was not given.
    #[error(
        "output folder {path} exists and is not empty ({entries} entries); \
         choose another folder or force to clear its frames, histories, plots and .pvd files"
    )]
    NotEmpty {
        /// The run folder.
        path: PathBuf,
        /// Number of entries found in it.
        entries: usize,
    },
}

/// Result with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Wrap an `std::io::Error` with the path it concerns.
pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> Error {
    let path = path.into();
    move |source| Error::Io { path, source }
}
