//! Which topic, action and frame each primitive uses: a robot profile's `[ros2]` table
//! (every field optional; the defaults are what a ros2_control arm, a gripper
//! controller and Nav2 offer out of the box).

use serde::{Deserialize, Serialize};

/// How requests and replies of services (and so of actions) are matched on the wire.
/// A ROS 2 process speaks one, the one of its middleware.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ServiceMapping {
    /// The request's sample identity in the DDS inline QoS, as `rmw_fastrtps` (ROS 2's
    /// default middleware) and the DDS-RPC standard's "enhanced" mapping do.
    #[default]
    Enhanced,
    /// A 16-byte header (client GUID, sequence number) at the start of the payload, as
    /// `rmw_cyclonedds` does.
    Cyclone,
}

impl From<ServiceMapping> for ros2_client::ServiceMapping {
    fn from(m: ServiceMapping) -> Self {
        match m {
            ServiceMapping::Enhanced => ros2_client::ServiceMapping::Enhanced,
            ServiceMapping::Cyclone => ros2_client::ServiceMapping::Cyclone,
        }
    }
}

/// Where the backend takes the robot's URDF from (the arm's kinematic chain).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum UrdfSource {
    /// The profile's `urdf` file.
    #[default]
    File,
    /// The robot's own description on [`Interfaces::robot_description`], as
    /// `robot_state_publisher` publishes it: what the robot says it is wins over a
    /// file that may be out of date.
    Topic,
}

/// The coordinate frames (tf2 names).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default, rename_all = "kebab-case")]
pub struct Frames {
    /// The fixed world frame poses are given in (Nav2's global frame).
    pub map: String,
    /// The mobile base.
    pub base: String,
    /// The tool (the gripper's centre point).
    pub tool: String,
    /// The camera, looking along +x (its optical frame, z forward, is the depth image's
    /// `frame_id`).
    pub camera: String,
}

impl Frames {
    /// The camera's optical frame (z forward, x right, y down; REP 103): the camera's
    /// name with `_optical`.
    pub fn camera_optical(&self) -> String {
        format!("{}_optical", self.camera)
    }
}

impl Default for Frames {
    fn default() -> Self {
        Frames {
            map: "map".into(),
            base: "base_link".into(),
            tool: "tool0".into(),
            camera: "camera_link".into(),
        }
    }
}

/// Which names each primitive uses, all absolute (`/joint_states`); see the module docs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default, rename_all = "kebab-case")]
pub struct Interfaces {
    /// The DDS domain (`ROS_DOMAIN_ID`), 0 to 232.
    pub domain_id: u16,
    /// How service and action requests are matched to replies.
    pub service_mapping: ServiceMapping,
    /// `sensor_msgs/msg/JointState`: the arm's joints, and the gripper's.
    pub joint_states: String,
    /// The gripper's joint in the joint states: its position is the gap between the
    /// fingers [m]. A gripper that closes further while it should be holding has lost
    /// its part.
    pub gripper_joint: String,
    /// `tf2_msgs/msg/TFMessage`: moving frames.
    pub tf: String,
    /// `tf2_msgs/msg/TFMessage`: fixed frames (transient local).
    pub tf_static: String,
    /// `control_msgs/action/FollowJointTrajectory`: the arm's trajectory controller.
    pub follow_joint_trajectory: String,
    /// `control_msgs/action/GripperCommand`: the gripper's controller.
    pub gripper_command: String,
    /// `nav2_msgs/action/NavigateToPose`: the navigation stack.
    pub navigate_to_pose: String,
    /// `nav_msgs/msg/Odometry`: the base's pose and velocity in the map frame.
    pub odometry: String,
    /// `geometry_msgs/msg/Twist`: velocity commands for the base (follow-me).
    pub cmd_vel: String,
    /// `control_msgs/action/PointHead`: turns the camera towards what is to be seen.
    pub point_head: String,
    /// `vision_msgs/msg/Detection3DArray`: the detector's output (class id = the kind,
    /// detection id = the label: a code's payload or a model's name).
    pub detections: String,
    /// `sensor_msgs/msg/CameraInfo`: the depth camera's image geometry (the field of
    /// view).
    pub camera_info: String,
    /// `sensor_msgs/msg/Image`, encoding `32FC1`: the depth camera's image, which says
    /// what a look could not see (occlusion).
    pub depth_image: String,
    /// `std_msgs/msg/String` (transient local): the robot's URDF, as
    /// `robot_state_publisher` publishes it.
    pub robot_description: String,
    /// Whether the arm's chain comes from the profile's file or from
    /// [`Interfaces::robot_description`].
    pub urdf_source: UrdfSource,
    /// The frames.
    pub frames: Frames,
}

