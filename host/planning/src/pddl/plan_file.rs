//! Plans in the IPC plan format: one `(action arg ...)` per line, optionally numbered
//! (`0: (drive-to shelf-1)`) or with a duration (`[1]`); `;` starts a comment. Names
//! match case-insensitively, so plans of other planners (which often print upper or
//! lower case) map onto the problem's objects.

use crate::domain::Domain;
use crate::problem::Problem;
use crate::search::PlanStep;

/// Why a plan file could not be read: the line and what.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct PlanFileError {
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// Reads a plan for `domain` and `problem`: each step's action and arguments, checked
/// to exist with the right number of arguments (the rest is the validator's job).
pub fn read_plan(
    text: &str,
    domain: &Domain,
    problem: &Problem,
) -> Result<Vec<PlanStep>, PlanFileError> {
    let mut steps = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let err = |message: String| PlanFileError {
            line: i + 1,
            message,
        };
        let line = raw.split(';').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        // (`)` before `(` was found by the fuzzer: it sliced backwards.)
        let (Some(open), Some(close)) = (line.find('('), line.rfind(')')) else {
            return Err(err(format!("expected `(action arg ...)`, found `{line}`")));
        };
        if close < open {
            return Err(err(format!("expected `(action arg ...)`, found `{line}`")));
        }
        let words: Vec<&str> = line[open + 1..close].split_whitespace().collect();
        let Some((name, args)) = words.split_first() else {
            return Err(err("an empty step `()`".into()));
        };
        let action = domain
            .actions
            .iter()
            .find(|a| a.name.eq_ignore_ascii_case(name))
            .ok_or_else(|| err(format!("no action `{name}` in the domain")))?;
        if args.len() != action.params.len() {
            return Err(err(format!(
                "`{}` takes {} argument(s), found {}",
                action.name,
                action.params.len(),
                args.len()
            )));
        }
        let mut bound = Vec::new();
        for ((param, _), arg) in action.params.iter().zip(args) {
            let object = problem
                .objects
                .iter()
                .find(|o| o.id.eq_ignore_ascii_case(arg))
                .ok_or_else(|| err(format!("no object `{arg}`")))?;
            bound.push((param.clone(), object.id.clone()));
        }
        steps.push(PlanStep {
            skill: action.name.clone(),
            args: bound,
            cost: 0.0,
        });
    }
    Ok(steps)
}
