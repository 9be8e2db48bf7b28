//! What can go wrong writing a recording.

use std::path::PathBuf;

/// A recording could not be made or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordError {
    /// The file could not be created.
    #[error("cannot create the recording {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Writing MCAP failed (the disk, or an encoding).
    #[error("writing the recording {}: {message}", path.display())]
    Mcap {
        /// The file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}
