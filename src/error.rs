//! Error types of the library, one enum per subsystem.

use std::path::PathBuf;
use thiserror::Error;

/// A problem file that cannot be read, parsed or understood. Every variant names the file and,
/// where there is one, the entry (`[bodies].link3`, `[driver].segment`, ...).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ProblemError {
    /// The file cannot be read.
    #[error("{}: cannot read: {message}", path.display())]
    Io { path: PathBuf, message: String },
    /// TOML syntax or type error; the message carries line and column.
    #[error("{}: {message}", path.display())]
    Syntax { path: PathBuf, message: String },
    /// An entry whose value is wrong.
    #[error("{}: {entry}: {message}", path.display())]
    Invalid {
        path: PathBuf,
        entry: String,
        message: String,
    },
    /// The mechanism does not have exactly one degree of freedom.
    #[error(
        "{}: [bodies]: the mechanism has {dof} degree(s) of freedom ({coordinates} moving coordinates, {equations} rigid-body equations); it must have exactly 1",
        path.display()
    )]
    Mobility {
        path: PathBuf,
        dof: i64,
        coordinates: usize,
        equations: usize,
    },
}

impl ProblemError {
    /// Shorthand for [`ProblemError::Invalid`].
    pub fn invalid(
        path: &std::path::Path,
        entry: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        ProblemError::Invalid {
            path: path.to_path_buf(),
            entry: entry.into(),
            message: message.into(),
        }
    }
}
