//! The simulator's ground truth over ROS 2 — what no real robot can say, served so that
//! a run driven over DDS is judged by the truth too. The topic [`TRUTH_TOPIC`]
//! (`std_msgs/msg/String`, reliable, transient local) carries the simulator's state as
//! JSON (a [`skillhost_sim::robot::SimSnapshot`]) each time it changes, checked ten
//! times a second between motions; [`fetch_truth`] reads it.
//!
//! A topic, not a service: RustDDS 0.15 delivers no service reply larger than one
//! datagram's fragment (about 1.4 kB), and the state is larger; topics reassemble
//! fragments.

use crate::create_error;
use parking_lot::Mutex;
use ros2_client::Node;
use skillhost_robot::RobotHooks as _;
use skillhost_ros2::msgs::RosType as _;
use skillhost_ros2::msgs::std_msgs::String as Text;
use skillhost_ros2::node::{self, NodeError, latched, topic_name};
use skillhost_sim::SimRobot;
use skillhost_sim::robot::SimSnapshot;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The truth topic's name: the simulator's own, not an interface a profile names.
pub const TRUTH_TOPIC: &str = "/skillhost_sim/truth";

/// How often the truth is checked for a change.
const PERIOD: Duration = Duration::from_millis(100);

/// Why the truth could not be fetched.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TruthError {
    /// The node or the subscription.
    #[error(transparent)]
    Node(#[from] NodeError),
    /// The async runtime.
    #[error("starting the runtime: {0}")]
    Runtime(#[from] std::io::Error),
    /// Nothing arrived in time.
    #[error(
        "no {TRUTH_TOPIC} on DDS domain {domain} within {waited:?} (is `skillhost sim ros2` \
         running there?)"
    )]
    Silent {
        /// The domain listened on.
        domain: u16,
        /// How long we waited.
        waited: Duration,
    },
    /// The sample is not a simulator state.
    #[error("{TRUTH_TOPIC} carries no simulator state: {0}")]
    Invalid(String),
}

/// Publishes the truth of `robot` on `node` whenever it changes, under `namespace`.
pub(crate) fn start(
    node: &mut Node,
    robot: &Arc<Mutex<SimRobot>>,
    namespace: &str,
) -> Result<(), NodeError> {
    let name = format!("{}{TRUTH_TOPIC}", namespace.trim_end_matches('/'));
    let qos = latched();
    let topic = node
        .create_topic(&topic_name(&name)?, Text::message_type_name(), &qos)
        .map_err(|e| create_error(&format!("topic {name}"), e))?;
    let out = node
        .create_publisher::<Text>(&topic, Some(qos))
        .map_err(|e| create_error(&format!("publisher on {name}"), e))?;
    let robot = robot.clone();
    tokio::spawn(async move {
        let mut tick = tokio::time::interval(PERIOD);
        tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
        let mut last = String::new();
        loop {
            tick.tick().await;
            // A motion in progress holds the robot: the truth is taken between motions.
            let Some(state) = robot.try_lock().and_then(|r| r.save_state()) else {
                continue;
            };
            if state != last {
                last.clone_from(&state);
                let _ = out.async_publish(Text { data: state }).await;
            }
        }
    });
    Ok(())
}

/// Reads the truth of the simulator on DDS domain `domain`, within `timeout`: the
/// newest state it published, at most [`PERIOD`] old once it is idle.
pub fn fetch_truth(domain: u16, timeout: Duration) -> Result<SimSnapshot, TruthError> {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    let _enter = runtime.enter();
    let mut node = node::node(domain, "skillhost_truth")?;
    let qos = latched();
    let topic = node
        .create_topic(&topic_name(TRUTH_TOPIC)?, Text::message_type_name(), &qos)
        .map_err(|e| create_error(&format!("topic {TRUTH_TOPIC}"), e))?;
    let sub = node
        .create_subscription::<Text>(&topic, Some(qos))
        .map_err(|e| create_error(&format!("subscription to {TRUTH_TOPIC}"), e))?;
    let start = Instant::now();
    let newest = runtime.block_on(async {
        use futures_util::StreamExt as _;
        let stream = sub.async_stream();
        futures_util::pin_mut!(stream);
        let mut newest = None;
        // The first sample, then whatever follows within two periods (a change that
        // was just being published).
        let mut until = timeout;
        while let Ok(Some(m)) =
            tokio::time::timeout(until.saturating_sub(start.elapsed()), stream.next()).await
        {
            if let Ok((text, _)) = m {
                newest = Some(text.data);
                until = start.elapsed() + 2 * PERIOD;
            }
        }
        newest
    });
    let Some(state) = newest else {
        return Err(TruthError::Silent {
            domain,
            waited: timeout,
        });
    };
    serde_json::from_str(&state).map_err(|e| TruthError::Invalid(e.to_string()))
}
