//! Teaching by gestures, after the published system: a person in front of the robot
//! becomes its instructor with an attention gesture, then gives each open parameter of
//! a skill sequence by pointing at the entity, makes the robot follow them with a hand
//! on the chest, takes a pointing back with a stop and saves the task with an abort.
//!
//! - [`recognise`]: gestures from a depth-camera skeleton stream
//!   ([`skillhost_robot::skeleton::Frame`]), with the published thresholds, counters and
//!   refractory time;
//! - [`pointing`]: the entity a forearm ray points at, or why none;
//! - [`fsm`]: the teaching state machine over the sequence's open parameters;
//! - [`follow`]: the follow-me PD controller on the base;
//! - [`session`]: the four together, fed one skeleton frame at a time;
//! - [`simulated`]: a session driven by the simulator's scripted instructor
//!   (`skillhost_sim::instructor`) in front of a simulated robot.

#![deny(missing_docs)]

pub mod follow;
pub mod fsm;
pub mod pointing;
pub mod recognise;
pub mod session;
pub mod simulated;

pub use follow::{FollowSettings, Follower};
pub use fsm::{Outcome, Slot, State, Teaching};
pub use pointing::{Candidate, Choice, PointingSettings, choose};
pub use recognise::{Gesture, Ray, Recognised, Recogniser, Settings};
pub use session::Session;
