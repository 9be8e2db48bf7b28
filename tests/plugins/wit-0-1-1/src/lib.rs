//! A skill written directly against the frozen WIT package 0.1.1
//! (`wit/released/0.1.1`), with no SDK: it asks perception what it sees in front of it
//! and what the look covered through `observe`, the function 0.1.1 added. The
//! compatibility test loads and runs it on the current host.

#![allow(missing_docs, reason = "generated bindings")]
#![allow(
    unsafe_code,
    reason = "the generated bindings export functions by symbol name"
)]

wit_bindgen::generate!({
    path: "../../../wit/released/0.1.1",
    world: "skill-plugin",
});

use exports::skillhost::skill::skill::{
    Argument, ConditionFailure, Descriptor, ExecutionReport, Guest, StepFailure,
};
use skillhost::skill::perception;
use skillhost::skill::types::{Attribute, Capability, Value};

struct Frozen;

impl Guest for Frozen {
    fn describe() -> Descriptor {
        Descriptor {
            name: "wit-0-1-1".into(),
            version: "0.1.1".into(),
            summary:
                "Counts what perception detects and how much it covered, built against WIT 0.1.1"
                    .into(),
            parameters: Vec::new(),
            preconditions: "(and)".into(),
            effects: "(and)".into(),
            cost: "1".into(),
            capabilities: vec![Capability::ObjectDetection],
        }
    }

    fn check_preconditions(_: Vec<Argument>) -> Result<(), Vec<ConditionFailure>> {
        Ok(())
    }

    fn execute(_: Vec<Argument>) -> Result<ExecutionReport, StepFailure> {
        let look = perception::observe(None, &[]).map_err(|e| StepFailure {
            step: "observe".into(),
            reason: format!("{e:?}"),
            cause: Some(e),
        })?;
        Ok(ExecutionReport {
            summary: format!(
                "{} detected, {:.0} % covered",
                look.detections.len(),
                look.coverage * 100.0
            ),
            values: vec![
                Attribute {
                    name: "detected".into(),
                    value: Value::Integer(look.detections.len() as i64),
                },
                Attribute {
                    name: "coverage".into(),
                    value: Value::Number(look.coverage),
                },
            ],
        })
    }

    fn check_postconditions(_: Vec<Argument>) -> Result<(), Vec<ConditionFailure>> {
        Ok(())
    }
}

export!(Frozen);
