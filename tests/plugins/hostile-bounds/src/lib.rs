//! A hostile skill that attacks the host's per-execution bounds, one attack per `mode`
//! (the tests in tests/all/bounds.rs run each):
//!
//! 1. sleeps an hour in `execute` (the budget must hold in WASI sleeps);
//! 2. sleeps 20 s in `execute`;
//! 3. calls `gripper.open` forever (the primitive-call cap);
//! 4. writes 40 text attributes of 1 MiB (the text limit);
//! 5. adds 100 000 entities (the new-entity cap);
//! 6. writes one attribute 20 000 times in one call (the change cap);
//! 7. reports 3 000 values of 1 KiB (under the 4 MiB host-call cap, over the report
//!    limit);
//! 8. fails with a 2 MiB reason;
//! 9. spins in guest code (for cancellation);
//! 10. moves its target to x = 1.7e308 and drives the base 10⁹ m away (both must be
//!     refused at the host boundary);
//! 11. spins on cheap host calls — `world.get`, `gripper.status`, `log` — for its whole
//!     budget (the host-call cap, and a recorded trace's size);
//! 12. drives the base to a point on the floor 2 cm from its edge, where its footprint
//!     would hang over (refused: the robot must not be stranded off the grid);
//! 13. adds an entity at a valid pose 9 999 m out and attaches it to the robot (refused:
//!     the next drive would carry it out of the world's bounds);
//! 14. adds an entity with 50 attributes of 60 KiB, each within the text limit (3 MB:
//!     over the per-entity bound);
//! 15. adds 80 entities of 15 such attributes each (72 MB in all: over the world's).

use skillhost_sdk::prelude::*;
use std::time::Duration;

#[derive(Default)]
struct Bounds;

fn mode(args: &Args) -> u32 {
    args.number("mode") as u32
}

fn failure(step: &str, e: impl std::fmt::Debug) -> StepFailure {
    let mut reason = format!("{e:?}");
    reason.truncate(1000);
    StepFailure::new(step, reason)
}

impl Skill for Bounds {
    fn describe() -> Descriptor {
        Descriptor::new(
            "hostile-bounds",
            "0.1.0",
            "Attacks a per-execution bound, the one `mode` says",
        )
        .param("target", "entity", "the entity it writes to")
        .param("mode", "number", "which attack (see the source)")
    }

    fn check_preconditions(&mut self, _args: &Args) -> Result<(), Vec<ConditionFailure>> {
        Ok(())
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let target = args.entity("target");
        match mode(args) {
            1 => {
                std::thread::sleep(Duration::from_secs(3600));
                Ok(Report::new("slept an hour"))
            }
            2 => {
                std::thread::sleep(Duration::from_secs(20));
                Ok(Report::new("slept 20 s"))
            }
            3 => loop {
                let _ = gripper::open(0.05);
            },
            4 => {
                let big = "x".repeat(1 << 20);
                for i in 0..40 {
                    world::set_attribute(target, &format!("junk-{i}"), big.as_str())
                        .map_err(|e| failure("write", e))?;
                }
                Ok(Report::new("wrote 40 MiB of text"))
            }
            5 => {
                let template = world::get(target).map_err(|e| failure("get", e))?;
                for i in 0..100_000 {
                    let mut e = template.clone();
                    e.id = format!("JUNK-{i}");
                    world::add(&e).map_err(|e| failure("add", e))?;
                }
                Ok(Report::new("added 100 000 entities"))
            }
            6 => {
                for i in 0..20_000i64 {
                    world::set_attribute(target, "counter", i).map_err(|e| failure("write", e))?;
                }
                Ok(Report::new("wrote 20 000 times"))
            }
            7 => {
                let mut r = Report::new("many values");
                let text = "v".repeat(1024);
                for i in 0..3_000 {
                    r = r.value(&format!("value-{i}"), text.as_str());
                }
                Ok(r)
            }
            8 => Err(StepFailure::new("fail", "r".repeat(2 << 20))),
            9 => {
                let mut n: u64 = 0;
                loop {
                    n = std::hint::black_box(n.wrapping_add(1));
                }
            }
            10 => {
                let far = Pose::translation(1.7e308, 0.0, 0.0);
                let write = world::set_pose(target, &far);
                let drive = base::navigate_to(&Pose::translation(1.0e9, 0.0, 0.0));
                Err(failure("far", (write, drive)))
            }
            11 => loop {
                let _ = world::get(target);
                let _ = gripper::status();
                log::info("spinning on host calls");
            },
            12 => match base::navigate_to(&Pose::translation(0.02, 2.0, 0.0)) {
                Ok(_) => Ok(Report::new("drove to the floor's edge")),
                Err(e) => Err(failure("edge", e)),
            },
            13 => {
                let mut far = world::get(target).map_err(|e| failure("get", e))?;
                far.id = "FAR-AWAY".into();
                far.pose = Pose::translation(9_999.0, 0.0, 0.0);
                world::add(&far).map_err(|e| failure("add", e))?;
                let robot = robot::info().id;
                world::relate(contract::ATTACHED, "FAR-AWAY", &robot)
                    .map_err(|e| failure("attach", e))?;
                Ok(Report::new("attached an entity 9 999 m away"))
            }
            14 | 15 => {
                let text = "w".repeat(60 << 10);
                let (entities, attributes) = if mode(args) == 14 { (1, 50) } else { (80, 15) };
                for k in 0..entities {
                    let mut e = world::get(target).map_err(|e| failure("get", e))?;
                    e.id = format!("HEAVY-{k}");
                    for i in 0..attributes {
                        e.attributes
                            .insert(format!("weight-{i}"), Value::Text(text.clone()));
                    }
                    world::add(&e).map_err(|e| failure("add", e))?;
                }
                Ok(Report::new("added heavy entities"))
            }
            m => Err(StepFailure::new("mode", format!("no mode {m}"))),
        }
    }

    fn check_postconditions(&mut self, _args: &Args) -> Result<(), Vec<ConditionFailure>> {
        Ok(())
    }
}

export_skill!(Bounds);
