//! `std_msgs`: the header of stamped messages, and a text.
//!
//! Follows ros2/common_interfaces, branch `jazzy` (5.3.x): `std_msgs/msg/Header.msg`,
//! `std_msgs/msg/String.msg`.

use serde::{Deserialize, Serialize};

use super::builtin::Time;
use super::ros_type;

/// `std_msgs/msg/Header`: when and in which frame a stamped message's data was taken.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Acquisition time of the data.
    pub stamp: Time,
    /// The coordinate frame the data is expressed in (a tf2 frame id).
    pub frame_id: std::string::String,
}

/// `std_msgs/msg/String`: a text.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct String {
    /// The text.
    pub data: std::string::String,
}

ros_type!("std_msgs"; Header, String);

impl Header {
    /// A header of `frame_id` stamped `stamp`.
    pub fn new(stamp: Time, frame_id: impl Into<std::string::String>) -> Header {
        Header {
            stamp,
            frame_id: frame_id.into(),
        }
    }
}
