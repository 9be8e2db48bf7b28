//! PDDL in and out: writing the skills' domain and the world's problem as PDDL 2.1;
//! reading any domain and problem in the supported fragment (see `read`); reading plans
//! in the IPC plan format.

mod effect_form;
mod metric;
mod plan_file;
mod read;
mod write;

pub use plan_file::{PlanFileError, read_plan};
pub use read::{Metric, PddlError, PddlTask, read_pddl};
pub use write::{domain_pddl, problem_pddl};
