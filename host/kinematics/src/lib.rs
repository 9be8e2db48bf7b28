//! Kinematics and motion planning for serial arms, shared by the simulator and the
//! robot backends that drive real arms (skillhost-ros2): nothing here knows whether the
//! arm is simulated.
//!
//! - [`chain`]: serial kinematic chains from URDF — forward kinematics, the geometric
//!   Jacobian, damped-least-squares inverse kinematics within joint limits;
//! - [`controller`]: what a blind arm's controller does with a tool pose — the
//!   solution that keeps the configuration, joint motions close to the line, linear
//!   motions with a load;
//! - [`rrt`]: RRT-Connect in joint space with shortcut smoothing, against any
//!   collision check the caller gives.

#![deny(missing_docs)]

pub mod chain;
pub mod controller;
pub mod rrt;

pub use chain::{Chain, Joint, JointKind};
