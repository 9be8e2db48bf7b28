//! What the robot reports continuously, kept as the newest sample of each: its joint
//! states, its base's odometry, its frames (tf) and its camera's readings.

use crate::Interfaces;
use crate::msgs::RosType;
use crate::msgs::geometry_msgs::Twist;
use crate::msgs::nav_msgs::Odometry;
use crate::msgs::sensor_msgs::{CameraInfo, Image, JointState};
use crate::msgs::tf2_msgs::TFMessage;
use crate::msgs::vision_msgs::Detection3DArray;
use crate::node::{NodeError, latched, reliable, topic_name};
use parking_lot::Mutex;
use ros2_client::Node;
use ros2_client::QosProfile;
use skillhost_robot::{Isometry, Real};
use std::sync::Arc;
use std::time::Instant;

/// The newest sample of one topic.
type Slot<T> = Arc<Mutex<Option<T>>>;

/// Rung on every sample that arrives, for waiters ([`Latest::wait`]).
#[derive(Clone, Default)]
struct Signal(Arc<(Mutex<u64>, parking_lot::Condvar)>);

impl Signal {
    fn ring(&self) {
        *self.0.0.lock() += 1;
        self.0.1.notify_all();
    }
}

/// The newest joint states, base pose, frames and camera readings; shared with the
/// subscriptions' tasks.
#[derive(Clone, Default)]
pub struct Latest {
    joints: Slot<JointState>,
    /// The newest pose and its stamp [s].
    base: Slot<(Isometry, f64)>,
    /// Every frame from `/tf` and `/tf_static`.
    pub tf: super::tf::TfBuffer,
    detections: Slot<Detection3DArray>,
    depth: Slot<Image>,
    camera_info: Slot<CameraInfo>,
    arrived: Signal,
}

/// The camera's newest readings, each stamped at or after the time asked.
pub(crate) struct Readings {
    pub(crate) detections: Detection3DArray,
    pub(crate) depth: Image,
    pub(crate) camera_info: CameraInfo,
}

impl Latest {
    /// Waits up to `budget` until `ready` holds, checking it as samples arrive;
    /// whether it held.
    pub fn wait(&self, budget: std::time::Duration, ready: impl Fn(&Latest) -> bool) -> bool {
        let deadline = Instant::now() + budget;
        let (count, arrived) = &*self.arrived.0;
        let mut n = count.lock();
        loop {
            // Checked with the count held: a sample arriving now rings after the check.
            if ready(self) {
                return true;
            }
            if arrived.wait_until(&mut n, deadline).timed_out() {
                drop(n);
                return ready(self);
            }
        }
    }

    /// The newest joint states.
    pub fn joints(&self) -> Option<JointState> {
        self.joints.lock().clone()
    }

    /// The names in the newest joint states.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints().map(|j| j.name).unwrap_or_default()
    }

    /// The newest position of the joint `name`, if the joint states have it.
    pub fn joint(&self, name: &str) -> Option<Real> {
        let j = self.joints.lock();
        let j = j.as_ref()?;
        let i = j.name.iter().position(|n| n == name)?;
        j.position.get(i).copied()
    }

    /// The positions of `names`, in that order, if the newest joint states have them all.
    pub fn joints_in(&self, names: &[String]) -> Option<Vec<Real>> {
        let j = self.joints.lock();
        let j = j.as_ref()?;
        names
            .iter()
            .map(|n| {
                let i = j.name.iter().position(|m| m == n)?;
                j.position.get(i).copied()
            })
            .collect()
    }

    /// The base's newest pose in the map frame.
    pub fn base(&self) -> Option<Isometry> {
        self.base.lock().map(|(pose, _)| pose)
    }

    /// Whether both the joint states and the odometry have a sample stamped at or after
    /// `since` [s]: with `since` the time a motion's result came, the state after the
    /// motion, as MoveIt's current-state monitor waits for it. (Arrival is no proof: a
    /// sample taken before the motion may be handled after the result.) The robot's
    /// clock and ours must agree, as ROS 2 systems keep them.
    pub fn fresh_since(&self, since: f64) -> bool {
        let joints = self
            .joints
            .lock()
            .as_ref()
            .is_some_and(|j| j.header.stamp.as_secs_f64() >= since);
        joints && self.base.lock().is_some_and(|(_, at)| at >= since)
    }

    /// The camera's readings if each of the newest is stamped at or after `since` [s].
    pub(crate) fn readings(&self, since: f64) -> Option<Readings> {
        let fresh = |h: &crate::msgs::std_msgs::Header| h.stamp.as_secs_f64() >= since;
        let detections = self
            .detections
            .lock()
            .clone()
            .filter(|d| fresh(&d.header))?;
        let depth = self.depth.lock().clone().filter(|d| fresh(&d.header))?;
        let camera_info = self
            .camera_info
            .lock()
            .clone()
            .filter(|c| fresh(&c.header))?;
        Some(Readings {
            detections,
            depth,
            camera_info,
        })
    }
}

