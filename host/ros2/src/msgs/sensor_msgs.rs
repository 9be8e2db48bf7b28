//! `sensor_msgs`: joint states and camera calibration.
//!
//! Follows ros2/common_interfaces, branch `jazzy` (5.3.x): `sensor_msgs/msg/JointState.msg`,
//! `sensor_msgs/msg/CameraInfo.msg`, `sensor_msgs/msg/RegionOfInterest.msg`.

use serde::{Deserialize, Serialize};

use super::ros_type;
use super::std_msgs::Header;

/// `sensor_msgs/msg/JointState`: the state of a set of joints. The arrays are parallel
/// to `name`; any of `position`, `velocity`, `effort` may be empty when not measured.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    /// Stamp of the measurement.
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Positions [rad or m].
    pub position: Vec<f64>,
    /// Velocities [rad/s or m/s].
    pub velocity: Vec<f64>,
    /// Efforts [N·m or N].
    pub effort: Vec<f64>,
}

/// `sensor_msgs/msg/RegionOfInterest`: a rectangle of an image.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RegionOfInterest {
    /// Leftmost pixel of the region.
    pub x_offset: u32,
    /// Topmost pixel of the region.
    pub y_offset: u32,
    /// Height [px].
    pub height: u32,
    /// Width [px].
    pub width: u32,
    /// Whether a rectified image should be computed for the region.
    pub do_rectify: bool,
}

/// `sensor_msgs/msg/CameraInfo`: a camera's calibration and the image's geometry.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CameraInfo {
    /// Acquisition time; `frame_id` is the camera's optical frame.
    pub header: Header,
    /// Image height [px].
    pub height: u32,
    /// Image width [px].
    pub width: u32,
    /// The distortion model, e.g. `"plumb_bob"` (see `sensor_msgs/distortion_models.hpp`).
    pub distortion_model: String,
    /// Distortion parameters of the model (5 for `plumb_bob`: k1, k2, t1, t2, k3).
    pub d: Vec<f64>,
    /// Intrinsic matrix of the raw images, 3×3 row-major.
    pub k: [f64; 9],
    /// Rectification matrix (stereo), 3×3 row-major.
    pub r: [f64; 9],
    /// Projection matrix of the rectified images, 3×4 row-major.
    pub p: [f64; 12],
    /// Horizontal binning (0 or 1: none).
    pub binning_x: u32,
    /// Vertical binning (0 or 1: none).
    pub binning_y: u32,
    /// The region of the (binned) image the camera sends (all 0: the full image).
    pub roi: RegionOfInterest,
}

ros_type!("sensor_msgs"; JointState, RegionOfInterest, CameraInfo);
