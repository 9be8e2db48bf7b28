//! Follow-me: a PD controller on the base that keeps the instructor ahead at a set
//! distance — forwards on the distance error, turning on the bearing — for a base
//! under velocity control ([`skillhost_robot::Base::drive`]).

use serde::Serialize;
use skillhost_robot::{BaseVelocity, Isometry, Point, Real};

/// The controller's gains and set point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FollowSettings {
    /// Distance kept to the person [m].
    pub distance: Real,
    /// Proportional gain on the distance error [1/s].
    pub kp: Real,
    /// Derivative gain on the distance error [-].
    pub kd: Real,
    /// Proportional gain on the bearing [1/s].
    pub kp_turn: Real,
    /// Derivative gain on the bearing [-].
    pub kd_turn: Real,
    /// Beyond this bearing the base turns in place before it drives [rad].
    pub turn_first: Real,
    /// Fastest it backs away from a person who comes closer [m/s].
    pub max_reverse: Real,
}

impl Default for FollowSettings {
    fn default() -> FollowSettings {
        FollowSettings {
            distance: 1.2,
            kp: 0.9,
            kd: 0.4,
            kp_turn: 1.8,
            kd_turn: 0.2,
            turn_first: 60f64.to_radians(),
            max_reverse: 0.2,
        }
    }
}

/// The follow-me controller; one per following.
#[derive(Debug, Clone)]
pub struct Follower {
    settings: FollowSettings,
    /// The last cycle's distance error, bearing and time.
    last: Option<(Real, Real, Real)>,
}

impl Follower {
    /// A controller with these settings.
    pub fn new(settings: FollowSettings) -> Follower {
        Follower {
            settings,
            last: None,
        }
    }

    /// The settings.
    pub fn settings(&self) -> &FollowSettings {
        &self.settings
    }

    /// The velocity command at time `t` [s] for a base at `base` following a person
    /// whose torso is at `person`.
    pub fn command(&mut self, base: &Isometry, person: &Point, t: Real) -> BaseVelocity {
        let s = &self.settings;
        let local = base.inverse_transform_point(person);
        let range = local.x.hypot(local.y);
        let bearing = local.y.atan2(local.x);
        let error = range - s.distance;
        let (de, db) = match self.last {
            Some((e0, b0, t0)) if t > t0 => ((error - e0) / (t - t0), (bearing - b0) / (t - t0)),
            _ => (0.0, 0.0),
        };
        self.last = Some((error, bearing, t));
        let forward = if bearing.abs() > s.turn_first {
            0.0
        } else {
            // Slower the more the person is off to the side.
            (s.kp * error + s.kd * de).max(-s.max_reverse) * bearing.cos()
        };
        BaseVelocity {
            forward,
            lateral: 0.0,
            turn: s.kp_turn * bearing + s.kd_turn * db,
        }
    }
}
