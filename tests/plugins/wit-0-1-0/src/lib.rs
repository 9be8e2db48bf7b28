//! A skill written directly against the frozen WIT package 0.1.0
//! (`wit/released/0.1.0`), with no SDK: it reads the gripper and asks perception for
//! what is in front of it through `detect`, the 0.1.0 function whose interface later
//! versions extended. The compatibility test loads and runs it on the current host.

#![allow(missing_docs, reason = "generated bindings")]
#![allow(
    unsafe_code,
    reason = "the generated bindings export functions by symbol name"
)]

wit_bindgen::generate!({
    path: "../../../wit/released/0.1.0",
    world: "skill-plugin",
});

use exports::skillhost::skill::skill::{
    Argument, ConditionFailure, Descriptor, ExecutionReport, Guest, StepFailure,
};
use skillhost::skill::types::{Attribute, Capability, Value};
use skillhost::skill::{gripper, perception};

struct Frozen;

impl Guest for Frozen {
    fn describe() -> Descriptor {
        Descriptor {
            name: "wit-0-1-0".into(),
            version: "0.1.0".into(),
            summary: "Counts what perception detects, built against WIT 0.1.0".into(),
            parameters: Vec::new(),
            preconditions: "(and)".into(),
            effects: "(and)".into(),
            cost: "1".into(),
            capabilities: vec![Capability::Gripper, Capability::ObjectDetection],
        }
    }

    fn check_preconditions(_: Vec<Argument>) -> Result<(), Vec<ConditionFailure>> {
        Ok(())
    }

    fn execute(_: Vec<Argument>) -> Result<ExecutionReport, StepFailure> {
        let width = gripper::status().width;
        let seen = perception::detect(None).map_err(|e| StepFailure {
            step: "detect".into(),
            reason: format!("{e:?}"),
            cause: Some(e),
        })?;
        Ok(ExecutionReport {
            summary: format!("{} detected, gripper width {width:.3} m", seen.len()),
            values: vec![Attribute {
                name: "detected".into(),
                value: Value::Integer(seen.len() as i64),
            }],
        })
    }

    fn check_postconditions(_: Vec<Argument>) -> Result<(), Vec<ConditionFailure>> {
        Ok(())
    }
}

export!(Frozen);
