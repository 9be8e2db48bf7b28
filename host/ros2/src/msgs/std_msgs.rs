//! `std_msgs`: the header of stamped messages.
//!
//! Follows ros2/common_interfaces, branch `jazzy` (5.3.x): `std_msgs/msg/Header.msg`.

use serde::{Deserialize, Serialize};

use super::builtin::Time;
use super::ros_type;

/// `std_msgs/msg/Header`: when and in which frame a stamped message's data was taken.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Acquisition time of the data.
    pub stamp: Time,
    /// The coordinate frame the data is expressed in (a tf2 frame id).
    pub frame_id: String,
}

ros_type!("std_msgs"; Header);

impl Header {
    /// A header of `frame_id` stamped `stamp`.
    pub fn new(stamp: Time, frame_id: impl Into<String>) -> Header {
        Header {
            stamp,
            frame_id: frame_id.into(),
        }
    }
}
