//! What the robot reports continuously: joint states, the moving frames on `/tf` and
//! the base's odometry, 50 times a second; and its fixed frame on `/tf_static` (the
//! camera's optical frame), once, latched.

use crate::create_error;
use parking_lot::Mutex;
use ros2_client::Node;
use skillhost_robot::{Base, Isometry};
use skillhost_ros2::Interfaces;
use skillhost_ros2::msgs::RosType;
use skillhost_ros2::msgs::builtin::Time;
use skillhost_ros2::msgs::geometry_msgs::{
    PoseWithCovariance, TransformStamped, Twist, TwistWithCovariance, Vector3,
};
use skillhost_ros2::msgs::nav_msgs::Odometry;
use skillhost_ros2::msgs::sensor_msgs::JointState;
use skillhost_ros2::msgs::std_msgs::Header;
use skillhost_ros2::msgs::tf2_msgs::TFMessage;
use skillhost_ros2::node::{NodeError, latched, reliable, topic_name};
use skillhost_sim::SimRobot;
use std::sync::Arc;
use std::time::Duration;

/// How often the state is published.
pub(crate) const PERIOD: Duration = Duration::from_millis(20);

/// Asks the state loop to publish at once, beside its period (after a motion's result).
#[derive(Clone, Default)]
pub(crate) struct PublishNow(Arc<tokio::sync::Notify>);

impl PublishNow {
    /// Publishes the state as soon as the loop can.
    pub(crate) fn now(&self) {
        self.0.notify_one();
    }
}

/// A header stamped now in `frame`.
pub(crate) fn header(frame: &str) -> Header {
    Header {
        stamp: Time::now(),
        frame_id: frame.into(),
    }
}

/// A publisher of `T` on the absolute topic `name`.
pub(crate) fn publisher<T: RosType + serde::Serialize>(
    node: &mut Node,
    name: &str,
    depth: usize,
) -> Result<ros2_client::Publisher<T>, NodeError> {
    let qos = reliable(depth);
    let topic = node
        .create_topic(&topic_name(name)?, T::message_type_name(), &qos)
        .map_err(|e| create_error(&format!("topic {name}"), e))?;
    node.create_publisher(&topic, Some(qos))
        .map_err(|e| create_error(&format!("publisher on {name}"), e))
}

/// One sample of what is published.
struct Sample {
    names: Vec<String>,
    joints: Vec<f64>,
    base: Isometry,
    tool: Isometry,
}

/// The state now; the gripper's gap is the joint `gripper_joint`.
fn sample(robot: &SimRobot, gripper_joint: &str) -> Sample {
    let arm = robot.joints().to_vec();
    let tool = robot.profile().chain.tool(&arm);
    let mut names = robot.joint_names();
    names.push(gripper_joint.to_string());
    let mut joints = arm;
    joints.push(skillhost_robot::Gripper::gripper_status(robot).width);
    Sample {
        names,
        tool,
        joints,
        base: robot.base_pose(),
    }
}

/// Publishes `value` on `name` once, latched: a late subscriber still gets it.
fn latch<T: RosType + serde::Serialize + Send + Sync + 'static>(
    node: &mut Node,
    name: &str,
    value: T,
) -> Result<(), NodeError> {
    let qos = latched();
    let topic = node
        .create_topic(&topic_name(name)?, T::message_type_name(), &qos)
        .map_err(|e| create_error(&format!("topic {name}"), e))?;
    let out = node
        .create_publisher::<T>(&topic, Some(qos))
        .map_err(|e| create_error(&format!("publisher on {name}"), e))?;
    tokio::spawn(async move {
        let _ = out.async_publish(value).await;
        // The publisher keeps the sample for late subscribers while it lives.
        std::future::pending::<()>().await;
        drop(out);
    });
    Ok(())
}

