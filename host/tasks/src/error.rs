//! Errors of reading and checking task files.

use std::path::PathBuf;

/// Why a task file was not accepted. Nothing ran.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TaskError {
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
        /// What is wrong, with line and column.
        message: String,
    },
    /// A step that does not read or cannot run: unknown skill, parameter or entity, wrong
    /// type, a malformed or unbounded loop.
    #[error("{}:{line}: step {step} (`{skill}`): {message}", path.display())]
    Step {
        /// The file.
        path: PathBuf,
        /// Line of the step's value or table.
        line: usize,
        /// The step's place in the file: "2", or "2.1" for the first step in step 2's
        /// body.
        step: String,
        /// The step's skill, or `foreach` / `if` / `repeat-until`.
        skill: String,
        /// What is wrong.
        message: String,
    },
}
