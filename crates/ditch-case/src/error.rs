//! The errors of the application layer: a case file that cannot be read or is
//! unsound ([`CaseError`], naming the field, the value and the line), a scene that
//! cannot be built from a sound case ([`BuildError`], naming the part), and a run
//! whose output failed ([`RunError`]).

use std::path::PathBuf;

/// A case-file error: what, and where in the file.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Read {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Not valid RON for a case: syntax, unknown or missing field.
    #[error("{path}:{line}:{col}: {msg}")]
    Parse {
        /// File.
        path: PathBuf,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        col: usize,
        /// Cause.
        msg: String,
    },
    /// Valid syntax, unsound value.
    #[error("{path}:{line}: field `{field}` = {value}: {msg}")]
    Value {
        /// File.
        path: PathBuf,
        /// Line of the field's first mention (0 when not found).
        line: usize,
        /// Field.
        field: String,
        /// The value as written.
        value: String,
        /// Why it is refused.
        msg: String,
    },
}

/// A sound case whose scene cannot be built: a mesh that does not read, a support
/// that holds no node, a shape the dimension has not.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// The FE library refused a part (bad section, inverted element, unreadable mesh).
    #[error("structure `{part}`: {source}")]
    Fe {
        /// Part name.
        part: String,
        /// The FE diagnosis.
        #[source]
        source: ditch_fe::FeError,
    },
    /// A part or body whose description does not fit its dimension or model.
    #[error("`{part}`: {why}")]
    Part {
        /// Part or body name.
        part: String,
        /// What is wrong.
        why: String,
    },
    /// A fill region the filler refused.
    #[error("fill {index}: {source}")]
    Fill {
        /// Index in the case's `fills`.
        index: usize,
        /// The filler's diagnosis.
        #[source]
        source: ditch_filler::FillError,
    },
    /// More mirror planes (tank walls and symmetry planes) than the ghosts support.
    #[error("{0} mirror planes (ghost tank walls and symmetry planes): at most 8")]
    MirrorPlanes(usize),
}

impl BuildError {
    /// A [`BuildError::Part`] for part `part`.
    pub(crate) fn part(part: &str, why: impl Into<String>) -> Self {
        Self::Part { part: part.into(), why: why.into() }
    }
}

/// A run that could not be started or whose output failed. A run the physics
/// stopped is not an error: its [`crate::RunOutcome::error`] says why, and what was
/// written so far stays.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scene could not be built.
    #[error(transparent)]
    Build(#[from] BuildError),
    /// A frame, history or plot could not be written.
    #[error(transparent)]
    Output(#[from] ditch_io::Error),
}
