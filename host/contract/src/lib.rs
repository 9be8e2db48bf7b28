//! The world-model contract: every attribute and relation the host, the planner, the
//! simulator and the skills read or write, named once, and the attribute [`Value`] they
//! exchange.
//!
//! This crate has no dependencies (serde only behind the `serde` feature, which the host
//! turns on), so that the guest SDK (`skillhost-sdk`, for `wasm32-wasip2`) and every
//! host crate use the same names and the same value type.
//!
//! The world model itself is generic (entities with a kind, a pose, a size and typed
//! attributes, plus named relations); what gives it meaning is this vocabulary. A skill
//! that writes these names the way this page says is understood by the planner, the
//! execution monitor, the goal check and every other skill; a skill that invents its own
//! names is free to, but nothing else will read them.
//!
//! # Kinds
//!
//! `entity` is the root; `item` (`box`, `part`), `location` (`shelf`, `workstation`,
//! `feeder`, `table`, `station`, `warehouse`, `platform`, `rack`), `machine` and `robot`
//! are its children. A parameter of kind `location` accepts every location kind.
//!
//! # Where an item is
//!
//! An item is *at* a location when its centre lies in the location's footprint: within
//! half its width and depth of the location's pose, from just under its surface up to its
//! clear height (`size.z`). There is no `at` relation to keep in step: moving an item
//! (the SDK's `world::set_pose`) moves it between locations. The SDK's
//! `world::Query::at` lists what is at a location and `world::location_of` says where
//! an item is.
//!
//! # How the planner reads the model
//!
//! | predicate / fluent | true when |
//! |---|---|
//! | `(at ?i ?l)` | item `?i` is in `?l`'s footprint (above) and not held |
//! | `(holding ?i)` | relation [`HOLDING`]`(robot, ?i)` |
//! | `(hand-empty)` | the robot holds nothing |
//! | `(empty ?b)` | attribute [`FULL`] is `false` |
//! | `(accepts-empty ?l)`, `(accepts-full ?l)` | attribute [`ACCEPTS`] is `"empty"` / `"full"` |
//! | `(on-robot ?l)` | relation [`ATTACHED`]`(?l, robot)` (the rack) |
//! | `(robot-at ?l)` | `?l` is on the robot, or the robot's pose is within [`ROBOT_AT_XY`] and [`ROBOT_AT_YAW`] of `?l`'s approach pose ([`APPROACH_X`], …) |
//! | `(calibrated ?l)` | attribute [`CALIBRATED`] is `true` |
//! | `(activated ?m)` | attribute [`ACTIVATED`] is `true` (machines) |
//! | `(load ?l)` | how many items are at `?l` |
//! | `(load-limit ?l)` | attribute [`CAPACITY`] if set, else how many of the narrowest item fit side by side along the location's longer side |
//!
//! `(grasping)`, for hold conditions only, is read from the gripper, not the model.

/// Relation `holding(ROBOT, ITEM)`: the robot has the item in its gripper. The host
/// moves a held item with the tool.
pub const HOLDING: &str = "holding";
/// Relation `attached(THING, ROBOT)`: the thing travels with the robot (the rack, and
/// through it what stands on it). The host moves attached entities with the robot's pose.
pub const ATTACHED: &str = "attached";

/// Location attributes: the pose the robot's base stands at to work there (world frame,
/// metres). Computed for the robot's footprint when the scenario loads; what a mobile
/// skill drives to (the SDK's `mobile::approach_pose`).
pub const APPROACH_X: &str = "approach-x";
/// See [`APPROACH_X`].
pub const APPROACH_Y: &str = "approach-y";
/// See [`APPROACH_X`]; the heading in radians.
pub const APPROACH_YAW: &str = "approach-yaw";
/// How close the base must stand to a location's approach pose for `(robot-at ?l)` [m].
pub const ROBOT_AT_XY: f64 = 0.10;
/// How close the base's heading must be to the approach pose's for `(robot-at ?l)` [rad].
pub const ROBOT_AT_YAW: f64 = 0.10;

/// Location attribute (text): which boxes it stores, [`ACCEPTS_EMPTY`] or
/// [`ACCEPTS_FULL`].
pub const ACCEPTS: &str = "accepts";
/// [`ACCEPTS`] value: the location stores empty boxes.
pub const ACCEPTS_EMPTY: &str = "empty";
/// [`ACCEPTS`] value: the location stores full boxes.
pub const ACCEPTS_FULL: &str = "full";
/// Location attribute (number): how many fixed places it has (the rack's slots);
/// without it, as many as fit side by side.
pub const CAPACITY: &str = "capacity";
/// Location attribute (bool): a calibration found its true pose (written by
/// `calibrate-at`, which also corrects the pose).
pub const CALIBRATED: &str = "calibrated";
/// Machine attribute (bool): the machine was started (its status light is on).
pub const ACTIVATED: &str = "activated";

/// Item attribute (bool): a box with contents; `false` is the planner's `(empty ?b)`.
pub const FULL: &str = "full";
/// Item attribute (text): the object-database model (`KLT3147`, `cylinder`, …), what a
/// tabletop detector labels it with.
pub const MODEL: &str = "model";
/// Attribute (text): the QR payload printed on an item, or on a location's marker; what
/// a QR detector labels it with.
pub const CODE: &str = "code";

/// Location attributes: where its QR marker is, in the location's surface frame [m].
pub const MARKER_X: &str = "marker-x";
/// See [`MARKER_X`].
pub const MARKER_Y: &str = "marker-y";
/// See [`MARKER_X`].
pub const MARKER_Z: &str = "marker-z";
/// Machine attributes: where its push button's cap top is, in its surface frame [m].
pub const BUTTON_X: &str = "button-x";
/// See [`BUTTON_X`].
pub const BUTTON_Y: &str = "button-y";
/// See [`BUTTON_X`].
pub const BUTTON_Z: &str = "button-z";
/// Machine attributes: where its status light is, in its surface frame [m].
pub const LAMP_X: &str = "lamp-x";
/// See [`LAMP_X`].
pub const LAMP_Y: &str = "lamp-y";
/// See [`LAMP_X`].
pub const LAMP_Z: &str = "lamp-z";

mod value;

pub use value::Value;
