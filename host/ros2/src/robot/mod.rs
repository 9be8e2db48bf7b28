//! [`Ros2Robot`]: skillhost's primitives over the standard ROS 2 interfaces of a real
//! robot — the arm's trajectory controller, the gripper's controller, Nav2 and
//! `cmd_vel`, joint states and odometry. Inverse kinematics stay in skillhost (the
//! URDF chain: the profile's file, or what the robot publishes on `/robot_description`):
//! the robot is sent joint trajectories. Every call waits for its
//! answer within a budget and says what it waited for when the budget runs out.
//!
//! Offered now: arm (joint-interpolated motion to a pose: the blind strategy), gripper,
//! mobile base (navigation and velocity control), perception (a pointed camera's
//! detections, with coverage from its depth image). Not yet over ROS 2 (so not offered,
//! whatever the profile says): planned and guarded motion.

mod action;
mod arm;
mod base;
mod description;
mod gripper;
mod perception;
mod state;
mod tf;

use crate::node::{self, NodeError};
use crate::profile::Ros2Profile;
use skillhost_robot::{
    Capability, GripState, GripperStatus, PrimitiveError, Real, Robot, RobotHooks, RobotInfo,
};
use std::time::Duration;

pub use state::Latest;
pub use tf::{TfBuffer, TfError};

/// What the backend implements over ROS 2 today: a profile's other capabilities are not
/// offered.
pub const OFFERED: [Capability; 6] = [
    Capability::Arm,
    Capability::Gripper,
    Capability::MobileBase,
    Capability::HolonomicBase,
    Capability::ObjectDetection,
    Capability::CodeDetection,
];

/// How long the robot has to answer, beyond what a motion itself takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timeouts {
    /// The first joint states and odometry after connecting.
    pub connect: Duration,
    /// A goal's acceptance, and its result beyond the motion's own duration.
    pub answer: Duration,
    /// A navigation, whole.
    pub navigation: Duration,
}

impl Default for Timeouts {
    fn default() -> Self {
        Timeouts {
            connect: Duration::from_secs(10),
            answer: Duration::from_secs(5),
            navigation: Duration::from_secs(120),
        }
    }
}

/// Why the backend could not connect.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConnectError {
    /// The node or one of its clients.
    #[error(transparent)]
    Node(#[from] NodeError),
    /// The async runtime.
    #[error("starting the runtime: {0}")]
    Runtime(#[from] std::io::Error),
    /// The robot did not answer.
    #[error(
        "no {what} from the robot within {waited:?} (is it running, on DDS domain {domain}, \
         publishing `{type_name}` there? A topic of another type is not seen)"
    )]
    Silent {
        /// What did not arrive, e.g. `/joint_states`.
        what: String,
        /// The type expected there, e.g. `sensor_msgs/msg/JointState`.
        type_name: &'static str,
        /// How long we waited.
        waited: Duration,
        /// The domain we listened on.
        domain: u16,
    },
    /// The robot's URDF (`[ros2] urdf-source = "topic"`) gives no arm chain at the
    /// profile's links.
    #[error("the URDF on {topic} does not give the profile's arm: {reason}")]
    Description {
        /// The topic it came from.
        topic: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The robot's joint states do not name the profile's arm joints.
    #[error("/joint_states names no joint `{0}` of the profile's arm")]
    Joints(String),
}

/// A robot driven over ROS 2.
pub struct Ros2Robot {
    profile: Ros2Profile,
    runtime: tokio::runtime::Runtime,
    latest: Latest,
    clients: action::Clients,
    cmd_vel: ros2_client::Publisher<crate::msgs::geometry_msgs::Twist>,
    gripper: GripperStatus,
    timeouts: Timeouts,
    /// Time spent in primitives [s].
    clock: Real,
    /// The node; dropped last.
    _node: ros2_client::Node,
}

