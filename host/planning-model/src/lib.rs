//! The planning model: what the planner and the sandbox both read the world as. From the
//! descriptors of the loaded skills, a planning domain ([`Domain`]); from the world
//! model, a planning problem ([`Problem`]) and its states ([`State`]); a goal or any
//! condition of the descriptor language evaluated on a state ([`Goal`]).
//!
//! The planner (`skillhost-planning`) searches over this model; the runtime reads a
//! skill's hold conditions in it after every motion. Neither needs the other: this
//! crate is what they share. Its modules are public because the planner's search works
//! on the model's raw keys and states; the root re-exports what other users need.

#![deny(missing_docs)]

pub mod domain;
pub mod error;
pub mod eval;
pub mod goal;
pub mod hash;
pub mod problem;
pub mod state;
pub mod types;

pub use domain::{Action, Domain, Excluded};
pub use error::PlanError;
pub use goal::Goal;
pub use problem::{FINGER_ROOM, Object, Problem, ROBOT_AT_TOLERANCE, approach_offset};
pub use state::{MAX_ARITY, State};
pub use types::Types;
