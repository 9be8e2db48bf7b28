//! Goal-driven tasks, the first half: from the descriptors of the skills loaded now, a
//! planning domain; from the world model, a planning problem; a goal in the descriptor
//! language; and an embedded planner that finds the cheapest sequence of skill calls it
//! can within a time budget (a first plan fast, then better ones).
//!
//! ```text
//! Domain::from_skills(descriptors)   — one action per skill; skills with number
//!                                      parameters are left out, with the reason
//! Problem::from_world(&world)        — objects, facts and fluents by the rules of
//!                                      docs/planning.md
//! Goal::parse("(and (not (empty FEEDER)) (hand-empty))", &problem)
//! plan(&domain, &problem, &goal, &Options::default()) → Plan { steps, cost, .. }
//! ```

#![deny(missing_docs)]

mod agenda;
mod domain;
mod error;
mod eval;
mod goal;
mod ground;
mod hash;
mod logistics;
mod pddl;
mod problem;
mod relaxed;
mod search;
mod state;
mod types;
mod validate;

pub use agenda::AGENDA_ITEMS;
pub use domain::{Action, Domain, Excluded};
pub use error::PlanError;
pub use goal::Goal;
pub use logistics::{Logistics, LogisticsGoal};
pub use pddl::{
    Metric, PddlError, PddlTask, PlanFileError, domain_pddl, problem_pddl, read_pddl, read_plan,
};
pub use problem::{FINGER_ROOM, Object, Problem, ROBOT_AT_TOLERANCE, approach_offset};
pub use search::{OnBetter, Options, Plan, PlanStep, Unsolvable, plan};
pub use state::{MAX_ARITY, State};
pub use types::Types;
pub use validate::{bindings, effects_missing, replay, validate, with_costs};
