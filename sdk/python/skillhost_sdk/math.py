"""Poses without dependencies: unit quaternions and translations (world frame, metres)."""

from wit_world.imports.types import Pose, Quat, Vec3


def rotate(q: Quat, v: Vec3) -> Vec3:
    """``v`` rotated by the unit quaternion ``q``."""
    # t = 2 q×v; v' = v + w t + q×t
    tx = 2 * (q.y * v.z - q.z * v.y)
    ty = 2 * (q.z * v.x - q.x * v.z)
    tz = 2 * (q.x * v.y - q.y * v.x)
    return Vec3(
        x=v.x + q.w * tx + (q.y * tz - q.z * ty),
        y=v.y + q.w * ty + (q.z * tx - q.x * tz),
        z=v.z + q.w * tz + (q.x * ty - q.y * tx),
    )


def offset(pose: Pose, x: float, y: float, z: float) -> Pose:
    """``pose`` moved by (x, y, z) in its own frame."""
    d = rotate(pose.orientation, Vec3(x=x, y=y, z=z))
    p = pose.position
    return Pose(position=Vec3(x=p.x + d.x, y=p.y + d.y, z=p.z + d.z), orientation=pose.orientation)


def distance(a: Vec3, b: Vec3) -> float:
    """Euclidean distance [m]."""
    return ((a.x - b.x) ** 2 + (a.y - b.y) ** 2 + (a.z - b.z) ** 2) ** 0.5


def grown(v: Vec3, by: float) -> Vec3:
    """Each side of an extent ``v`` plus ``by``."""
    return Vec3(x=v.x + by, y=v.y + by, z=v.z + by)
