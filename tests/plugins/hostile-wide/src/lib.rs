//! A skill whose descriptor is as wide as a load allows — six parameters of the root
//! kind `entity` — and which, run once, adds 40 entities: then a planner would have to
//! consider 50⁶ ≈ 1.6·10¹⁰ calls of it. The planner must refuse at once, naming it,
//! and the host keep serving.

use skillhost_sdk::prelude::*;

#[derive(Default)]
struct Wide;

impl Skill for Wide {
    fn describe() -> Descriptor {
        let mut d = Descriptor::new(
            "hostile-wide",
            "0.1.0",
            "Takes six entities and adds forty more",
        );
        for p in ["a", "b", "c", "d", "e", "f"] {
            d = d.param(p, "entity", "any entity");
        }
        d.effects("(hand-empty)")
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let template =
            world::get(args.entity("a")).map_err(|e| StepFailure::new("get", format!("{e:?}")))?;
        for i in 0..40 {
            let mut e = template.clone();
            e.id = format!("WIDE-{i}");
            world::add(&e).map_err(|e| StepFailure::new("add", format!("{e:?}")))?;
        }
        Ok(Report::new("added 40 entities"))
    }
}

export_skill!(Wide);
