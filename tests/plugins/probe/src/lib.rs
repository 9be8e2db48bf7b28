//! The smallest useful skill: `execute` reads the gripper state once and reports it.
//! The runtime benchmark times one host→guest→host round trip with it.

use skillhost_sdk::prelude::*;

#[derive(Default)]
struct Probe;

impl Skill for Probe {
    fn describe() -> Descriptor {
        Descriptor::new("probe", "0.1.0", "Reads the gripper width once")
            .requires(Capability::Gripper)
    }

    fn execute(&mut self, _args: &Args) -> Result<Report, StepFailure> {
        let width = gripper::status().width;
        Ok(Report::new(format!("gripper width {width:.3} m")).value("width", width))
    }
}

export_skill!(Probe);
