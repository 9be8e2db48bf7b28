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
//! - [`drive`]: a session driven from a [`skillhost_robot::rig::Rig`] — a skeleton
//!   tracker and a velocity-controlled base: the simulator's scripted instructor
//!   (`skillhost_sim::SimRig`) or a real robot's. This crate does not link the simulator.

#![deny(missing_docs)]

pub mod drive;
pub mod follow;
pub mod fsm;
pub mod pointing;
pub mod recognise;
pub mod session;

pub use drive::Driver;
pub use follow::{FollowSettings, Follower};
pub use fsm::{Outcome, Slot, State, Teaching};
pub use pointing::{Candidate, Choice, PointingSettings, choose};
pub use recognise::{Gesture, Ray, Recognised, Recogniser, Settings};
pub use session::Session;
