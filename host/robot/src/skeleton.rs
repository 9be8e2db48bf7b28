//! People as a depth-camera skeleton tracker reports them: one [`Frame`] per tracked
//! person and camera frame, each joint a position in the world frame with the tracker's
//! confidence in it.

use crate::{Point, Real};
use serde::{Deserialize, Serialize};

/// A tracked joint, as skeleton trackers name them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Joint {
    /// Centre of the head.
    Head,
    /// Base of the neck.
    Neck,
    /// Centre of the torso.
    Torso,
    /// Left shoulder.
    LeftShoulder,
    /// Right shoulder.
    RightShoulder,
    /// Left elbow.
    LeftElbow,
    /// Right elbow.
    RightElbow,
    /// Left hand.
    LeftHand,
    /// Right hand.
    RightHand,
    /// Left hip.
    LeftHip,
    /// Right hip.
    RightHip,
}

impl Joint {
    /// Every joint, in the order of [`Frame::joints`].
    pub const ALL: [Joint; 11] = [
        Joint::Head,
        Joint::Neck,
        Joint::Torso,
        Joint::LeftShoulder,
        Joint::RightShoulder,
        Joint::LeftElbow,
        Joint::RightElbow,
        Joint::LeftHand,
        Joint::RightHand,
        Joint::LeftHip,
        Joint::RightHip,
    ];

    /// This joint's place in [`Joint::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// One joint as tracked.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointSample {
    /// Position in the world frame [m].
    pub position: Point,
    /// The tracker's confidence in it, 0 (a guess) to 1.
    pub confidence: Real,
}

/// One tracked person in one camera frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// When it was taken (simulated) [s].
    pub t: Real,
    /// The tracker's id of the person, stable while they stay tracked.
    pub person: u32,
    /// The joints, in the order of [`Joint::ALL`].
    pub joints: [JointSample; 11],
}

impl Frame {
    /// The sample of `joint`.
    pub fn joint(&self, joint: Joint) -> &JointSample {
        &self.joints[joint.index()]
    }

    /// The position of `joint` [m].
    pub fn at(&self, joint: Joint) -> Point {
        self.joint(joint).position
    }
}
