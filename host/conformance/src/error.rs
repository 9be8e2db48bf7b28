//! Errors of reading conformance files.

use std::path::PathBuf;

/// Why a conformance file was not accepted.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConformanceError {
    /// The file could not be read.
    #[error("cannot read {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// TOML syntax or schema error (toml's message carries line and column).
    #[error("{}: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A case that parses but makes no sense.
    #[error("{}:{line}: case `{case}`: {message}", path.display())]
    Case {
        /// The file.
        path: PathBuf,
        /// Line of the case.
        line: usize,
        /// The case's name.
        case: String,
        /// What is wrong.
        message: String,
    },
    /// A set-up step or the call is malformed.
    #[error(transparent)]
    Step(#[from] skillhost_tasks::TaskError),
}
