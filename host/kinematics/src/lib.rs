//! Kinematics and motion planning for serial arms, shared by the simulator and the
//! robot backends that drive real arms (skillhost-ros2): nothing here knows whether the
//! arm is simulated.
//!
//! - [`chain`]: serial kinematic chains from URDF — forward kinematics, the geometric
//!   Jacobian, damped-least-squares inverse kinematics within joint limits;
//! - [`rrt`]: RRT-Connect in joint space with shortcut smoothing, against any
//!   collision check the caller gives.

#![deny(missing_docs)]

pub mod chain;
pub mod rrt;

pub use chain::{Chain, Joint, JointKind};
