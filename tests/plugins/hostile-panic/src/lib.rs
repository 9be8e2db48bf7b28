//! Records a world-model change in each call, then panics in `execute`: the host must
//! commit what `check-preconditions` recorded and discard what `execute` recorded.

use skillhost_sdk::prelude::*;

#[derive(Default)]
struct Panic;

impl Skill for Panic {
    fn describe() -> Descriptor {
        Descriptor::new(
            "hostile-panic",
            "0.1.0",
            "Writes to the world model, then panics",
        )
        .param("target", "entity", "the entity it scribbles on")
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        world::set_attribute(args.entity("target"), "checked", true)
            .map_err(|e| vec![ConditionFailure::new("write", format!("{e:?}"))])
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let id = args.entity("target");
        world::set_attribute(id, "scribbled", true)
            .map_err(|e| StepFailure::new("write", format!("{e:?}")))?;
        world::set_pose(id, &Pose::translation(9.0, 9.0, 9.0))
            .map_err(|e| StepFailure::new("write", format!("{e:?}")))?;
        // The write is visible to the skill itself before the call returns.
        assert!(world::get(id).unwrap().attribute("scribbled").is_some());
        panic!("deliberate panic after writing to {id}");
    }
}

export_skill!(Panic);
