//! Allocates without bound in `execute`: the host's memory limit must stop it.

use skillhost_sdk::prelude::*;

#[derive(Default)]
struct Alloc;

impl Skill for Alloc {
    fn describe() -> Descriptor {
        Descriptor::new(
            "hostile-alloc",
            "0.1.0",
            "Allocates memory until something stops it",
        )
    }

    fn execute(&mut self, _args: &Args) -> Result<Report, StepFailure> {
        let mut hoard: Vec<Vec<u8>> = Vec::new();
        loop {
            hoard.push(std::hint::black_box(vec![0xa5; 1 << 20]));
        }
    }
}

export_skill!(Alloc);
