//! Loops forever in `execute`: the host's time budget must stop it.

use skillhost_sdk::prelude::*;

#[derive(Default)]
struct Loop;

impl Skill for Loop {
    fn describe() -> Descriptor {
        Descriptor::new("hostile-loop", "0.1.0", "Never returns from execute")
    }

    fn execute(&mut self, _args: &Args) -> Result<Report, StepFailure> {
        let mut n: u64 = 0;
        loop {
            n = std::hint::black_box(n.wrapping_add(1));
        }
    }
}

export_skill!(Loop);
