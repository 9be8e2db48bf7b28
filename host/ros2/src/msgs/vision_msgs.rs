//! `vision_msgs`: 3-D detections.
//!
//! Follows ros-perception/vision_msgs, branch `ros2` (4.1.1, the version in Jazzy):
//! `vision_msgs/msg/{Detection3DArray, Detection3D, ObjectHypothesisWithPose,
//! ObjectHypothesis, BoundingBox3D}.msg` (tags 3.0.2 and 4.0.0 have the same fields, under
//! `msg/`). Classes are named by a string `class_id`, not ROS 1's `int64 id`.

use serde::{Deserialize, Serialize};

use super::geometry_msgs::{Pose, PoseWithCovariance, Vector3};
use super::ros_type;
use super::std_msgs::Header;

/// `vision_msgs/msg/Detection3DArray`: the detections of one sensor reading.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Detection3DArray {
    /// Stamp and frame of the reading.
    pub header: Header,
    /// The detections.
    pub detections: Vec<Detection3D>,
}

/// `vision_msgs/msg/Detection3D`: one detected object: what it may be and where.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Detection3D {
    /// Stamp and frame of the detection.
    pub header: Header,
    /// Class hypotheses, each with a pose.
    pub results: Vec<ObjectHypothesisWithPose>,
    /// The object's bounding box, in `header.frame_id`.
    pub bbox: BoundingBox3D,
    /// An id for tracking the object across detections (may be empty).
    pub id: String,
}

/// `vision_msgs/msg/ObjectHypothesisWithPose`: a class hypothesis and the object's pose
/// under it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ObjectHypothesisWithPose {
    /// The class and its score.
    pub hypothesis: ObjectHypothesis,
    /// The object's pose under this hypothesis.
    pub pose: PoseWithCovariance,
}

/// `vision_msgs/msg/ObjectHypothesis`: a class and how likely the object is of it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ObjectHypothesis {
    /// The class.
    pub class_id: String,
    /// The score, typically a probability in `[0, 1]`.
    pub score: f64,
}

/// `vision_msgs/msg/BoundingBox3D`: an oriented box.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct BoundingBox3D {
    /// The box's centre and orientation.
    pub center: Pose,
    /// The box's extents along its own axes [m].
    pub size: Vector3,
}

ros_type!("vision_msgs";
    Detection3DArray, Detection3D, ObjectHypothesisWithPose, ObjectHypothesis, BoundingBox3D,
);
