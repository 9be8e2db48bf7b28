//! Errors of the descriptor language.

/// A parse or type error at a place in an expression.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}, column {column}: {message}")]
pub struct SyntaxError {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in characters).
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

impl SyntaxError {
    pub(crate) fn at(src: &str, offset: usize, message: impl Into<String>) -> SyntaxError {
        let before = &src[..offset.min(src.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        SyntaxError {
            line,
            column,
            message: message.into(),
        }
    }
}

/// Why a skill descriptor was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DescriptorError {
    /// A field has a bad value (name, version, summary, parameter, capability).
    #[error("descriptor field `{field}`: {message}")]
    Field {
        /// The field, e.g. `version` or `parameters[1].type-name`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// An expression field (`preconditions`, `effects`, `cost`) does not parse or
    /// does not type-check.
    #[error("descriptor field `{field}`, {error}")]
    Expression {
        /// `preconditions`, `effects` or `cost`.
        field: &'static str,
        /// Where and what.
        error: SyntaxError,
    },
}
