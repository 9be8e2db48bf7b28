//! Scripted disturbances: things that happen to the world behind the robot's back, on
//! time or on a trigger.

use serde::Deserialize;
use skillhost_robot::Real;

/// When a disturbance fires.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Trigger {
    /// When the simulated clock passes this time [s] (checked at each primitive).
    At(Real),
    /// Halfway through the n-th navigation (1-based).
    WhileDriving(usize),
    /// After the n-th skill execution finished (1-based; the host reports skill ends).
    AfterSkill(usize),
}

/// What it does.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "action", rename_all = "kebab-case")]
pub enum Action {
    /// Takes the item out of the gripper (a person takes it away).
    RemoveHeld,
    /// Takes an item out of the world (from a location or the rack).
    RemoveItem {
        /// The item.
        item: String,
    },
    /// Moves an item onto another fixture's surface.
    MoveItem {
        /// The item.
        item: String,
        /// The fixture.
        to: String,
        /// Position on the surface relative to its centre [m].
        #[serde(default)]
        at: [Real; 2],
    },
    /// Puts a new box on a fixture.
    AddBox {
        /// Its id (and QR code).
        id: String,
        /// The fixture.
        on: String,
        /// Position on the surface relative to its centre [m].
        #[serde(default)]
        at: [Real; 2],
        /// Whether it is full.
        #[serde(default = "yes")]
        full: bool,
    },
}

fn yes() -> bool {
    true
}

/// One scripted disturbance.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Disturbance {
    /// When.
    pub when: Trigger,
    /// What.
    #[serde(flatten)]
    pub action: Action,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(rename = "disturbance")]
    disturbances: Vec<Disturbance>,
}

/// Parses a disturbance file:
///
/// ```toml
/// [[disturbance]]
/// when = { while-driving = 2 }
/// action = "remove-held"
///
/// [[disturbance]]
/// when = { at = 30.0 }
/// action = "add-box"
/// id = "BOX-9"
/// on = "WORKSTATION"
/// ```
pub fn parse(text: &str, path: &std::path::Path) -> crate::Result<Vec<Disturbance>> {
    let f: File = toml::from_str(text).map_err(|e| crate::Error::toml(path, e))?;
    Ok(f.disturbances)
}
