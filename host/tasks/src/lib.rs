//! Programmed tasks: skill calls written by a person in a TOML task file, in order or
//! under control flow (`foreach` over a query, `if`/`else`, `repeat-until` with a bound),
//! checked against the skill library and the world model before anything runs, then
//! executed skill by skill with a report of every step and every pass.
//!
//! ```toml
//! name = "kanban"
//! [[step]]
//! skill = "drive-to"
//! to = "WORKSTATION"
//! [[step]]
//! skill = "pick-up"
//! object = { kind = "box", at = "WORKSTATION", full = true }   # a query
//! ```
//!
//! The format is documented in `docs/tasks.md`. Goals instead of step lists go through
//! [`run_goal`]: plan, execute, replan (docs/planning.md).

#![deny(missing_docs)]

mod check;
mod condition;
mod entry;
mod error;
mod file;
mod library;
mod monitor;
mod open;
mod query;
mod run;

pub use error::TaskError;
pub use file::{
    ArgSpec, Foreach, If, MAX_REPEAT, Node, Repeat, Step, StepTable, Task, TaskCondition, line_of,
    parse_step,
};
pub use library::{Library, Rejected, SkillSource};
pub use monitor::{
    Decision, GoalReport, LOOK_RADIUS, MAX_TRIES, MonitorOptions, run_goal, run_goal_from,
};
pub use open::{OpenParameter, fill_open, open_parameters};
pub use query::{EntityQuery, attribute_value};
pub use run::{MAX_TASK_ACTIONS, Progress, StepReport, StepResult, TaskReport, run, run_until};
