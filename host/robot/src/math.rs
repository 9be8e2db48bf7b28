//! The one place the nalgebra choice lives: aliases used across the host.

/// Scalar type of all geometry [m], [rad].
pub type Real = f64;
/// A 3-D vector.
pub type Vector = nalgebra::Vector3<Real>;
/// A 3-D point.
pub type Point = nalgebra::Point3<Real>;
/// A rigid transform (rotation + translation).
pub type Isometry = nalgebra::Isometry3<Real>;
/// A unit quaternion.
pub type Rotation = nalgebra::UnitQuaternion<Real>;

/// Yaw (rotation about world z) of a pose [rad].
pub fn yaw(pose: &Isometry) -> Real {
    pose.rotation.euler_angles().2
}

/// A planar pose at height 0 from x, y [m] and yaw [rad].
pub fn planar(x: Real, y: Real, yaw: Real) -> Isometry {
    Isometry::new(Vector::new(x, y, 0.0), Vector::z() * yaw)
}
