//! The conformance suite. A plugin ships a `conformance.toml` next to it: cases, each a
//! scenario, optional set-up steps (skill calls as in a task file), one call of the
//! plugin's skill and the outcome expected — success, or a specific failure. The suite
//! runs every case on every robot profile it names, on a fresh simulated robot, and
//! compares. The format is documented in `docs/conformance.md`.

#![deny(missing_docs)]

mod error;
mod file;
mod run;

pub use error::ConformanceError;
pub use file::{Case, Check, Expect, Suite};
pub use run::{CaseResult, ROS2_PREFIX, Verdict, run_case};
