//! A teaching driven from a [`Rig`]: each camera frame the tracker's view of the
//! instructor feeds a [`Session`], and the base follows under velocity control while
//! follow-me is on; the person is told when the robot recognises a gesture (as people
//! are when it beeps). The same loop runs on the simulator's rig and on a real robot's.

use crate::fsm::Slot;
use crate::pointing::Candidate;
use crate::session::{Session, Step};
use skillhost_robot::rig::Rig;
use skillhost_robot::{BaseVelocity, PrimitiveError, Real};

/// Camera frames per second.
pub const RATE: Real = 30.0;
/// How fast the base backs away from a fixture it cannot turn beside [m/s].
pub const BACK_OFF: Real = 0.15;
/// For how long it backs away before it tries to turn again [s].
pub const BACK_OFF_TIME: Real = 2.0;
/// Follow-me stops when the instructor has not been seen this long [s].
pub const LOST_AFTER: Real = 0.5;

/// A teaching under way on some rig.
#[derive(Debug, Clone)]
pub struct Driver {
    /// The session the frames feed.
    pub session: Session,
    /// Time since the start (the rig's time: simulated on a simulator) [s].
    pub t: Real,
    /// Time left backing away from a fixture [s].
    backing: Real,
}

impl Driver {
    /// A teaching of `slots`.
    pub fn new(slots: Vec<Slot>) -> Driver {
        Driver {
            session: Session::new(slots),
            t: 0.0,
            backing: 0.0,
        }
    }

    /// One camera frame: the rig's tracker sees the instructor (if in range), the
    /// session takes the frame, the base drives one cycle. What a gesture recognised
    /// now did. While following, a turn in place that the base refuses (its footprint
    /// would touch a fixture) makes it back away for [`BACK_OFF_TIME`]; any other
    /// refused drive is the error. `candidates` lists what a slot's pointing may choose
    /// (e.g. the world model's entities of its kind).
    pub fn tick(
        &mut self,
        rig: &mut dyn Rig,
        candidates: &dyn Fn(&Slot) -> Vec<Candidate>,
    ) -> Result<Option<Step>, PrimitiveError> {
        let dt = 1.0 / RATE;
        self.t += dt;
        let frame = rig.frame(self.t, dt);
        let mut done = None;
        if let Some(frame) = frame
            && let Some(step) = self.session.frame(&frame, candidates)
        {
            done = Some(step.clone());
            rig.acknowledge();
        }
        let cmd = self
            .session
            .drive_command(&rig.base_pose(), self.t, LOST_AFTER);
        let following = self.session.teaching().following();
        if !following {
            self.backing = 0.0;
        }
        if self.backing > 0.0 {
            self.backing -= dt;
            let back = BaseVelocity {
                forward: -BACK_OFF,
                ..Default::default()
            };
            rig.drive(&back, dt)?;
        } else if cmd != Default::default() || following {
            match rig.drive(&cmd, dt) {
                // Turning in place next to a fixture: back away from it first.
                Err(PrimitiveError::Collision { .. }) if cmd.forward.abs() < 1e-9 => {
                    self.backing = BACK_OFF_TIME;
                }
                r => {
                    r?;
                }
            }
        }
        Ok(done)
    }

    /// Ticks until the person is done (a script played out) or the teaching ended, at
    /// most `limit` seconds. Every step recognised on the way.
    pub fn run(
        &mut self,
        rig: &mut dyn Rig,
        candidates: &dyn Fn(&Slot) -> Vec<Candidate>,
        limit: Real,
    ) -> Result<Vec<Step>, PrimitiveError> {
        let mut steps = Vec::new();
        while !(rig.done() || self.session.teaching().ended()) && self.t < limit {
            steps.extend(self.tick(rig, candidates)?);
        }
        Ok(steps)
    }
}
