//! What teaching by gestures runs on: a skeleton tracker that sees the people in front
//! of the robot (frames in) and a base that takes velocity commands (velocity out).
//!
//! The teaching library (`skillhost-teach`) drives a session from any [`Rig`]; it never
//! knows whether the person is real. The simulator's scripted instructor in front of the
//! simulated robot is one rig (`skillhost_sim::SimRig`, which the CLI builds); a real
//! robot's body tracker (the ROS4HRI topics) and its `cmd_vel` are another.

use crate::math::{Isometry, Real};
use crate::primitives::{BaseVelocity, Result};
use crate::skeleton::Frame;

/// A skeleton tracker and a velocity-controlled base.
pub trait Rig: Send {
    /// Lets `dt` seconds pass (the people move, the tracker runs); the tracker's frame
    /// of the person it follows at time `t` (the end of that time), if it sees one.
    fn frame(&mut self, t: Real, dt: Real) -> Option<Frame>;

    /// Where the robot believes its base is (what follow-me steers from).
    fn base_pose(&self) -> Isometry;

    /// Drives the base at `velocity` for `dt` seconds; the pose it reached. Refused
    /// (e.g. a collision) as the base's `drive` refuses.
    fn drive(&mut self, velocity: &BaseVelocity, dt: Real) -> Result<Isometry>;

    /// The robot recognised a gesture: the person is told (a beep). A scripted person
    /// goes on with their script.
    fn acknowledge(&mut self) {}

    /// Whether the person has shown everything they will (a script played out). A real
    /// person never has.
    fn done(&self) -> bool {
        false
    }

    /// Simulated seconds per wall-clock second at which a teaching must run (1: real
    /// time, as a real robot runs).
    fn pace(&self) -> Real {
        1.0
    }

    /// A scripted person, described (where, what they show, what they do next); `None`
    /// for a real one.
    fn person(&self) -> Option<Person> {
        None
    }

    /// Tells a scripted person what to do next. A real person takes no directions.
    fn direct(&mut self, direction: Direction) -> std::result::Result<(), DirectionError> {
        let _ = direction;
        Err(DirectionError::RealPerson)
    }
}

/// A scripted person as a teaching's view shows them.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Person {
    /// The tracker's id of them.
    pub id: u32,
    /// Where they stand (world frame) [m].
    pub at: [Real; 2],
    /// The gesture they show now.
    pub showing: String,
    /// The step of their script they play now.
    pub doing: Option<String>,
    /// Steps of their script still to come.
    pub waiting: usize,
}

/// What an operator tells a scripted person to do.
#[derive(Debug, Clone, PartialEq)]
pub enum Direction {
    /// Point at this entity (walking over first when it is far).
    PointAt(String),
    /// Show this gesture (`follow`, `stop`, `abort`, …).
    Gesture(String),
    /// Walk to this point (world frame) [m].
    WalkTo([Real; 2]),
    /// A whole script (TOML, the instructor's `[[step]]` format).
    Script(String),
}

/// Why a person did not take a direction.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DirectionError {
    /// The rig tracks real people.
    #[error("the people in front of this robot are real: they take no directions")]
    RealPerson,
    /// The direction does not make a script (unknown entity, bad gesture, malformed TOML).
    #[error("{0}")]
    Invalid(String),
}
