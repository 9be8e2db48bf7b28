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
    /// A step that parses but cannot run: unknown skill, parameter or entity, wrong type.
    #[error("{}:{line}: step {step} (`{skill}`): {message}", path.display())]
    Step {
        /// The file.
        path: PathBuf,
        /// Line of the step's value or table.
        line: usize,
        /// Step number, from 1.
        step: usize,
        /// The step's skill.
        skill: String,
        /// What is wrong.
        message: String,
    },
}
