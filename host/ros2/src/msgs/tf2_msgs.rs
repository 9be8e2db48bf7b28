//! `tf2_msgs`: the message on `/tf` and `/tf_static`.
//!
//! Follows ros2/geometry2, branch `jazzy` (0.36.x): `tf2_msgs/msg/TFMessage.msg`.

use serde::{Deserialize, Serialize};

use super::geometry_msgs::TransformStamped;
use super::ros_type;

/// `tf2_msgs/msg/TFMessage`: a batch of transforms, as tf2 broadcasters publish them.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TFMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}

ros_type!("tf2_msgs"; TFMessage);
