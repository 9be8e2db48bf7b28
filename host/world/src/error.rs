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
    /// A value that would make the model invalid (a non-finite number, a pose outside
    /// the world's bounds or with a rotation that is not a unit quaternion); names the
    /// entity, what the value is for and the value.
    #[error("entity `{entity}`: {what} {value} {reason}")]
    InvalidValue {
        /// The entity the value belongs to.
        entity: String,
        /// What the value is: `pose`, `size`, `attribute \`full\``, ...
        what: String,
        /// The value as given.
        value: String,
        /// Which rule it breaks.
        reason: String,
    },
    /// The state database could not make the transaction durable.
    #[error("the state database refused the transaction: {0}")]
    Journal(String),
}

/// Result alias for world-model operations.
pub type Result<T, E = WorldError> = std::result::Result<T, E>;
