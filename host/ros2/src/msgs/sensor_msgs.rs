//! `sensor_msgs`: joint states, camera calibration and images.
//!
//! Follows ros2/common_interfaces, branch `jazzy` (5.3.x): `sensor_msgs/msg/JointState.msg`,
//! `sensor_msgs/msg/CameraInfo.msg`, `sensor_msgs/msg/RegionOfInterest.msg`,
//! `sensor_msgs/msg/Image.msg`.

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

impl CameraInfo {
    /// An ideal pinhole camera of `width` × `height` pixels whose image spans the full
    /// fields of view `horizontal_fov` and `vertical_fov` [rad], centred, undistorted.
    pub fn pinhole(
        header: Header,
        width: u32,
        height: u32,
        horizontal_fov: f64,
        vertical_fov: f64,
    ) -> CameraInfo {
        let (cx, cy) = (width as f64 / 2.0, height as f64 / 2.0);
        let fx = cx / (horizontal_fov / 2.0).tan();
        let fy = cy / (vertical_fov / 2.0).tan();
        CameraInfo {
            header,
            height,
            width,
            distortion_model: "plumb_bob".into(),
            d: vec![0.0; 5],
            k: [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
            r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            p: [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
            binning_x: 0,
            binning_y: 0,
            roi: RegionOfInterest::default(),
        }
    }

    /// The full horizontal and vertical fields of view of the image [rad], from the
    /// intrinsics; `None` for an uncalibrated camera (a focal length of 0).
    pub fn fields_of_view(&self) -> Option<(f64, f64)> {
        let (fx, cx, fy, cy) = (self.k[0], self.k[2], self.k[4], self.k[5]);
        if !(fx > 0.0 && fy > 0.0) {
            return None;
        }
        let span = |c: f64, n: u32, f: f64| (c / f).atan() + ((n as f64 - c) / f).atan();
        Some((span(cx, self.width, fx), span(cy, self.height, fy)))
    }

    /// Where a point in the optical frame (z forward) falls in the image, in pixels
    /// (column, row, fractional); `None` behind the camera.
    pub fn project(&self, x: f64, y: f64, z: f64) -> Option<(f64, f64)> {
        (z > 0.0).then(|| (self.k[0] * x / z + self.k[2], self.k[4] * y / z + self.k[5]))
    }
}

/// `sensor_msgs/msg/Image`: an uncompressed image. A depth image (REP 118) has encoding
/// `32FC1`: one `f32` per pixel, the z-depth in metres along the optical axis, NaN where
/// nothing returned.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Image {
    /// Acquisition time; `frame_id` is the camera's optical frame (z forward, x right,
    /// y down).
    pub header: Header,
    /// Rows [px].
    pub height: u32,
    /// Columns [px].
    pub width: u32,
    /// Pixel encoding, e.g. `32FC1` (see `sensor_msgs/image_encodings.hpp`).
    pub encoding: String,
    /// 1 when the pixels' bytes are big-endian.
    pub is_bigendian: u8,
    /// Bytes per row.
    pub step: u32,
    /// The pixels, `step * height` bytes, row by row from the top left.
    pub data: Vec<u8>,
}

impl Image {
    /// The encoding of a depth image in metres.
    pub const DEPTH: &'static str = "32FC1";

    /// A `32FC1` little-endian image of `width` × `height` pixels, row by row.
    pub fn depth(header: Header, width: u32, height: u32, pixels: &[f32]) -> Image {
        Image {
            header,
            height,
            width,
            encoding: Image::DEPTH.into(),
            is_bigendian: 0,
            step: width * 4,
            data: pixels.iter().flat_map(|p| p.to_le_bytes()).collect(),
        }
    }

    /// The depth at column `u`, row `v` of a `32FC1` image [m], if the image is one and
    /// the pixel lies in it.
    pub fn depth_at(&self, u: u32, v: u32) -> Option<f32> {
        if self.encoding != Image::DEPTH || u >= self.width || v >= self.height {
            return None;
        }
        let at = v as usize * self.step as usize + u as usize * 4;
        let bytes: [u8; 4] = self.data.get(at..at + 4)?.try_into().ok()?;
        Some(if self.is_bigendian == 0 {
            f32::from_le_bytes(bytes)
        } else {
            f32::from_be_bytes(bytes)
        })
    }
}

ros_type!("sensor_msgs"; JointState, RegionOfInterest, CameraInfo, Image);