/// Publishes what does not change, latched: the fixed frames (the camera's optical
/// frame) and the robot's URDF, as `robot_state_publisher` does.
fn publish_static(node: &mut Node, interfaces: &Interfaces, urdf: &str) -> Result<(), NodeError> {
    let f = &interfaces.frames;
    let optical = TFMessage {
        transforms: vec![TransformStamped {
            header: header(&f.camera),
            child_frame_id: f.camera_optical(),
            transform: skillhost_ros2::convert::optical_in_body().into(),
        }],
    };
    latch(node, &interfaces.tf_static, optical)?;
    let description = skillhost_ros2::msgs::std_msgs::String {
        data: urdf.to_string(),
    };
    latch(node, &interfaces.robot_description, description)
}

/// Starts publishing the state of `robot` on `node`; `camera` is the camera's pose in
/// the base frame, which the head moves.
pub(crate) fn start(
    node: &mut Node,
    robot: &Arc<Mutex<SimRobot>>,
    interfaces: &Interfaces,
    camera: &crate::head::CameraPose,
    published: &PublishNow,
) -> Result<(), NodeError> {
    let urdf = robot.lock().profile().urdf_text.clone();
    publish_static(node, interfaces, &urdf)?;
    let joints = publisher::<JointState>(node, &interfaces.joint_states, 10)?;
    let tf = publisher::<TFMessage>(node, &interfaces.tf, 100)?;
    let odom = publisher::<Odometry>(node, &interfaces.odometry, 10)?;
    let (robot, frames, camera) = (robot.clone(), interfaces.frames.clone(), camera.clone());
    let gripper_joint = interfaces.gripper_joint.clone();
    let asked = published.clone();
    tokio::spawn(async move {
        let mut tick = tokio::time::interval(PERIOD);
        tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
        let mut last: Option<(Isometry, f64)> = None;
        loop {
            tokio::select! {
                _ = tick.tick() => {}
                _ = asked.0.notified() => {}
            }
            // Never wait on a robot busy in a motion: publish again at the next tick.
            let Some(s) = robot.try_lock().map(|r| sample(&r, &gripper_joint)) else {
                continue;
            };
            let now = Time::now();
            let camera_pose = *camera.lock();
            let _ = joints
                .async_publish(JointState {
                    header: header(""),
                    name: s.names,
                    position: s.joints,
                    velocity: Vec::new(),
                    effort: Vec::new(),
                })
                .await;
            let frame = |parent: &str, child: &str, pose: Isometry| TransformStamped {
                header: Header {
                    stamp: now,
                    frame_id: parent.into(),
                },
                child_frame_id: child.into(),
                transform: pose.into(),
            };
            let _ = tf
                .async_publish(TFMessage {
                    transforms: vec![
                        frame(&frames.map, &frames.base, s.base),
                        frame(&frames.base, &frames.tool, s.tool),
                        frame(&frames.base, &frames.camera, camera_pose),
                    ],
                })
                .await;
            let t = now.as_secs_f64();
            let twist = match last {
                Some((before, at)) if t > at => velocity(&before, &s.base, t - at),
                _ => Twist::default(),
            };
            last = Some((s.base, t));
            let _ = odom
                .async_publish(Odometry {
                    header: Header {
                        stamp: now,
                        frame_id: frames.map.clone(),
                    },
                    child_frame_id: frames.base.clone(),
                    pose: PoseWithCovariance {
                        pose: s.base.into(),
                        ..Default::default()
                    },
                    twist: TwistWithCovariance {
                        twist,
                        ..Default::default()
                    },
                })
                .await;
        }
    });
    Ok(())
}

/// The base's velocity between two poses `dt` apart, in the base frame (as odometry
/// gives it: forward, left, turning).
fn velocity(before: &Isometry, after: &Isometry, dt: f64) -> Twist {
    let delta = before.inverse() * after;
    let v = delta.translation.vector / dt;
    Twist {
        linear: Vector3 {
            x: v.x,
            y: v.y,
            z: 0.0,
        },
        angular: Vector3 {
            x: 0.0,
            y: 0.0,
            z: delta.rotation.euler_angles().2 / dt,
        },
    }
}
