//! Simulator errors: every one names the file and, where it can, the field or line.

use std::path::{Path, PathBuf};

/// What went wrong loading a scenario or a profile.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read.
    #[error("cannot read {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// TOML syntax or schema error (the message carries line and column).
    #[error("{}: {message}", path.display())]
    Toml {
        /// The file.
        path: PathBuf,
        /// toml's message, with line, column and the offending field.
        message: String,
    },
    /// A value that parses but makes no sense.
    #[error("{}: {field}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The field, e.g. `item[2].on (line 31, column 6)`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The URDF could not be read or has no chain between the named links.
    #[error("{}: {message}", path.display())]
    Urdf {
        /// The URDF file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// No such shipped profile.
    #[error("unknown robot profile `{name}` (known: {known})")]
    UnknownProfile {
        /// The name asked for.
        name: String,
        /// The shipped ones.
        known: String,
    },
}

impl Error {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Error {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn toml(path: &Path, e: toml::de::Error) -> Error {
        Error::Toml {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
        }
    }
}

/// Result alias.
pub type Result<T, E = Error> = std::result::Result<T, E>;
