//! `control_msgs/action/PointHead` and what the camera then sees: the head turns the
//! camera towards the goal's point, the detector looks once, and its detections
//! (`vision_msgs/msg/Detection3DArray`, in the camera frame), the depth image
//! (`sensor_msgs/msg/Image`, `32FC1`) and the camera's calibration
//! (`sensor_msgs/msg/CameraInfo`) are published before the goal succeeds, so a client
//! that waits for the result finds them stamped after its goal. A real robot's detector
//! streams instead; the client's rule (the first reading stamped after the pointing) is
//! the same.

use crate::actions::{self, Handler};
use crate::state::{header, publisher};
use parking_lot::Mutex;
use ros2_client::action::GoalEndStatus;
use ros2_client::{Node, Publisher};
use skillhost_robot::{Base as _, Isometry, Point, Rotation, SensorView};
use skillhost_ros2::Interfaces;
use skillhost_ros2::convert::detection_msg;
use skillhost_ros2::msgs::control_msgs::{PointHeadAction, PointHeadGoal, PointHeadResult};
use skillhost_ros2::msgs::geometry_msgs::TransformStamped;
use skillhost_ros2::msgs::sensor_msgs::{CameraInfo, Image};
use skillhost_ros2::msgs::std_msgs::Header;
use skillhost_ros2::msgs::tf2_msgs::TFMessage;
use skillhost_ros2::msgs::vision_msgs::Detection3DArray;
use skillhost_ros2::node::NodeError;
use skillhost_sim::SimRobot;
use std::sync::Arc;

/// The depth image's size [px]: a depth stream's QQVGA mode, fine enough for what a
/// look's coverage samples.
pub(crate) const DEPTH_WIDTH: u32 = 80;
/// See [`DEPTH_WIDTH`].
pub(crate) const DEPTH_HEIGHT: u32 = 60;

/// Where the camera is, in the base frame: shared with the `/tf` loop.
pub(crate) type CameraPose = Arc<Mutex<Isometry>>;

/// The camera's pose in the base frame before any pointing: at its mount, looking at
/// the work surface in front.
pub(crate) fn initial_camera(robot: &SimRobot) -> Isometry {
    let mount = robot.profile().sensor.mount;
    let at = Point::new(mount[0], mount[1], mount[2]);
    let to = Point::from(skillhost_robot::DEFAULT_LOOK_AT) - at;
    let yaw = to.y.atan2(to.x);
    let pitch = (to.z / to.norm()).asin();
    Isometry::from_parts(
        at.coords.into(),
        Rotation::from_euler_angles(0.0, -pitch, yaw),
    )
}

struct Head {
    robot: Arc<Mutex<SimRobot>>,
    camera: CameraPose,
    interfaces: Interfaces,
    tf: Publisher<TFMessage>,
    detections: Publisher<Detection3DArray>,
    depth: Publisher<Image>,
    info: Publisher<CameraInfo>,
}

impl Head {
    /// The goal's target in the map frame, if its frame is the map's or the base's.
    fn target(&self, goal: &PointHeadGoal, base: &Isometry) -> Result<Point, String> {
        let p = goal.target.point;
        let p = Point::new(p.x, p.y, p.z);
        let f = &self.interfaces.frames;
        match goal.target.header.frame_id.as_str() {
            "" => Ok(p),
            name if name == f.map => Ok(p),
            name if name == f.base => Ok(base * p),
            other => Err(format!(
                "target frame `{other}`: this head takes `{}` or `{}`",
                f.map, f.base
            )),
        }
    }

    /// Publishes what one look saw.
    fn publish(&self, robot: &SimRobot, view: &SensorView, seen: &[skillhost_robot::Detection]) {
        let f = &self.interfaces.frames;
        let in_camera = view.pose.inverse();
        let now = header(&f.camera);
        let detections = seen
            .iter()
            .map(|d| detection_msg(d, in_camera * d.pose, now.clone()))
            .collect();
        let optical = Header {
            frame_id: f.camera_optical(),
            ..now.clone()
        };
        let pixels = robot.depth_image(view, DEPTH_WIDTH as usize, DEPTH_HEIGHT as usize);
        let _ = self.detections.publish(Detection3DArray {
            header: now,
            detections,
        });
        let _ = self.info.publish(CameraInfo::pinhole(
            optical.clone(),
            DEPTH_WIDTH,
            DEPTH_HEIGHT,
            view.horizontal_fov,
            view.vertical_fov,
        ));
        let _ = self
            .depth
            .publish(Image::depth(optical, DEPTH_WIDTH, DEPTH_HEIGHT, &pixels));
    }
}

impl Handler<PointHeadGoal, PointHeadResult> for Head {
    fn check(&self, goal: &PointHeadGoal) -> Result<(), String> {
        let p = goal.target.point;
        if ![p.x, p.y, p.z].iter().all(|v| v.is_finite()) {
            return Err("the target must be a finite point".into());
        }
        let base = self.robot.lock().base_pose();
        self.target(goal, &base).map(|_| ())
    }

    fn execute(&self, goal: PointHeadGoal) -> (GoalEndStatus, PointHeadResult) {
        let mut robot = self.robot.lock();
        let base = robot.base_pose();
        let Ok(target) = self.target(&goal, &base) else {
            return (GoalEndStatus::Aborted, PointHeadResult::default());
        };
        let Ok(look) = robot.look_towards(Some(&target)) else {
            return (GoalEndStatus::Aborted, PointHeadResult::default());
        };
        let camera = base.inverse() * look.view.pose;
        *self.camera.lock() = camera;
        // The camera's new pose first, so that the readings' frame is known when they
        // arrive.
        let f = &self.interfaces.frames;
        let _ = self.tf.publish(TFMessage {
            transforms: vec![TransformStamped {
                header: header(&f.base),
                child_frame_id: f.camera.clone(),
                transform: camera.into(),
            }],
        });
        self.publish(&robot, &look.view, &look.detections);
        (GoalEndStatus::Succeeded, PointHeadResult::default())
    }
}

/// Serves the head and the camera's readings on `node`.
pub(crate) fn start(
    node: &mut Node,
    robot: &Arc<Mutex<SimRobot>>,
    interfaces: &Interfaces,
    camera: &CameraPose,
    published: &crate::state::PublishNow,
) -> Result<(), NodeError> {
    let head = Head {
        robot: robot.clone(),
        camera: camera.clone(),
        interfaces: interfaces.clone(),
        tf: publisher(node, &interfaces.tf, 100)?,
        detections: publisher(node, &interfaces.detections, 10)?,
        depth: publisher(node, &interfaces.depth_image, 2)?,
        info: publisher(node, &interfaces.camera_info, 10)?,
    };
    actions::serve::<PointHeadAction, _>(node, &interfaces.point_head, interfaces, published, head)
}
