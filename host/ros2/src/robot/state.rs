//! What the robot reports continuously, kept as the newest sample of each: its joint
//! states and its base's odometry.

use crate::Interfaces;
use crate::msgs::RosType;
use crate::msgs::geometry_msgs::Twist;
use crate::msgs::nav_msgs::Odometry;
use crate::msgs::sensor_msgs::JointState;
use crate::node::{NodeError, reliable, topic_name};
use parking_lot::Mutex;
use ros2_client::Node;
use skillhost_robot::{Isometry, Real};
use std::sync::Arc;

/// The newest joint states and base pose; shared with the subscriptions' tasks.
#[derive(Clone, Default)]
pub struct Latest {
    joints: Arc<Mutex<Option<JointState>>>,
    base: Arc<Mutex<Option<Isometry>>>,
}

impl Latest {
    /// The newest joint states.
    pub fn joints(&self) -> Option<JointState> {
        self.joints.lock().clone()
    }

    /// The names in the newest joint states.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints().map(|j| j.name).unwrap_or_default()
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
        *self.base.lock()
    }
}

fn subscription<T: RosType + serde::de::DeserializeOwned + 'static>(
    node: &mut Node,
    name: &str,
) -> Result<ros2_client::Subscription<T>, NodeError> {
    let qos = reliable(10);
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

/// Subscribes to the joint states and odometry of `interfaces`; must run inside the
/// backend's runtime.
pub(crate) fn subscribe(node: &mut Node, interfaces: &Interfaces) -> Result<Latest, NodeError> {
    let latest = Latest::default();
    let joints = subscription::<JointState>(node, &interfaces.joint_states)?;
    let odom = subscription::<Odometry>(node, &interfaces.odometry)?;
    let store = latest.joints.clone();
    tokio::spawn(async move {
        use futures_util::StreamExt as _;
        let stream = joints.async_stream();
        futures_util::pin_mut!(stream);
        while let Some(m) = stream.next().await {
            if let Ok((j, _)) = m {
                *store.lock() = Some(j);
            }
        }
    });
    let store = latest.base.clone();
    tokio::spawn(async move {
        use futures_util::StreamExt as _;
        let stream = odom.async_stream();
        futures_util::pin_mut!(stream);
        while let Some(m) = stream.next().await {
            // A pose that is not one (a zero quaternion) is ignored, not believed.
            if let Ok((o, _)) = m
                && let Ok(pose) = Isometry::try_from(o.pose.pose)
            {
                *store.lock() = Some(pose);
            }
        }
    });
    Ok(latest)
}

/// A velocity command.
pub(crate) fn twist(forward: Real, lateral: Real, turn: Real) -> Twist {
    let mut t = Twist::default();
    t.linear.x = forward;
    t.linear.y = lateral;
    t.angular.z = turn;
    t
}
