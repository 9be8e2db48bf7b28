//! `count-at ‹location›`: counts the items the robot sees at a location and corrects
//! the world model by the coverage rule (docs/world-model.md, "What perception
//! covers"): an item the model has there is forgotten only when its place was in view
//! in every look and it was not seen; an item whose place was out of view or hidden
//! stays where the model has it, and the report says how many were not in view. The
//! SDK's `survey` does the looking and the correcting.

use skillhost_sdk::prelude::*;
use skillhost_sdk::survey::survey;

#[derive(Default)]
struct CountAt;

impl Skill for CountAt {
    fn describe() -> Descriptor {
        Descriptor::new(
            "count-at",
            env!("CARGO_PKG_VERSION"),
            "Count the items at a location, forgetting only what was seen to be gone",
        )
        .param("location", "location", "where to count")
        // Either kind of detection will do: codes name items, object models match them.
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let id = args.entity("location");
        let s = survey(id)?;
        let counted = s.seen.len() + s.unknown;
        Ok(Report::new(format!(
            "{counted} items seen at {id}; {} not in view (kept); {} gone{}",
            s.not_in_view.len(),
            s.gone.len(),
            if s.gone.is_empty() {
                String::new()
            } else {
                format!(" ({})", s.gone.join(", "))
            }
        ))
        .value("seen", counted as i64)
        .value("not-in-view", s.not_in_view.len() as i64)
        .value("gone", s.gone.len() as i64))
    }
}

export_skill!(CountAt);
