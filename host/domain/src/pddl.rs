//! Reading PDDL's formulas: the descriptor language's parser in PDDL mode (PDDL names,
//! untyped variables as `object`), on s-expressions the caller has already split into
//! a domain's or problem's sections.

use crate::ast::{Condition, Effect, NumExpr, TypedVar};
use crate::error::SyntaxError;
use crate::parse::Parser;
use crate::sexp::Sexp;

/// Formula reader for one PDDL source text.
pub struct PddlReader<'s> {
    parser: Parser<'s>,
}

impl<'s> PddlReader<'s> {
    /// A reader for nodes read from `src` (offsets in errors refer to it).
    pub fn new(src: &'s str) -> PddlReader<'s> {
        PddlReader {
            parser: Parser { src, pddl: true },
        }
    }

    /// A goal description (`:precondition`, `:goal`).
    pub fn condition(&self, node: &Sexp) -> Result<Condition, SyntaxError> {
        self.parser.condition(node)
    }

    /// An effect.
    pub fn effect(&self, node: &Sexp) -> Result<Effect, SyntaxError> {
        self.parser.effect(node)
    }

    /// A numeric expression.
    pub fn num(&self, node: &Sexp) -> Result<NumExpr, SyntaxError> {
        self.parser.num(node)
    }

    /// A typed variable list `(?a ?b - t ?c)`; untyped ones are `object`s.
    pub fn typed_vars(&self, node: &Sexp) -> Result<Vec<TypedVar>, SyntaxError> {
        self.parser.typed_vars(node)
    }

    /// An error at `node`.
    pub fn error(&self, node: &Sexp, message: impl Into<String>) -> SyntaxError {
        SyntaxError::at(self.parser.src, node.offset(), message)
    }
}
