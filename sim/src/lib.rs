//! The simulated factory world and the two robot profiles.
//!
//! `skillhost-sim` implements the host's robot traits (`skillhost_robot::Robot`) for a
//! PR2-like and a Little-Helper-like robot that differ the way the real ones did,
//! with geometry and limits from sim/profiles/. It does not depend
//! on wasmtime.
//!
//! - [`Scenario`]: a factory layout from a TOML file (shipped: `logistics`,
//!   `rotor-caps`), giving the ground truth [`World`] and the robot's initial world model.
//! - [`Profile`]: a robot profile from a TOML file plus a URDF for the arm.
//! - [`kinematics::Chain`]: forward and inverse kinematics within joint limits.

#![deny(missing_docs)]

pub mod collision;
pub mod disturbance;
mod error;
pub mod events;
pub mod faults;
pub mod instructor;
pub mod kinematics;
pub mod navigation;
pub mod planner;
pub mod profile;
pub mod render;
pub mod rig;
pub mod robot;
pub mod scenario;
pub mod world;

pub use error::{Error, Result};
pub use faults::Faults;
pub use profile::Profile;
pub use rig::SimRig;
pub use robot::SimRobot;
pub use scenario::Scenario;
pub use world::World;
