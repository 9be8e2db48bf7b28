//! Errors of loading and executing skills.

use crate::imports::Interface;
use serde::Serialize;

/// Why a component was not loaded. Nothing was registered or changed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoadError {
    /// The file could not be read.
    #[error("cannot read {path}")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The bytes are not WebAssembly at all.
    #[error("not a WebAssembly file (it does not start with the `\\0asm` magic bytes)")]
    NotWasm,
    /// A core module, not a component.
    #[error(
        "a core WebAssembly module, not a component: build the skill for the wasm32-wasip2 target (see docs/writing-a-skill.md)"
    )]
    NotAComponent,
    /// It exceeds a load limit (checked before compiling).
    #[error("the component is refused before compiling: {0}")]
    Limit(String),
    /// Every load slot stayed busy (other components compiling or describing).
    #[error("the host is busy loading other components: try again (waited {waited_ms} ms)")]
    Busy {
        /// How long it waited [ms].
        waited_ms: u64,
    },
    /// wasmtime could not compile it.
    #[error("the component does not compile: {0}")]
    Compile(String),
    /// It is a component, but not of the skill world.
    #[error("not a skill: the component does not export `{expected}` (it exports: {found})")]
    WrongWorld {
        /// The export we need.
        expected: String,
        /// What it exports instead, comma-separated.
        found: String,
    },
    /// It is a skill built against a version of the WIT package this host cannot run
    /// (newer, or another major line).
    #[error(
        "built against skillhost:skill@{found}; this host implements skillhost:skill@{host} and runs components built against 0.1.0 up to it: rebuild the skill against a version in that range"
    )]
    WitVersion {
        /// The version the component was built against.
        found: String,
        /// The version this host implements.
        host: String,
    },
    /// It imports something the host does not provide.
    #[error("the component imports `{name}`, which the host cannot provide: {reason}")]
    UnknownImport {
        /// The import.
        name: String,
        /// Why.
        reason: String,
    },
    /// It imports a host interface the operator did not allow for it.
    #[error(
        "the component imports `{interface}`, which this skill is not allowed to use (allowed: {allowed})"
    )]
    ForbiddenImport {
        /// The interface.
        interface: Interface,
        /// The allowed interfaces, comma-separated.
        allowed: String,
    },
    /// Its types do not match the host's (e.g. built from a modified WIT).
    #[error("the component does not match the host's skill world: {0}")]
    Incompatible(String),
    /// `describe` trapped or ran out of budget.
    #[error("`describe` failed: {0}")]
    Describe(crate::exec::Abort),
    /// The descriptor is not acceptable.
    #[error("invalid descriptor: {0}")]
    Descriptor(skillhost_domain::DescriptorError),
}

/// Why an execution could not be started. The world model and the robot are untouched.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize)]
#[non_exhaustive]
pub enum ExecError {
    /// The arguments do not fit the skill's parameters.
    #[error("skill `{skill}`: {message}")]
    Arguments {
        /// Skill name.
        skill: String,
        /// What is wrong.
        message: String,
    },
    /// The instance could not be created (host resources exhausted).
    #[error("cannot instantiate skill `{skill}`: {message}")]
    Instantiate {
        /// Skill name.
        skill: String,
        /// wasmtime's reason.
        message: String,
    },
}

/// The host could not start.
#[derive(Debug, thiserror::Error)]
#[error("cannot create the WebAssembly engine: {0}")]
pub struct RuntimeError(pub String);

// Not `#[from]`: that would also make it the error's source, and a report that prints
// the chain (`{:#}`) would say the message twice.
impl From<skillhost_domain::DescriptorError> for LoadError {
    fn from(e: skillhost_domain::DescriptorError) -> Self {
        LoadError::Descriptor(e)
    }
}
