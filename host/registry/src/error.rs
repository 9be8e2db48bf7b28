//! Why a registry operation was refused. A refused operation changes nothing.

use semver::Version;
use skillhost_runtime::LoadError;

/// A refused registry operation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RegistryError {
    /// The component did not validate (not a component, wrong world, forbidden or
    /// unknown import, bad descriptor, ...).
    #[error("rejected: {0}")]
    Rejected(LoadError),
    /// No skill of that name is loaded.
    #[error("no skill `{0}` is loaded")]
    UnknownSkill(String),
    /// The skill has no such version.
    #[error("`{skill}` has no version {version} (loaded: {loaded})")]
    UnknownVersion {
        /// The skill.
        skill: String,
        /// The version asked for.
        version: Version,
        /// The versions there are.
        loaded: String,
    },
    /// That version is loaded already.
    #[error("`{skill}` {version} is loaded already; a new upload needs a new version")]
    VersionExists {
        /// The skill.
        skill: String,
        /// The version.
        version: Version,
    },
    /// The version is lower than the newest loaded and downgrades are not allowed.
    #[error("`{skill}` {version} is older than the loaded {newest}; downgrades are not allowed")]
    Downgrade {
        /// The skill.
        skill: String,
        /// The version uploaded.
        version: Version,
        /// The newest loaded.
        newest: Version,
    },
    /// Unloading the active version.
    #[error("`{skill}` {version} is the active version: activate another or roll back first")]
    Active {
        /// The skill.
        skill: String,
        /// The version.
        version: Version,
    },
    /// Unloading a version executions still use.
    #[error("`{skill}` {version} is in use by {executions} execution(s)")]
    InUse {
        /// The skill.
        skill: String,
        /// The version.
        version: Version,
        /// How many.
        executions: usize,
    },
    /// Rolling back with no earlier active version.
    #[error("`{0}` has no earlier active version to roll back to")]
    NothingToRollBack(String),
}

// Not `#[from]`: that would also make it the error's source, and a report that prints
// the chain (`{:#}`) would say the message twice.
impl From<LoadError> for RegistryError {
    fn from(e: LoadError) -> Self {
        RegistryError::Rejected(e)
    }
}
