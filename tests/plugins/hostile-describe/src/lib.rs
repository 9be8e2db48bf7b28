//! Panics in `describe`, the export the host calls at load time: the load must fail with
//! the panic message and nothing be registered.

use skillhost_sdk::prelude::*;

#[derive(Default)]
struct PanicAtLoad;

impl Skill for PanicAtLoad {
    fn describe() -> Descriptor {
        panic!("deliberate panic in describe");
    }

    fn execute(&mut self, _args: &Args) -> Result<Report, StepFailure> {
        Ok(Report::new("never loaded, never run"))
    }
}

export_skill!(PanicAtLoad);
