//! Error types of the library, one enum per subsystem.

use std::path::PathBuf;
use thiserror::Error;

/// A mechanism description that does not make a mechanism of one degree of freedom.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MechanismError {
    /// An entry whose value is wrong, named as in a problem file (`[bodies].link3`).
    #[error("{entry}: {message}")]
    Invalid {
        /// The entry, such as `[bodies].link3` or `[driver].segment`.
        entry: String,
        /// What is wrong with it.
        message: String,
    },
    /// The mechanism does not have exactly one degree of freedom.
    #[error(
        "[bodies]: the mechanism has {dof} degree(s) of freedom ({coordinates} moving coordinates, {equations} rigid-body equations); it must have exactly 1"
    )]
    Mobility {
        /// Degrees of freedom: coordinates less equations.
        dof: i64,
        /// Moving coordinates (two per moving point).
        coordinates: usize,
        /// Independent rigid-body equations.
        equations: usize,
    },
}

/// A problem file that cannot be read, parsed or understood. Every variant names the file and,
/// where there is one, the entry (`[bodies].link3`, `[driver].segment`, ...).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ProblemError {
    /// The file cannot be read.
    #[error("{}: cannot read: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        message: String,
    },
    /// TOML syntax or type error; the message carries line and column.
    #[error("{}: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// The parser's message, with line and column.
        message: String,
    },
    /// An entry whose value is wrong.
    #[error("{}: {entry}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The entry, such as `[bodies].link3`.
        entry: String,
        /// What is wrong with it.
        message: String,
    },
    /// The mechanism does not have exactly one degree of freedom.
    #[error(
        "{}: [bodies]: the mechanism has {dof} degree(s) of freedom ({coordinates} moving coordinates, {equations} rigid-body equations); it must have exactly 1",
        path.display()
    )]
    Mobility {
        /// The file.
        path: PathBuf,
        /// Degrees of freedom: coordinates less equations.
        dof: i64,
        /// Moving coordinates (two per moving point).
        coordinates: usize,
        /// Independent rigid-body equations.
        equations: usize,
    },
}

impl ProblemError {
    /// A mechanism error, told of the file it came from.
    pub fn from_mechanism(path: &std::path::Path, e: MechanismError) -> Self {
        match e {
            MechanismError::Invalid { entry, message } => ProblemError::Invalid {
                path: path.to_path_buf(),
                entry,
                message,
            },
            MechanismError::Mobility {
                dof,
                coordinates,
                equations,
            } => ProblemError::Mobility {
                path: path.to_path_buf(),
                dof,
                coordinates,
                equations,
            },
        }
    }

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
