//! Geometry types (nalgebra, f64) and the poses skills compute most.

/// A 3-D vector [m].
pub type Vector = nalgebra::Vector3<f64>;
/// A 3-D point [m].
pub type Point = nalgebra::Point3<f64>;
/// A rigid transform.
pub type Isometry = nalgebra::Isometry3<f64>;
/// A pose in the world frame.
pub type Pose = Isometry;
/// A rotation.
pub type Rotation = nalgebra::UnitQuaternion<f64>;

/// The tool orientation pointing straight down (tool x → world −z), fingers closing
/// along world y, turned by `yaw` about world z.
pub fn top_down(yaw: f64) -> Rotation {
    Rotation::from_axis_angle(&Vector::z_axis(), yaw)
        * Rotation::from_axis_angle(&Vector::y_axis(), std::f64::consts::FRAC_PI_2)
}

/// Yaw of a pose about world z [rad].
pub fn yaw(pose: &Pose) -> f64 {
    pose.rotation.euler_angles().2
}

/// `pose` moved by `offset` in the world frame.
pub fn shifted(pose: &Pose, offset: Vector) -> Pose {
    Isometry::from_parts((pose.translation.vector + offset).into(), pose.rotation)
}

/// Distance between the origins of two poses [m].
pub fn distance(a: &Pose, b: &Pose) -> f64 {
    (a.translation.vector - b.translation.vector).norm()
}
