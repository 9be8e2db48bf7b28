//! The skill descriptor language.
//!
//! A skill's descriptor states its preconditions, effects and cost as PDDL-like
//! s-expressions (see docs/descriptor-language.md). This crate parses them into typed
//! trees ([`Condition`], [`Effect`], [`NumExpr`]), checks them against the predicate
//! [`Vocabulary`] and the kind hierarchy, and validates a whole [`Descriptor`] as the host
//! receives it from a plugin.
//!
//! ```
//! use skillhost_domain::{Descriptor, Parameter, Vocabulary};
//! let d = Descriptor {
//!     name: "pick-up".into(),
//!     version: "0.1.0".into(),
//!     summary: "Pick up an item".into(),
//!     parameters: vec![
//!         Parameter::new("object", "item", "what to pick"),
//!         Parameter::new("from", "location", "where it is"),
//!     ],
//!     preconditions: "(and (robot-at ?from) (at ?object ?from) (hand-empty))".into(),
//!     effects: "(and (holding ?object) (not (hand-empty)) (not (at ?object ?from)) \
//!               (decrease (load ?from) 1))".into(),
//!     cost: "(if (on-robot ?from) 1 2)".into(),
//!     capabilities: vec!["arm".into(), "gripper".into()],
//! };
//! let checked = d.validate(&Vocabulary::default(), &Default::default()).unwrap();
//! assert_eq!(checked.effects.to_string(),
//!     "(and (holding ?object) (not (hand-empty)) (not (at ?object ?from)) (decrease (load ?from) 1))");
//! ```

#![deny(missing_docs)]

mod ast;
mod bind;
mod check;
mod descriptor;
mod error;
mod parse;
mod pddl;
mod sexp;
mod symbols;
mod vocabulary;

pub use ast::{Atom, CmpOp, Condition, Effect, NumExpr, NumOp, Term, TypedVar, UpdateOp};
pub use bind::Bindings;
pub use descriptor::{CheckedDescriptor, Descriptor, MAX_PARAMETERS, NUMBER_TYPE, Parameter};
pub use error::{DescriptorError, SyntaxError};
pub use parse::{
    OBJECT_TYPE, is_pddl_name, parse_condition, parse_effect, parse_num_expr, parse_preconditions,
};
pub use pddl::PddlReader;
pub use sexp::{MAX_DEPTH, Sexp, read as read_sexp};
pub use vocabulary::{Signature, TOTAL_COST, Vocabulary};