impl Ros2Robot {
    /// Connects to the robot `profile` describes, on its interfaces; returns once its
    /// joint states and odometry arrive.
    pub fn connect(
        mut profile: Ros2Profile,
        timeouts: Timeouts,
    ) -> Result<Ros2Robot, ConnectError> {
        let i = profile.interfaces.clone();
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("ros2-robot")
            .enable_all()
            .build()?;
        let _enter = runtime.enter();
        let mut node = node::node(i.domain_id, "skillhost_host")?;
        let latest = state::subscribe(&mut node, &i)?;
        let clients = action::Clients::new(&mut node, &i)?;
        let cmd_vel = state::publisher(&mut node, &i.cmd_vel)?;
        drop(_enter);
        if i.urdf_source == crate::UrdfSource::Topic {
            let topic = i.robot_description.clone();
            let text = description::fetch(&runtime, &mut node, &topic, timeouts.connect)?
                .ok_or_else(|| ConnectError::Silent {
                    what: topic.clone(),
                    type_name: "std_msgs/msg/String",
                    waited: timeouts.connect,
                    domain: i.domain_id,
                })?;
            profile
                .use_urdf(&text)
                .map_err(|reason| ConnectError::Description { topic, reason })?;
        }
        let wait = |what: &str, type_name, ready: &dyn Fn(&Latest) -> bool| {
            if latest.wait(timeouts.connect, ready) {
                return Ok(());
            }
            Err(ConnectError::Silent {
                what: what.into(),
                type_name,
                waited: timeouts.connect,
                domain: i.domain_id,
            })
        };
        wait(&i.joint_states, "sensor_msgs/msg/JointState", &|l| {
            l.joints().is_some()
        })?;
        wait(&i.odometry, "nav_msgs/msg/Odometry", &|l| {
            l.base().is_some()
        })?;
        let names = latest.joint_names();
        if let Some(j) = profile.joints.iter().find(|j| !names.contains(j)) {
            return Err(ConnectError::Joints(j.clone()));
        }
        Ok(Ros2Robot {
            gripper: GripperStatus {
                width: profile.gripper_max_width,
                state: GripState::Open,
            },
            profile,
            runtime,
            latest,
            clients,
            cmd_vel,
            timeouts,
            clock: 0.0,
            _node: node,
        })
    }

    /// Calls action `A` through the client `pick` chooses, on the backend's runtime,
    /// within the budgets `accept` and `finish` ([`action::call`]), then waits for the
    /// joint states and odometry stamped after the goal ended (so that what the robot
    /// reports next is the state after the motion), and charges the robot's clock with
    /// the time it all took. Returns how the goal ended and that time [s].
    fn timed_call<A: crate::RosAction>(
        &mut self,
        pick: impl Fn(&action::Clients) -> &action::Client<A>,
        goal: A::Goal,
        accept: Duration,
        finish: Duration,
    ) -> Result<(action::Ended<A::Result>, Real), PrimitiveError> {
        let started = std::time::Instant::now();
        let ended =
            self.runtime
                .block_on(action::call::<A>(pick(&self.clients), goal, accept, finish));
        let ended = ended.and_then(|e| {
            self.await_state(crate::msgs::builtin::Time::now().as_secs_f64())?;
            Ok(e)
        });
        let took = started.elapsed().as_secs_f64();
        self.clock += took;
        Ok((ended?, took))
    }

    /// Waits, within the answer budget, for joint states and odometry stamped at or
    /// after `since` [s].
    fn await_state(&self, since: f64) -> Result<(), PrimitiveError> {
        if self
            .latest
            .wait(self.timeouts.answer, |l| l.fresh_since(since))
        {
            return Ok(());
        }
        let i = &self.profile.interfaces;
        Err(PrimitiveError::Failed(format!(
            "no {} and {} after the motion within {:?} (has the robot stopped publishing?)",
            i.joint_states, i.odometry, self.timeouts.answer
        )))
    }

    /// Forgets what the backend remembers of the robot and waits for its state anew:
    /// for a robot reset under the backend (a simulator's next case), after `ask` (which
    /// may ask the robot to publish its state at once). The gripper then counts as open
    /// at the width its joint reports (closed on nothing at 0).
    pub fn resync(&mut self, ask: impl FnOnce()) -> Result<(), PrimitiveError> {
        let since = crate::msgs::builtin::Time::now().as_secs_f64();
        ask();
        self.await_state(since)?;
        let width = self
            .latest
            .joint(&self.profile.interfaces.gripper_joint)
            .unwrap_or(self.profile.gripper_max_width);
        self.gripper = GripperStatus {
            width,
            state: if width > 1e-3 {
                GripState::Open
            } else {
                GripState::NoPart
            },
        };
        self.clock = 0.0;
        Ok(())
    }

    /// The arm's joints now, in the chain's order.
    fn joints(&self) -> Result<Vec<Real>, PrimitiveError> {
        self.latest
            .joints_in(&self.profile.joints)
            .ok_or_else(|| PrimitiveError::Failed("no joint states from the robot".into()))
    }
}

impl RobotHooks for Ros2Robot {
    fn joint_state(&self) -> Option<skillhost_robot::JointReading> {
        self.latest.joints().map(|j| skillhost_robot::JointReading {
            names: j.name,
            positions: j.position,
        })
    }
}

impl Robot for Ros2Robot {
    fn info(&self) -> RobotInfo {
        RobotInfo {
            profile: self.profile.name.clone(),
            id: "robot".into(),
            capabilities: self
                .profile
                .capabilities
                .iter()
                .copied()
                .filter(|c| OFFERED.contains(c))
                .collect(),
            gripper_max_width: self.profile.gripper_max_width,
            rack: self.profile.rack.then(|| "RACK".into()),
            reach: None,
        }
    }

    fn clock(&self) -> Real {
        self.clock
    }
}
