//! `where-is ‹object›`: where the SDK says an item is (`world::location_of`), that
//! location's approach pose (`mobile::approach_pose`) and whether the robot stands at
//! it (`mobile::within_robot_at`), as report values.

use skillhost_sdk::mobile::{approach_pose, within_robot_at};
use skillhost_sdk::prelude::*;

#[derive(Default)]
struct WhereIs;

impl Skill for WhereIs {
    fn describe() -> Descriptor {
        Descriptor::new("where-is", "0.1.0", "Says where an item is")
            .param("object", "item", "the item")
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let id = args.entity("object");
        let at = world::location_of(id).map_err(StepFailure::world("locate"))?;
        let Some(at) = at else {
            return Ok(Report::new(format!("{id} is at no location")).value("at", "none"));
        };
        let goal = approach_pose(&at).map_err(|e| StepFailure::new("approach pose", e))?;
        Ok(Report::new(format!("{id} is at {at}"))
            .value("at", at.as_str())
            .value("approach-x", goal.translation.x)
            .value("robot-at", within_robot_at(&goal)))
    }
}

export_skill!(WhereIs);
