//! `{{name}} ‹location›`: counts the items at a location and corrects the world model
//! by the coverage rule.
//!
//! "Not seen" is not "gone": an item the model has at the location is forgotten only
//! when its place was in view in every look and it was not seen; an item whose place was
//! out of view or hidden stays in the model, and the report says how many. The SDK's
//! `survey` does the looking (the whole location, then aimed at each item not yet seen)
//! and the correcting.
//!
//! A sensing skill declares no effects, so the planner does not plan with it; tasks and
//! operators call it, and its report's values (`seen`, `not-in-view`, `gone`) say what
//! it found.

use skillhost_sdk::prelude::*;
use skillhost_sdk::survey::survey;

#[derive(Default)]
struct {{type}};

impl Skill for {{type}} {
    fn describe() -> Descriptor {
        Descriptor::new("{{name}}", env!("CARGO_PKG_VERSION"), "{{summary}}")
            .param("location", "location", "where to count")
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let id = args.entity("location");
        let s = survey(id)?;
        let seen = s.seen.len() + s.unknown;
        Ok(Report::new(format!(
            "{seen} items seen at {id}; {} not in view (kept); {} gone",
            s.not_in_view.len(),
            s.gone.len()
        ))
        .value("seen", seen as i64)
        .value("not-in-view", s.not_in_view.len() as i64)
        .value("gone", s.gone.len() as i64))
    }
}

export_skill!({{type}});
