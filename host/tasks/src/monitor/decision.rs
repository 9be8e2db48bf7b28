//! What the monitor decides and the record of a goal run: every decision is one
//! [`Decision`], reported as it is made and kept, in order, in the [`GoalReport`].

use crate::run::StepReport;
use serde::Serialize;

/// One decision of the monitor.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "decision", rename_all = "kebab-case")]
pub enum Decision {
    /// A plan was made.
    Planned {
        /// Why: "start", or what went wrong.
        cause: String,
        /// The skill calls, as `(skill arg ...)`.
        steps: Vec<String>,
        /// Its cost.
        cost: f64,
        /// Whether the planner proved it optimal.
        optimal: bool,
        /// Planning time [ms].
        planning_ms: f64,
    },
    /// A step ran (or did not start).
    Step(Box<StepReport>),
    /// The world model was corrected from what the robot senses.
    Corrected {
        /// What changed and why.
        what: String,
    },
    /// The goal check moved the robot to look at a location again, because items the
    /// goal depends on were not in view from where it looked.
    LookAgain {
        /// The location.
        location: String,
        /// The base position it looks from now (x, y) [m].
        from: [f64; 2],
        /// The items not yet in view.
        unseen: Vec<String>,
    },
    /// A step succeeded, but effects its descriptor declares do not show in the world
    /// model (by the derivation rules): counted like failed postconditions.
    EffectsMissing {
        /// The step.
        step: String,
        /// The declared facts that do not hold, in PDDL syntax.
        missing: Vec<String>,
    },
    /// A skill call is left out of the next plans: it failed with the state of its
    /// arguments as it is now, or twice in any (the monitor does not retry a failure
    /// blindly).
    Avoided {
        /// The call, as `(skill arg ...)`.
        call: String,
        /// Why it failed, each time.
        causes: Vec<String>,
    },
    /// A skill is left out of later plans.
    Excluded {
        /// The skill.
        skill: String,
        /// Why.
        reason: String,
    },
    /// The active skills changed during the run (a hot swap): what changed for
    /// planning, and whether the monitor replans because of it.
    SkillsChanged {
        /// One line per skill whose planning-relevant parts changed.
        changes: Vec<String>,
        /// Whether the rest of the plan is planned again.
        replan: bool,
    },
    /// The goal holds in the world model and every fact it depends on was confirmed by
    /// an observation that covered it or by the robot's own state.
    GoalReached,
    /// The goal holds in the world model, but facts it depends on could not be
    /// confirmed: the run ends without claiming the goal.
    Unverified {
        /// The facts no observation confirmed, with why.
        unconfirmed: Vec<String>,
    },
    /// The monitor stopped without reaching the goal.
    GaveUp {
        /// Why.
        reason: String,
    },
}

impl Decision {
    /// One line for logs, e.g. "plan (start): 5 skills, cost 26: (drive-to SHELF-1) ...".
    pub fn summary(&self) -> String {
        match self {
            Decision::Planned {
                cause,
                steps,
                cost,
                optimal,
                ..
            } => format!(
                "plan ({cause}): {} skills, cost {cost}{}: {}",
                steps.len(),
                if *optimal { " (optimal)" } else { "" },
                steps.join(" ")
            ),
            Decision::Step(r) if r.succeeded() => {
                format!(
                    "step {} ({} {}) succeeded",
                    r.step,
                    r.skill,
                    r.arguments_text()
                )
            }
            Decision::Step(r) => failure_text(r),
            Decision::Corrected { what } => format!("world model corrected: {what}"),
            Decision::LookAgain {
                location,
                from,
                unseen,
            } => format!(
                "looking at {location} again from ({:.2}, {:.2}): {} not in view yet",
                from[0],
                from[1],
                unseen
                    .iter()
                    .map(|id| format!("`{id}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Decision::EffectsMissing { step, missing } => format!(
                "{step} succeeded, but its declared effects do not show: {}",
                missing.join(" ")
            ),
            Decision::Excluded { skill, reason } => {
                format!("{skill} left out of later plans: {reason}")
            }
            Decision::Avoided { call, causes } => format!(
                "{call} left out of the next plans: it failed {} ({})",
                match causes.len() {
                    1 => "with its arguments as they are now".to_string(),
                    n => format!("{n} times"),
                },
                causes.join("; ")
            ),
            Decision::SkillsChanged { changes, replan } => match (changes.is_empty(), replan) {
                (true, _) => "the skills changed; nothing the planner uses did".into(),
                (false, true) => format!("the skills changed ({}): replanning", changes.join("; ")),
                (false, false) => format!("the skills changed ({})", changes.join("; ")),
            },
            Decision::GoalReached => "goal reached".into(),
            Decision::Unverified { unconfirmed } => format!(
                "goal unverified: the model says it holds, but {} could not be confirmed: {}",
                if unconfirmed.len() == 1 {
                    "one fact".to_string()
                } else {
                    format!("{} facts", unconfirmed.len())
                },
                unconfirmed.join("; ")
            ),
            Decision::GaveUp { reason } => format!("gave up: {reason}"),
        }
    }
}

/// The record of a goal run.
#[derive(Debug, Clone, Serialize)]
pub struct GoalReport {
    /// The goal.
    pub goal: String,
    /// Whether it was reached and verified: it holds in the model and every fact it
    /// depends on was confirmed by observation or by the robot's own state.
    pub succeeded: bool,
    /// When the run ended unverified: the facts that could not be confirmed.
    pub unconfirmed: Vec<String>,
    /// Every decision, in order.
    pub decisions: Vec<Decision>,
    /// Skill executions started.
    pub skills_executed: usize,
    /// Plans made after the first.
    pub replans: usize,
    /// Simulated time of all steps [s].
    pub sim_time: f64,
    /// Cost of the steps that succeeded.
    pub cost: f64,
}

/// "step 3 (pick-up BOX-2) failed: …".
pub(crate) fn failure_text(r: &StepReport) -> String {
    format!(
        "step {} ({} {}) failed: {}",
        r.step,
        r.skill,
        r.arguments_text(),
        r.summary()
    )
}
