//! The simulated factory world and the two robot profiles.
//!
//! `skillhost-sim` implements the host's robot traits (`skillhost_robot::Robot`) for a
//! PR2-like and a Little-Helper-like robot that differ the way the real ones did
//! (DESIGN.md §3), with geometry and limits from ROBOT-PROFILES.md. It does not depend
//! on wasmtime.

#![deny(missing_docs)]

mod error;
pub mod kinematics;
pub mod profile;

pub use error::{Error, Result};
pub use profile::Profile;
