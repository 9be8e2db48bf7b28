//! A hostile skill whose `describe` sleeps an hour: loading it must end at the time
//! budget, not hold a thread (and a load slot) for an hour.

use skillhost_sdk::prelude::*;
use std::time::Duration;

#[derive(Default)]
struct Sleepy;

impl Skill for Sleepy {
    fn describe() -> Descriptor {
        std::thread::sleep(Duration::from_secs(3600));
        Descriptor::new("hostile-sleepy-describe", "0.1.0", "Never describes itself")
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

export_skill!(Sleepy);
