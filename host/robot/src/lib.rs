//! Robot primitives the skill host dispatches to.
//!
//! One trait per primitive family — [`Arm`], [`Gripper`], [`Base`], [`Perception`] —
//! and [`Robot`], which a concrete robot implements on top of all four plus
//! [`Robot::info`]. The WebAssembly host (`skillhost-runtime`) validates every number a
//! guest sends before it reaches these traits, so implementations may assume finite
//! values and unit quaternions.
//!
//! [`testbot::TestBot`] is a small robot that really moves state (arm, held item, base,
//! detections), used by the host's tests before the full simulator is in play.
//!
//! ```
//! use skillhost_robot::{testbot::TestBot, Gripper, Robot};
//! let mut bot = TestBot::new();
//! let status = bot.close(20.0).unwrap();
//! assert_eq!(status.state, skillhost_robot::GripState::NoPart);
//! assert_eq!(bot.info().profile, "testbot");
//! ```

#![deny(missing_docs)]

pub mod math;
pub mod primitives;
pub mod rig;
pub mod skeleton;
pub mod testbot;

pub use math::{Isometry, Point, Real, Rotation, Vector};
pub use primitives::*;
