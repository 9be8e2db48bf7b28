//! World-model errors.

/// Why a world-model operation was refused; nothing changed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WorldError {
    /// No entity has this id.
    #[error("no entity `{0}` in the world model")]
    NotFound(String),
    /// The id is taken.
    #[error("entity `{0}` already exists")]
    AlreadyExists(String),
    /// A malformed argument; the text says which and why.
    #[error("{0}")]
    InvalidArgument(String),
    /// The state database could not make the transaction durable.
    #[error("the state database refused the transaction: {0}")]
    Journal(String),
}

/// Result alias for world-model operations.
pub type Result<T, E = WorldError> = std::result::Result<T, E>;
