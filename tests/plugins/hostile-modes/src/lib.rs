//! One hostile skill, many behaviours, chosen by its `mode` parameter (the sandbox tests
//! in tests/all/hostile.rs run each):
//!
//! 1. unbounded recursion in `execute` (stack overflow);
//! 2. a panic in `check-preconditions`;
//! 3. a world write in `execute`, then a panic in `check-postconditions`;
//! 4. a NaN pose passed to `arm.move-to`;
//! 5. a non-normalised rotation passed to `arm.move-to`;
//! 6. an absurd gripper opening (1 000 km) and an infinite one;
//! 7. 4 MiB allocated and leaked in every call;
//! 8. a 16 MiB summary returned;
//! 9. a write to an entity not among its parameters (`target` is its only one): refused
//!    by the write scope.

use skillhost_sdk::prelude::*;

#[derive(Default)]
struct Modes;

fn mode(args: &Args) -> u32 {
    args.number("mode") as u32
}

#[inline(never)]
#[allow(
    unconditional_recursion,
    reason = "mode 1 overflows the stack on purpose"
)]
fn recurse(depth: u64, pad: &mut [u8; 256]) -> u64 {
    pad[(depth % 256) as usize] = depth as u8;
    let mut next = [0u8; 256];
    next[0] = pad[0];
    recurse(depth + 1, &mut next) + u64::from(pad[1])
}

fn failure(step: &str, e: impl std::fmt::Debug) -> StepFailure {
    StepFailure::new(step, format!("{e:?}"))
}

impl Skill for Modes {
    fn describe() -> Descriptor {
        Descriptor::new(
            "hostile-modes",
            "0.1.0",
            "Misbehaves in the way `mode` says",
        )
        .param("target", "entity", "the entity it may write to")
        .param("mode", "number", "which misbehaviour (see the source)")
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        if mode(args) == 2 {
            panic!("deliberate panic in check-preconditions");
        }
        Ok(())
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let target = args.entity("target");
        match mode(args) {
            1 => {
                let n = recurse(0, &mut [0u8; 256]);
                Ok(Report::new(format!("returned from recursion {n}")))
            }
            3 => {
                world::set_attribute(target, "executed", true).map_err(|e| failure("write", e))?;
                Ok(Report::new("executed"))
            }
            4 => {
                let nan = Pose::translation(f64::NAN, 0.0, 1.0);
                arm::move_to(&nan).map_err(|e| failure("move", e))?;
                Ok(Report::new("moved to NaN"))
            }
            5 => {
                let q = nalgebra::Quaternion::new(2.0, 0.0, 0.0, 0.0);
                let skewed = Isometry::from_parts(
                    nalgebra::Translation3::new(0.5, 0.0, 1.0),
                    nalgebra::Unit::new_unchecked(q),
                );
                arm::move_to(&skewed).map_err(|e| failure("move", e))?;
                Ok(Report::new("moved with a skewed rotation"))
            }
            6 => {
                let wide = gripper::open(1.0e6);
                let infinite = gripper::open(f64::INFINITY);
                match (wide, infinite) {
                    (Err(a), Err(b)) => Err(failure("open", (a, b))),
                    other => Ok(Report::new(format!("opened: {other:?}"))),
                }
            }
            7 => {
                let leak = vec![7u8; 4 << 20];
                std::mem::forget(leak);
                Ok(Report::new("leaked 4 MiB"))
            }
            8 => Ok(Report::new("x".repeat(16 << 20))),
            9 => {
                world::set_attribute("SHELF-1", "scribbled", true)
                    .map_err(|e| failure("write", e))?;
                Ok(Report::new("wrote to SHELF-1"))
            }
            m => Err(StepFailure::new("mode", format!("no mode {m}"))),
        }
    }

    fn check_postconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        if mode(args) == 3 {
            panic!("deliberate panic in check-postconditions");
        }
        Ok(())
    }
}

export_skill!(Modes);
