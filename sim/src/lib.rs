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
//! - [`kinematics::Chain`] (from `skillhost-kinematics`): forward and inverse kinematics
//!   within joint limits.

#![deny(missing_docs)]

pub mod collision;
pub mod disturbance;
mod error;
pub mod events;
pub mod faults;
pub mod instructor;
pub mod navigation;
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
/// The arm's kinematics, shared with the backends for real robots.
pub use skillhost_kinematics::chain as kinematics;
/// Motion planning in joint space, shared likewise.
pub use skillhost_kinematics::rrt as planner;
pub use world::World;
