//! Runs recorded as MCAP, with ROS 2 message schemas: a run opens in Foxglove, and in
//! the `ros2 bag` tools (rosbag2's MCAP storage).
//!
//! A [`Recorder`] owns one file. [`Recorded`] wraps the robot so that every command is
//! recorded with the robot's state before and after it; [`record_commits`] records the
//! world model's commits; the commands record their own events (steps, runs) with
//! [`Recorder::event`]. The topics and their types are in [`topics`].
//!
//! Stamps follow the robot's clock: a simulated robot's simulated time (a run replays at
//! the pace the robot would have moved, however fast it was simulated), a real robot's
//! wall time.

mod error;
mod journal;
mod robot;
mod schema;
mod writer;

pub use error::RecordError;
pub use journal::record_commits;
pub use robot::Recorded;
pub use schema::schema_text;
pub use writer::{Recorder, Summary, TimeBase, topics};
