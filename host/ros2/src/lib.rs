//! skillhost on ROS 2 robots: the standard ROS 2 (Jazzy) message and action types as
//! plain serde structs, ready to publish, subscribe, serve and call
//! through [`ros2_client`] (a pure-Rust ROS 2 client on RustDDS; nothing here needs a
//! ROS installation), and the conversions between their geometry and the host's
//! [`skillhost_robot::math`] types, and the backend that drives a robot over them.
//!
//! - [`msgs`]: one module per ROS package (`std_msgs`, `geometry_msgs`, `sensor_msgs`,
//!   `tf2_msgs`, `nav_msgs`, `trajectory_msgs`, `control_msgs`, `nav2_msgs`,
//!   `vision_msgs`, and `builtin_interfaces` as [`msgs::builtin`]); every message names
//!   itself through [`msgs::RosType`], every action through [`msgs::RosAction`];
//! - [`interfaces`]: which topic, action and frame each primitive uses (a robot
//!   profile's `[ros2]` table);
//! - [`node`]: nodes, names and ROS 2's default QoS profiles;
//! - [`profile`]: a robot profile as the backend reads it (its `[ros2]` table);
//! - [`robot`]: [`Ros2Robot`], skillhost's primitives over those interfaces;
//! - [`convert`]: [`skillhost_robot::Isometry`] ↔ `Pose` / `Transform`, `Vector` ↔
//!   `Vector3`, `Point` ↔ `Point`, time stamps ↔ seconds and ROS time.
//!
//! **Wire compatibility.** ROS 2 over DDS sends messages as plain CDR (XCDR1): fields in
//! declaration order, each primitive aligned to its own size (counted from the start of
//! the payload), strings as a length with the terminating NUL, sequences as a count then
//! the elements, fixed arrays as the bare elements. CDR carries **no field names and no
//! types**, so a struct here matches its ROS counterpart only if it lists exactly the
//! same fields, of the same types, **in the same order as the `.msg` / `.action`
//! file**. Every struct therefore follows its upstream definition field for field (each
//! module names the file and branch it follows); do not reorder, add or drop fields.
//! Constants in a `.msg` are not on the wire and appear here as associated `const`s.

#![deny(missing_docs)]

pub mod convert;
pub mod interfaces;
pub mod msgs;
pub mod node;
pub mod profile;
pub mod robot;

pub use convert::ConvertError;
pub use interfaces::{Frames, InterfaceError, Interfaces, ServiceMapping, UrdfSource};
pub use msgs::{RosAction, RosType};
pub use node::NodeError;
pub use profile::{ProfileError, Ros2Profile};
pub use robot::{ConnectError, Ros2Robot, Timeouts};