impl Default for Interfaces {
    fn default() -> Self {
        Interfaces {
            domain_id: 0,
            service_mapping: ServiceMapping::default(),
            joint_states: "/joint_states".into(),
            gripper_joint: skillhost_robot::GRIPPER_JOINT.into(),
            tf: "/tf".into(),
            tf_static: "/tf_static".into(),
            follow_joint_trajectory: "/arm_controller/follow_joint_trajectory".into(),
            gripper_command: "/gripper_controller/gripper_cmd".into(),
            navigate_to_pose: "/navigate_to_pose".into(),
            odometry: "/odom".into(),
            cmd_vel: "/cmd_vel".into(),
            point_head: "/head_controller/point_head".into(),
            detections: "/detections".into(),
            camera_info: "/camera/depth/camera_info".into(),
            depth_image: "/camera/depth/image_raw".into(),
            robot_description: "/robot_description".into(),
            urdf_source: UrdfSource::File,
            frames: Frames::default(),
        }
    }
}

/// A name in an [`Interfaces`] that ROS 2 would not accept.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("[ros2] {field} = {value:?}: {reason}")]
pub struct InterfaceError {
    /// The field.
    pub field: &'static str,
    /// Its value.
    pub value: String,
    /// What is wrong.
    pub reason: String,
}

impl Interfaces {
    /// Every topic and action name with its field, for checks and messages.
    pub fn names(&self) -> [(&'static str, &str); 13] {
        [
            ("joint-states", &self.joint_states),
            ("tf", &self.tf),
            ("tf-static", &self.tf_static),
            ("follow-joint-trajectory", &self.follow_joint_trajectory),
            ("gripper-command", &self.gripper_command),
            ("navigate-to-pose", &self.navigate_to_pose),
            ("odometry", &self.odometry),
            ("cmd-vel", &self.cmd_vel),
            ("point-head", &self.point_head),
            ("detections", &self.detections),
            ("camera-info", &self.camera_info),
            ("depth-image", &self.depth_image),
            ("robot-description", &self.robot_description),
        ]
    }

    /// The same interfaces under the namespace `ns` (absolute, e.g. `/cell_1`): every
    /// topic and action name prefixed with it, the frames unchanged — so that several
    /// robots share one DDS domain.
    pub fn namespaced(&self, ns: &str) -> Interfaces {
        let ns = ns.trim_end_matches('/');
        let put = |name: &str| format!("{ns}{name}");
        Interfaces {
            joint_states: put(&self.joint_states),
            tf: put(&self.tf),
            tf_static: put(&self.tf_static),
            follow_joint_trajectory: put(&self.follow_joint_trajectory),
            gripper_command: put(&self.gripper_command),
            navigate_to_pose: put(&self.navigate_to_pose),
            odometry: put(&self.odometry),
            cmd_vel: put(&self.cmd_vel),
            point_head: put(&self.point_head),
            detections: put(&self.detections),
            camera_info: put(&self.camera_info),
            depth_image: put(&self.depth_image),
            robot_description: put(&self.robot_description),
            ..self.clone()
        }
    }

    /// Checks every name (absolute, ROS 2 name rules) and the domain id.
    pub fn check(&self) -> Result<(), InterfaceError> {
        if self.domain_id > 232 {
            return Err(InterfaceError {
                field: "domain-id",
                value: self.domain_id.to_string(),
                reason: "a DDS domain id is 0 to 232".into(),
            });
        }
        for (field, value) in self.names() {
            crate::node::name(value).map_err(|reason| InterfaceError {
                field,
                value: value.to_string(),
                reason,
            })?;
        }
        Ok(())
    }
}
