//! Test skill `versioned`: its version is its crate's (1.0.0 or 2.0.0, two crates on
//! this one source), and it reports it, so a test can tell which version ran. It reads
//! the robot's info a few hundred times so that executions overlap with hot swaps.
//! Version 2 declares a precondition version 1 does not, which changes the planning
//! domain.

use skillhost_sdk::prelude::*;

#[derive(Default)]
struct Versioned;

const VERSION: &str = env!("CARGO_PKG_VERSION");

impl Skill for Versioned {
    fn describe() -> Descriptor {
        let d = Descriptor::new("versioned", VERSION, "Reports the version it runs as").param(
            "at",
            "location",
            "where the robot says it is",
        );
        // An effect no reference goal needs, so plans never use it; version 2 adds a
        // precondition, which changes the planning domain.
        let d = d.effects("(calibrated ?at)");
        if VERSION.starts_with('1') {
            d
        } else {
            d.preconditions("(robot-at ?at)")
        }
    }

    fn execute(&mut self, _args: &Args) -> Result<Report, StepFailure> {
        let mut n = 0;
        for _ in 0..300 {
            n += robot::info().capabilities.len();
        }
        Ok(Report::new(format!("version {VERSION}")).value("reads", n as f64))
    }
}

export_skill!(Versioned);
