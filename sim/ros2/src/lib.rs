//! The simulated robot served as a ROS 2 robot (`skillhost sim ros2`): behind the
//! standard interfaces a real robot offers, so that skillhost's ROS 2 backend — or any
//! ROS 2 node — drives it over DDS only.
//!
//! | interface | type | what the simulator does |
//! |---|---|---|
//! | `/joint_states` | `sensor_msgs/msg/JointState` | the arm's joints and the gripper's gap (`gripper_finger_joint`), 50 Hz and at once after each result |
//! | `/tf` | `tf2_msgs/msg/TFMessage` | `map → base_link` (where the robot believes it is) and `base_link → tool0`, 50 Hz |
//! | `/odom` | `nav_msgs/msg/Odometry` | the base's believed pose in `map` and its velocity, 50 Hz |
//! | `/arm_controller/follow_joint_trajectory` | `control_msgs/action/FollowJointTrajectory` | moves the arm through the waypoints in joint space, stopping at the first collision ([`SimRobot::follow_joint_trajectory`]) |
//! | `/gripper_controller/gripper_cmd` | `control_msgs/action/GripperCommand` | opens to the position, or closes with the effort when the position is narrower than the fingers are |
//! | `/navigate_to_pose` | `nav2_msgs/action/NavigateToPose` | plans and drives to the pose, as the simulator's base does |
//! | `/cmd_vel` | `geometry_msgs/msg/Twist` | velocity control, held for 0.5 s after each command (a base controller's watchdog) |
//! | `/head_controller/point_head` | `control_msgs/action/PointHead` | turns the camera towards the point (in `map` or `base_link`), looks once, and publishes the three readings below before the goal succeeds |
//! | `/detections` | `vision_msgs/msg/Detection3DArray` | what the look detected, in `camera_link`: class id = kind, id = label (a code's payload, a model's name) |
//! | `/camera/depth/image_raw` | `sensor_msgs/msg/Image` | the look's depth image, `32FC1`, 160 × 120, in `camera_link_optical`: the fixtures (which hide what lies behind them) |
//! | `/camera/depth/camera_info` | `sensor_msgs/msg/CameraInfo` | the depth image's pinhole geometry: the camera's fields of view |
//! | `/tf` (more) | | `base_link → camera_link`, where the head last pointed the camera |
//! | `/tf_static` | `tf2_msgs/msg/TFMessage` | `camera_link → camera_link_optical` (REP 103), latched |
//! | `/skillhost_sim/truth` | `std_msgs/msg/String` | the simulator's ground truth as JSON, latched, on every change ([`fetch_truth`]): what no real robot can say, so that runs over DDS are judged by it |
//!
//! The names and frames are the [`Interfaces`] defaults, or a profile's `[ros2]` table.
//! Actions are not cancellable (the simulator's motions are atomic): a cancel request
//! is answered with no goal cancelling, and the goal ends as it would have.

#![deny(missing_docs)]

mod actions;
mod arm;
mod base;
mod gripper;
mod head;
mod over_dds;
mod state;
mod truth;

use parking_lot::Mutex;
use skillhost_ros2::Interfaces;
use skillhost_ros2::node::{self, NodeError};
use skillhost_sim::SimRobot;
use std::sync::Arc;

pub use over_dds::{OverDds, OverDdsError};
pub use truth::{TRUTH_TOPIC, TruthError, fetch_truth};

/// The simulator served on ROS 2; stops when dropped.
pub struct SimServer {
    robot: Arc<Mutex<SimRobot>>,
    runtime: Option<tokio::runtime::Runtime>,
    interfaces: Interfaces,
    published: state::PublishNow,
}

/// Why the simulator could not be served.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ServeError {
    /// A name in the interfaces, or the node.
    #[error(transparent)]
    Node(#[from] NodeError),
    /// The interfaces do not check.
    #[error(transparent)]
    Interfaces(#[from] skillhost_ros2::InterfaceError),
    /// The async runtime could not start.
    #[error("starting the runtime: {0}")]
    Runtime(#[from] std::io::Error),
}

impl SimServer {
    /// Serves `robot` behind `interfaces` on a node named `skillhost_sim`.
    pub fn start(robot: SimRobot, interfaces: Interfaces) -> Result<SimServer, ServeError> {
        SimServer::serve(Arc::new(Mutex::new(robot)), interfaces, "")
    }

    /// Serves the shared `robot` behind `interfaces` under the namespace `namespace`
    /// (`""`: none; else absolute, e.g. `/case_7`: every name of the interfaces and the
    /// truth topic prefixed with it, so that several simulators share a DDS domain).
    pub fn serve(
        robot: Arc<Mutex<SimRobot>>,
        interfaces: Interfaces,
        namespace: &str,
    ) -> Result<SimServer, ServeError> {
        let interfaces = interfaces.namespaced(namespace);
        interfaces.check()?;
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .thread_name("sim-ros2")
            .enable_all()
            .build()?;
        let mut node = node::node(interfaces.domain_id, "skillhost_sim")?;
        let _enter = runtime.enter();
        let camera = Arc::new(Mutex::new(head::initial_camera(&robot.lock())));
        let published = state::PublishNow::default();
        state::start(&mut node, &robot, &interfaces, &camera, &published)?;
        head::start(&mut node, &robot, &interfaces, &camera, &published)?;
        truth::start(&mut node, &robot, namespace)?;
        arm::start(&mut node, &robot, &interfaces, &published)?;
        gripper::start(&mut node, &robot, &interfaces, &published)?;
        base::start(&mut node, &robot, &interfaces, &published)?;
        let spinner = node.spinner().map_err(|e| NodeError::Create {
            what: "the node's spinner".into(),
            reason: format!("{e:?}"),
        })?;
        runtime.spawn(async move {
            // The node lives as long as its spinner: the runtime's drop ends both.
            let _node = node;
            let _ = spinner.spin().await;
        });
        drop(_enter);
        Ok(SimServer {
            robot,
            runtime: Some(runtime),
            interfaces,
            published,
        })
    }

    /// The simulated robot (its truth, for tests and `GET /truth`).
    pub fn robot(&self) -> Arc<Mutex<SimRobot>> {
        self.robot.clone()
    }

    /// Publishes the robot's state at once, besides the 50 Hz (after the robot was
    /// changed under the server).
    pub fn publish_state_now(&self) {
        self.published.now();
    }

    /// The interfaces served.
    pub fn interfaces(&self) -> &Interfaces {
        &self.interfaces
    }
}

impl Drop for SimServer {
    fn drop(&mut self) {
        if let Some(rt) = self.runtime.take() {
            rt.shutdown_timeout(std::time::Duration::from_secs(1));
        }
    }
}

/// A [`NodeError::Create`] for `what`.
pub(crate) fn create_error(what: &str, e: impl std::fmt::Debug) -> NodeError {
    NodeError::Create {
        what: what.into(),
        reason: format!("{e:?}"),
    }
}
