use skillhost_sdk::perception::Region;
use skillhost_sdk::prelude::*;

#[derive(Default)]
struct FindBox;

impl Skill for FindBox {
    fn describe() -> Descriptor {
        Descriptor::new(
            "find-box",
            env!("CARGO_PKG_VERSION"),
            "Look for a box and record where it is",
        )
        .param("object", "box", "the box to look for")
        .requires(Capability::Arm)
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        match world::get(args.entity("object")) {
            Ok(_) => Ok(()),
            Err(e) => Err(vec![ConditionFailure::new("object known", format!("{e}"))]),
        }
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let id = args.entity("object");
        let known = world::get(id).map_err(|e| StepFailure::new("read model", format!("{e}")))?;
        let region = Region {
            center: known.pose,
            size: known.size + Vector::repeat(0.2),
        };
        let seen = perception::detect(Some(&region)).map_err(StepFailure::at("detect"))?;
        let hit = seen
            .iter()
            .find(|d| d.label.as_deref() == Some(id))
            .ok_or_else(|| StepFailure::new("detect", format!("{id} not seen")))?;
        world::set_pose(id, &hit.pose)
            .map_err(|e| StepFailure::new("record pose", format!("{e}")))?;
        log::info(&format!(
            "{id} seen at {:?}",
            hit.pose.translation.vector.as_slice()
        ));
        Ok(Report::new(format!("found {id}")))
    }
}

export_skill!(FindBox);
