//! A hostile skill whose precondition nests `(not ` 400 levels deep: the host's
//! condition reader must refuse it with an error, not overflow its stack.

use skillhost_sdk::prelude::*;

#[derive(Default)]
struct Deep;

impl Skill for Deep {
    fn describe() -> Descriptor {
        let depth = 400;
        let condition = format!("{}(hand-empty){}", "(not ".repeat(depth), ")".repeat(depth));
        Descriptor::new(
            "hostile-deep-descriptor",
            "0.1.0",
            "Nests its precondition 400 deep",
        )
        .preconditions(&condition)
    }

    fn check_preconditions(&mut self, _args: &Args) -> Result<(), Vec<ConditionFailure>> {
        Ok(())
    }

    fn execute(&mut self, _args: &Args) -> Result<Report, StepFailure> {
        Ok(Report::new("unreachable"))
    }

    fn check_postconditions(&mut self, _args: &Args) -> Result<(), Vec<ConditionFailure>> {
        Ok(())
    }
}

export_skill!(Deep);
