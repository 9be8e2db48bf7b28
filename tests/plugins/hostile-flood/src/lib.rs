//! Prints 8 MiB to stdout and stderr and logs 100 000 lines, then succeeds: the host
//! must cap what it keeps and say how much it dropped.

use skillhost_sdk::prelude::*;
use std::io::Write;

#[derive(Default)]
struct Flood;

impl Skill for Flood {
    fn describe() -> Descriptor {
        Descriptor::new(
            "hostile-flood",
            "0.1.0",
            "Floods stdout, stderr and the log",
        )
    }

    fn execute(&mut self, _args: &Args) -> Result<Report, StepFailure> {
        let line = [b'x'; 1023];
        let mut out = std::io::stdout();
        for _ in 0..4096 {
            out.write_all(&line).and_then(|_| out.write_all(b"\n")).ok();
        }
        for _ in 0..4096 {
            eprintln!("{}", "y".repeat(1023));
        }
        for i in 0..100_000 {
            log::info(&format!("flood line {i}"));
        }
        log::info(&"z".repeat(1 << 20));
        Ok(Report::new("flooded"))
    }
}

export_skill!(Flood);
