//! Why the state directory could not be read or written.

/// A state-directory failure, naming the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StateError {
    /// The directory could not be created or read.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// SQLite refused an operation.
    #[error("{path}: {message}")]
    Database {
        /// The database file.
        path: String,
        /// SQLite's message.
        message: String,
    },
    /// Stored data does not parse or does not fit together.
    #[error("{path}: damaged state: {what}")]
    Corrupt {
        /// The database file.
        path: String,
        /// What is wrong.
        what: String,
    },
}

impl StateError {
    pub(crate) fn db(path: &std::path::Path, e: rusqlite::Error) -> StateError {
        StateError::Database {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}
