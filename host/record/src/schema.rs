//! The ROS 2 message definitions a recording's schemas carry (MCAP schema encoding
//! `ros2msg`): each type's `.msg` text followed by every type it uses, each after a line
//! of 80 `=` and `MSG: package/Type` — the concatenation rosbag2 writes, which Foxglove and
//! the `mcap` readers decode CDR with.
//!
//! The texts are the fields of the Jazzy `.msg` files (comments and default values left
//! out), the same layouts as `skillhost_ros2::msgs`.

/// Every definition a recording needs, by `package/Type` (the form `.msg` files refer to
/// other types by).
const DEFINITIONS: &[(&str, &str)] = &[
    ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"),
    (
        "std_msgs/Header",
        "builtin_interfaces/Time stamp\nstring frame_id\n",
    ),
    ("std_msgs/String", "string data\n"),
    (
        "sensor_msgs/JointState",
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n\
         float64[] effort\n",
    ),
    ("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"),
    ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"),
    (
        "geometry_msgs/Quaternion",
        "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
    ),
    (
        "geometry_msgs/Pose",
        "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
    ),
    (
        "geometry_msgs/PoseStamped",
        "std_msgs/Header header\ngeometry_msgs/Pose pose\n",
    ),
    (
        "geometry_msgs/PoseWithCovariance",
        "geometry_msgs/Pose pose\nfloat64[36] covariance\n",
    ),
    (
        "geometry_msgs/Transform",
        "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
    ),
    (
        "geometry_msgs/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
    ),
    (
        "tf2_msgs/TFMessage",
        "geometry_msgs/TransformStamped[] transforms\n",
    ),
    (
        "vision_msgs/ObjectHypothesis",
        "string class_id\nfloat64 score\n",
    ),
    (
        "vision_msgs/ObjectHypothesisWithPose",
        "vision_msgs/ObjectHypothesis hypothesis\ngeometry_msgs/PoseWithCovariance pose\n",
    ),
    (
        "vision_msgs/BoundingBox3D",
        "geometry_msgs/Pose center\ngeometry_msgs/Vector3 size\n",
    ),
    (
        "vision_msgs/Detection3D",
        "std_msgs/Header header\nvision_msgs/ObjectHypothesisWithPose[] results\n\
         vision_msgs/BoundingBox3D bbox\nstring id\n",
    ),
    (
        "vision_msgs/Detection3DArray",
        "std_msgs/Header header\nvision_msgs/Detection3D[] detections\n",
    ),
];

/// The `.msg` text of `name` (`package/Type`), if it is one of [`DEFINITIONS`].
fn definition(name: &str) -> Option<&'static str> {
    DEFINITIONS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

/// The types a definition's fields use (`package/Type`, array brackets dropped).
fn uses(text: &str) -> impl Iterator<Item = &str> {
    text.lines()
        .filter_map(|line| line.split_whitespace().next())
        .map(|ty| ty.split('[').next().unwrap_or(ty))
        .filter(|ty| ty.contains('/'))
}

/// The schema data of the message type `package/msg/Type`: its definition, then every
/// type it uses, each once, in the order first met.
///
/// # Panics
/// When the type or one it uses has no definition here: a programming error the tests
/// catch (every recorded type is listed).
pub fn schema_text(full_name: &str) -> String {
    let name = full_name.replace("/msg/", "/");
    let root = definition(&name).unwrap_or_else(|| panic!("no definition of {full_name}"));
    let mut text = root.to_string();
    let mut done = vec![name];
    let mut todo: Vec<String> = uses(root).map(String::from).collect();
    while !todo.is_empty() {
        let next = todo.remove(0);
        if done.contains(&next) {
            continue;
        }
        let body = definition(&next).unwrap_or_else(|| panic!("no definition of {next}"));
        text.push_str(&"=".repeat(80));
        text.push_str(&format!("\nMSG: {next}\n{body}"));
        todo.extend(uses(body).map(String::from));
        done.push(next);
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_used_type_is_defined() {
        for (name, text) in DEFINITIONS {
            for used in uses(text) {
                assert!(definition(used).is_some(), "{name} uses undefined {used}");
            }
        }
    }

    #[test]
    fn a_schema_lists_each_dependency_once_after_its_root() {
        let s = schema_text("tf2_msgs/msg/TFMessage");
        assert!(s.starts_with("geometry_msgs/TransformStamped[] transforms\n"));
        for dep in [
            "geometry_msgs/TransformStamped",
            "std_msgs/Header",
            "builtin_interfaces/Time",
            "geometry_msgs/Transform",
            "geometry_msgs/Vector3",
            "geometry_msgs/Quaternion",
        ] {
            assert_eq!(
                s.matches(&format!("MSG: {dep}\n")).count(),
                1,
                "{dep} in\n{s}"
            );
        }
        assert!(!s.contains("MSG: geometry_msgs/Point\n"));
    }
}