/// A subscription of `T` to `name`.
pub(crate) fn subscription<T: RosType + serde::de::DeserializeOwned + 'static>(
    node: &mut Node,
    name: &str,
    qos: QosProfile,
) -> Result<ros2_client::Subscription<T>, NodeError> {
    let topic = node
        .create_topic(&topic_name(name)?, T::message_type_name(), &qos)
        .map_err(|e| create(&format!("topic {name}"), e))?;
    node.create_subscription(&topic, Some(qos))
        .map_err(|e| create(&format!("subscription to {name}"), e))
}

/// A publisher of `T` on `name`.
pub(crate) fn publisher<T: RosType + serde::Serialize>(
    node: &mut Node,
    name: &str,
) -> Result<ros2_client::Publisher<T>, NodeError> {
    let qos = reliable(10);
    let topic = node
        .create_topic(&topic_name(name)?, T::message_type_name(), &qos)
        .map_err(|e| create(&format!("topic {name}"), e))?;
    node.create_publisher(&topic, Some(qos))
        .map_err(|e| create(&format!("publisher on {name}"), e))
}

pub(crate) fn create(what: &str, e: impl std::fmt::Debug) -> NodeError {
    NodeError::Create {
        what: what.into(),
        reason: format!("{e:?}"),
    }
}

/// Subscribes to `name` and hands every sample that deserializes to `take`, on a task
/// of the runtime (a sample of the wrong type is dropped there, as DDS drops it).
fn follow<T, F>(
    node: &mut Node,
    name: &str,
    qos: QosProfile,
    arrived: &Signal,
    mut take: F,
) -> Result<(), NodeError>
where
    T: RosType + serde::de::DeserializeOwned + Send + Sync + 'static,
    F: FnMut(T) + Send + 'static,
{
    let sub = subscription::<T>(node, name, qos)?;
    let arrived = arrived.clone();
    tokio::spawn(async move {
        use futures_util::StreamExt as _;
        let stream = sub.async_stream();
        futures_util::pin_mut!(stream);
        while let Some(m) = stream.next().await {
            if let Ok((sample, _)) = m {
                take(sample);
                arrived.ring();
            }
        }
    });
    Ok(())
}

/// A closure that keeps the newest sample in `slot`.
fn keep<T: Send + 'static>(slot: &Slot<T>) -> impl FnMut(T) + Send + 'static {
    let slot = slot.clone();
    move |sample| *slot.lock() = Some(sample)
}

/// Subscribes to the joint states, odometry, frames and camera readings of
/// `interfaces`; must run inside the backend's runtime.
pub(crate) fn subscribe(node: &mut Node, interfaces: &Interfaces) -> Result<Latest, NodeError> {
    let latest = Latest::default();
    let i = interfaces;
    follow(
        node,
        &i.joint_states,
        reliable(10),
        &latest.arrived,
        keep(&latest.joints),
    )?;
    let base = latest.base.clone();
    follow(
        node,
        &i.odometry,
        reliable(10),
        &latest.arrived,
        move |o: Odometry| {
            // A pose that is not one (a zero quaternion) is ignored, not believed.
            if let Ok(pose) = Isometry::try_from(o.pose.pose) {
                *base.lock() = Some((pose, o.header.stamp.as_secs_f64()));
            }
        },
    )?;
    let tf = latest.tf.clone();
    follow(
        node,
        &i.tf,
        reliable(100),
        &latest.arrived,
        move |m: TFMessage| tf.insert(&m, false),
    )?;
    let tf = latest.tf.clone();
    follow(
        node,
        &i.tf_static,
        latched_subscriber(),
        &latest.arrived,
        move |m: TFMessage| tf.insert(&m, true),
    )?;
    follow(
        node,
        &i.detections,
        reliable(10),
        &latest.arrived,
        keep(&latest.detections),
    )?;
    follow(
        node,
        &i.depth_image,
        reliable(2),
        &latest.arrived,
        keep(&latest.depth),
    )?;
    follow(
        node,
        &i.camera_info,
        reliable(10),
        &latest.arrived,
        keep(&latest.camera_info),
    )?;
    Ok(latest)
}

/// `/tf_static` as tf2 subscribes to it: transient local, keeping every fixed frame
/// the publishers hold.
fn latched_subscriber() -> QosProfile {
    latched().history(ros2_client::qos::History::KeepLast { depth: 100 })
}

/// A velocity command.
pub(crate) fn twist(forward: Real, lateral: Real, turn: Real) -> Twist {
    let mut t = Twist::default();
    t.linear.x = forward;
    t.linear.y = lateral;
    t.angular.z = turn;
    t
}
