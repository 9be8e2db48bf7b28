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
mod ground;
mod logistics;
mod pddl;
mod relaxed;
mod search;
mod validate;

// The model's modules under their old names, so the planner reads `crate::problem`
// and friends wherever they live.
use skillhost_planning_model::{domain, eval, goal, hash, problem, state, types};

pub use agenda::AGENDA_ITEMS;
pub use logistics::{Logistics, LogisticsGoal};
pub use pddl::{
    Metric, PddlError, PddlTask, PlanFileError, domain_pddl, problem_pddl, read_pddl, read_plan,
};
pub use search::{MAX_GROUNDINGS, OnBetter, Options, Plan, PlanStep, Unsolvable, plan};
pub use skillhost_planning_model::{
    Action, Domain, Excluded, FINGER_ROOM, Goal, MAX_ARITY, Object, PlanError, Problem,
    ROBOT_AT_TOLERANCE, State, Types, approach_offset,
};
pub use validate::{bindings, effects_missing, replay, validate, with_costs};
