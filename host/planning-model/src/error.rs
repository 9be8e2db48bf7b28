//! Errors of building a problem and reading a goal.

/// Why no planning could start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The goal does not parse or does not type-check.
    #[error("goal: {0}")]
    Goal(String),
    /// The world model has something the rules cannot express.
    #[error("world model: {0}")]
    World(String),
}
