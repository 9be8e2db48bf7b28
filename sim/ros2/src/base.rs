//! The mobile base: `nav2_msgs/action/NavigateToPose` (a pose in the map frame; the
//! simulator plans on its map and drives there) and velocity control on `cmd_vel`
//! (each command holds for [`WATCHDOG`], as a base controller's watchdog does).

use crate::actions::{self, Handler};
use crate::create_error;
use crate::state::PERIOD;
use parking_lot::Mutex;
use ros2_client::Node;
use ros2_client::action::GoalEndStatus;
use skillhost_robot::{Base as _, BaseVelocity, Isometry};
use skillhost_ros2::Interfaces;
use skillhost_ros2::msgs::RosType;
use skillhost_ros2::msgs::geometry_msgs::Twist;
use skillhost_ros2::msgs::nav2_msgs::{
    NavigateToPoseAction as Nav, NavigateToPoseGoal, NavigateToPoseResult,
};
use skillhost_ros2::node::{NodeError, reliable, topic_name};
use skillhost_sim::SimRobot;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How long one velocity command holds.
pub const WATCHDOG: Duration = Duration::from_millis(500);

/// Nav2's error code for a failure it has no code of its own for (Jazzy declares only
/// `NONE`; later releases number theirs from 9000).
const UNKNOWN: u16 = 9999;

struct Navigator {
    robot: Arc<Mutex<SimRobot>>,
    map: String,
}

impl Navigator {
    fn goal(&self, goal: &NavigateToPoseGoal) -> Result<Isometry, String> {
        let frame = &goal.pose.header.frame_id;
        if !frame.is_empty() && *frame != self.map {
            return Err(format!(
                "the goal is in frame `{frame}`; this robot navigates in `{}`",
                self.map
            ));
        }
        Isometry::try_from(goal.pose.pose).map_err(|e| e.to_string())
    }
}

impl Handler<NavigateToPoseGoal, NavigateToPoseResult> for Navigator {
    fn check(&self, goal: &NavigateToPoseGoal) -> Result<(), String> {
        self.goal(goal).map(|_| ())
    }

    fn execute(&self, goal: NavigateToPoseGoal) -> (GoalEndStatus, NavigateToPoseResult) {
        let target = match self.goal(&goal) {
            Ok(t) => t,
            Err(e) => {
                return (
                    GoalEndStatus::Aborted,
                    NavigateToPoseResult {
                        error_code: UNKNOWN,
                        error_msg: e,
                    },
                );
            }
        };
        let done = self.robot.lock().navigate_to(&target);
        match done {
            Ok(_) => (GoalEndStatus::Succeeded, NavigateToPoseResult::default()),
            Err(e) => (
                GoalEndStatus::Aborted,
                NavigateToPoseResult {
                    error_code: UNKNOWN,
                    error_msg: e.to_string(),
                },
            ),
        }
    }
}

/// Serves the base's navigation and velocity control on `node`.
pub(crate) fn start(
    node: &mut Node,
    robot: &Arc<Mutex<SimRobot>>,
    interfaces: &Interfaces,
    published: &crate::state::PublishNow,
) -> Result<(), NodeError> {
    let name = &interfaces.navigate_to_pose;
    actions::serve::<Nav, _>(
        node,
        name,
        interfaces,
        published,
        Navigator {
            robot: robot.clone(),
            map: interfaces.frames.map.clone(),
        },
    )?;
    velocity_control(node, robot, &interfaces.cmd_vel)
}

/// Applies the newest `cmd_vel` command every [`PERIOD`] while it is younger than
/// [`WATCHDOG`].
fn velocity_control(
    node: &mut Node,
    robot: &Arc<Mutex<SimRobot>>,
    name: &str,
) -> Result<(), NodeError> {
    let qos = reliable(10);
    let topic = node
        .create_topic(&topic_name(name)?, Twist::message_type_name(), &qos)
        .map_err(|e| create_error(&format!("topic {name}"), e))?;
    let commands = node
        .create_subscription::<Twist>(&topic, Some(qos))
        .map_err(|e| create_error(&format!("subscription to {name}"), e))?;
    let latest: Arc<Mutex<Option<(Twist, Instant)>>> = Arc::default();
    let store = latest.clone();
    tokio::spawn(async move {
        use futures_util::StreamExt as _;
        let stream = commands.async_stream();
        futures_util::pin_mut!(stream);
        while let Some(m) = stream.next().await {
            if let Ok((twist, _)) = m {
                *store.lock() = Some((twist, Instant::now()));
            }
        }
    });
    let robot = robot.clone();
    tokio::spawn(async move {
        let mut tick = tokio::time::interval(PERIOD);
        loop {
            tick.tick().await;
            let Some((t, at)) = *latest.lock() else {
                continue;
            };
            if at.elapsed() > WATCHDOG {
                continue;
            }
            let v = BaseVelocity {
                forward: t.linear.x,
                lateral: t.linear.y,
                turn: t.angular.z,
            };
            if [v.forward, v.lateral, v.turn].iter().all(|x| x.is_finite()) {
                let robot = robot.clone();
                let _ = tokio::task::spawn_blocking(move || {
                    robot.lock().drive(&v, PERIOD.as_secs_f64())
                })
                .await;
            }
        }
    });
    Ok(())
}
