//! The world-model contract: every attribute and relation the host, the planner, the
//! simulator and the skills read or write, named once. The names live in the
//! `skillhost-contract` crate, which the host uses too, so both sides spell them the
//! same; see its documentation for what each means and how the planner reads them.

pub use skillhost_contract::*;
