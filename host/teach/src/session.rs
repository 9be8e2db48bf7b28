//! A teaching session: the recogniser, the state machine and the follow-me controller
//! wired together, fed one skeleton frame at a time.

use crate::fsm::{Outcome, Slot, Teaching};
use crate::pointing::{Candidate, PointingSettings, choose};
use crate::{FollowSettings, Follower, Recognised, Recogniser, Settings};
use skillhost_robot::skeleton::{Frame, Joint};
use skillhost_robot::{BaseVelocity, Isometry, Point, Real};

/// One gesture the session acted on, and what it did.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Step {
    /// The gesture.
    pub recognised: Recognised,
    /// What it did.
    pub outcomes: Vec<Outcome>,
}

/// The recogniser, the teaching of `slots` and follow-me, together.
#[derive(Debug, Clone)]
pub struct Session {
    recogniser: Recogniser,
    teaching: Teaching,
    pointing: PointingSettings,
    follow: FollowSettings,
    follower: Option<Follower>,
    /// The instructor's torso in the last frame of theirs, and its time.
    instructor_at: Option<(Point, Real)>,
    log: Vec<Step>,
}

impl Session {
    /// A session teaching `slots` with the published thresholds.
    pub fn new(slots: Vec<Slot>) -> Session {
        Session::with(
            slots,
            Settings::default(),
            PointingSettings::default(),
            FollowSettings::default(),
        )
    }

    /// A session with these settings.
    pub fn with(
        slots: Vec<Slot>,
        gestures: Settings,
        pointing: PointingSettings,
        follow: FollowSettings,
    ) -> Session {
        Session {
            recogniser: Recogniser::new(gestures),
            teaching: Teaching::new(slots),
            pointing,
            follow,
            follower: None,
            instructor_at: None,
            log: Vec::new(),
        }
    }

    /// The recogniser (its counters, the instructor).
    pub fn recogniser(&self) -> &Recogniser {
        &self.recogniser
    }

    /// The teaching (its state, the values taught).
    pub fn teaching(&self) -> &Teaching {
        &self.teaching
    }

    /// Every gesture acted on so far.
    pub fn log(&self) -> &[Step] {
        &self.log
    }

    /// Takes one tracked person's frame; `candidates` lists the entities a slot's
    /// pointing may choose (those of its kind). What a gesture it completed did.
    pub fn frame(
        &mut self,
        frame: &Frame,
        candidates: impl Fn(&Slot) -> Vec<Candidate>,
    ) -> Option<&Step> {
        let recognised = self.recogniser.update(frame);
        if self.recogniser.instructor() == Some(frame.person) {
            self.instructor_at = Some((frame.at(Joint::Torso), frame.t));
        }
        let recognised = recognised?;
        let pointing = &self.pointing;
        let outcomes = self.teaching.on(&recognised, |ray, slot| {
            choose(ray, &candidates(slot), pointing)
        });
        if self.teaching.following() && self.follower.is_none() {
            self.follower = Some(Follower::new(self.follow.clone()));
        } else if !self.teaching.following() {
            self.follower = None;
        }
        self.log.push(Step {
            recognised,
            outcomes,
        });
        self.log.last()
    }

    /// The base's velocity command at `t` for a base at `base`: following the
    /// instructor while follow-me is on and they were seen within the last
    /// `lost_after` seconds, standing still otherwise.
    pub fn drive_command(&mut self, base: &Isometry, t: Real, lost_after: Real) -> BaseVelocity {
        match (&mut self.follower, self.instructor_at) {
            (Some(f), Some((at, seen))) if t - seen <= lost_after => f.command(base, &at, t),
            _ => BaseVelocity::default(),
        }
    }
}
