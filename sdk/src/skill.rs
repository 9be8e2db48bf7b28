//! The `Skill` trait and the glue the registration macro calls.

use crate::bindings::exports::skillhost::skill::skill as wit;
use crate::convert::PrimitiveError;
use crate::{Descriptor, Value};
use std::cell::RefCell;

/// Arguments of one execution, as validated by the host against the descriptor.
#[derive(Debug, Clone, PartialEq)]
pub struct Args {
    args: Vec<wit::Argument>,
}

impl Args {
    /// The entity id given for parameter `name`.
    ///
    /// # Panics
    /// If the descriptor declares no such entity parameter: the host checks every
    /// argument against the descriptor, so this is a bug in the skill.
    pub fn entity(&self, name: &str) -> &str {
        match self.args.iter().find(|a| a.name == name).map(|a| &a.value) {
            Some(wit::ArgumentValue::Entity(id)) => id,
            _ => panic!("skill bug: no entity argument `{name}` (is it declared in describe()?)"),
        }
    }

    /// The number given for parameter `name`.
    ///
    /// # Panics
    /// If the descriptor declares no such number parameter.
    pub fn number(&self, name: &str) -> f64 {
        match self.args.iter().find(|a| a.name == name).map(|a| &a.value) {
            Some(wit::ArgumentValue::Number(n)) => *n,
            _ => panic!("skill bug: no number argument `{name}` (is it declared in describe()?)"),
        }
    }
}

/// A condition that does not hold.
#[derive(Debug, Clone, PartialEq)]
pub struct ConditionFailure {
    /// The condition, e.g. `gripper empty`.
    pub condition: String,
    /// What was found instead.
    pub reason: String,
}

impl ConditionFailure {
    /// `condition` failed because `reason`.
    pub fn new(condition: &str, reason: impl Into<String>) -> ConditionFailure {
        ConditionFailure {
            condition: condition.into(),
            reason: reason.into(),
        }
    }

    /// `Ok` when nothing failed, else every failure: what `check_preconditions` and
    /// `check_postconditions` return.
    pub fn all(failed: Vec<ConditionFailure>) -> Result<(), Vec<ConditionFailure>> {
        if failed.is_empty() {
            Ok(())
        } else {
            Err(failed)
        }
    }
}

/// The step of execution that failed.
#[derive(Debug, Clone, PartialEq)]
pub struct StepFailure {
    /// The step, e.g. `close gripper`.
    pub step: String,
    /// Why.
    pub reason: String,
    /// The primitive error behind it.
    pub cause: Option<PrimitiveError>,
}

impl StepFailure {
    /// `step` failed because `reason`.
    pub fn new(step: &str, reason: impl Into<String>) -> StepFailure {
        StepFailure {
            step: step.into(),
            reason: reason.into(),
            cause: None,
        }
    }

    /// Attaches the primitive error behind the failure.
    pub fn caused_by(mut self, cause: PrimitiveError) -> StepFailure {
        self.cause = Some(cause);
        self
    }

    /// A closure for `map_err`: `step` failed with the primitive's error as reason.
    pub fn at(step: &str) -> impl FnOnce(PrimitiveError) -> StepFailure + '_ {
        move |e| StepFailure::new(step, e.to_string()).caused_by(e)
    }

    /// A closure for `map_err`: `step` failed because the world model refused a read or
    /// a write.
    pub fn world(step: &str) -> impl FnOnce(crate::world::WorldError) -> StepFailure + '_ {
        move |e| StepFailure::new(step, e.to_string())
    }
}

/// What a successful execution reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    summary: String,
    values: Vec<(String, Value)>,
}

impl Report {
    /// A report with a summary line.
    pub fn new(summary: impl Into<String>) -> Report {
        Report {
            summary: summary.into(),
            values: Vec::new(),
        }
    }

    /// Adds a measured value.
    pub fn value(mut self, name: &str, value: impl Into<Value>) -> Report {
        self.values.push((name.into(), value.into()));
        self
    }
}

/// A skill. The host creates one value (`Default`) per execution and calls
/// [`Skill::check_preconditions`], [`Skill::execute`] and
/// [`Skill::check_postconditions`] on it in that order, so `self` can carry the
/// prediction made before execution to the check after it.
pub trait Skill: Default + 'static {
    /// The descriptor. Must not call any primitive or the world model.
    fn describe() -> Descriptor;

    /// Checks whether the skill can run now. Return every failing condition.
    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let _ = args;
        Ok(())
    }

    /// Runs the skill.
    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure>;

    /// Verifies the predicted effects. Return every prediction that did not hold.
    fn check_postconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let _ = args;
        Ok(())
    }
}

thread_local! {
    /// The skill value of the execution in progress (one instance = one execution).
    static STATE: RefCell<Option<Box<dyn std::any::Any>>> = const { RefCell::new(None) };
}

fn with_state<S: Skill, R>(f: impl FnOnce(&mut S) -> R) -> R {
    let mut state = STATE
        .with(|s| s.borrow_mut().take())
        .unwrap_or_else(|| Box::new(S::default()));
    let skill = state
        .downcast_mut::<S>()
        .expect("one skill type per component");
    let r = f(skill);
    STATE.with(|s| *s.borrow_mut() = Some(state));
    r
}

fn conditions(r: Result<(), Vec<ConditionFailure>>) -> Result<(), Vec<wit::ConditionFailure>> {
    r.map_err(|fs| {
        fs.into_iter()
            .map(|c| wit::ConditionFailure {
                condition: c.condition,
                reason: c.reason,
            })
            .collect()
    })
}

#[doc(hidden)]
pub fn describe<S: Skill>() -> wit::Descriptor {
    S::describe().into_wit()
}

#[doc(hidden)]
pub fn check_preconditions<S: Skill>(
    args: Vec<wit::Argument>,
) -> Result<(), Vec<wit::ConditionFailure>> {
    let args = Args { args };
    conditions(with_state(|s: &mut S| s.check_preconditions(&args)))
}

#[doc(hidden)]
pub fn execute<S: Skill>(
    args: Vec<wit::Argument>,
) -> Result<wit::ExecutionReport, wit::StepFailure> {
    let args = Args { args };
    with_state(|s: &mut S| s.execute(&args))
        .map(|r| wit::ExecutionReport {
            summary: r.summary,
            values: r
                .values
                .into_iter()
                .map(
                    |(name, v)| crate::bindings::skillhost::skill::types::Attribute {
                        name,
                        value: crate::world::value_out(&v),
                    },
                )
                .collect(),
        })
        .map_err(|f| wit::StepFailure {
            step: f.step,
            reason: f.reason,
            cause: f.cause.as_ref().map(Into::into),
        })
}

#[doc(hidden)]
pub fn check_postconditions<S: Skill>(
    args: Vec<wit::Argument>,
) -> Result<(), Vec<wit::ConditionFailure>> {
    let args = Args { args };
    conditions(with_state(|s: &mut S| s.check_postconditions(&args)))
}
