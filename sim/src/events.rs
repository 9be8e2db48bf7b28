//! The simulator's event log: every primitive, with simulated time. Same scenario,
//! profile, seed and commands → byte-identical log.

use serde::{Deserialize, Serialize};
use skillhost_robot::Real;

/// One thing that happened in the simulation, stamped with the simulated clock [s].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "kebab-case")]
pub enum Event {
    /// The simulation started.
    Start {
        /// Profile name.
        profile: String,
        /// Scenario name.
        scenario: String,
        /// Random seed.
        seed: u64,
        /// True base pose `[x, y, yaw]`.
        base: [Real; 3],
    },
    /// An arm motion completed.
    Arm {
        /// Clock at the end [s].
        t: Real,
        /// `planned` or `blind`.
        strategy: String,
        /// True tool position at the end.
        tool: [Real; 3],
        /// Joint-space way-points used (planned motion).
        waypoints: usize,
        /// Duration [s].
        duration: Real,
    },
    /// A blind motion stopped on a collision.
    Collision {
        /// Clock [s].
        t: Real,
        /// What was hit.
        with: String,
        /// True tool position at the stop.
        tool: [Real; 3],
    },
    /// A guarded motion ended.
    Guarded {
        /// Clock [s].
        t: Real,
        /// Distance travelled [m].
        travelled: Real,
        /// Why it stopped.
        stopped_by: String,
    },
    /// The gripper moved.
    Gripper {
        /// Clock [s].
        t: Real,
        /// Width [m].
        width: Real,
        /// `open`, `holding`, `no-part`.
        state: String,
        /// The item now held, if any.
        holding: Option<String>,
    },
    /// An item was let go and came to rest.
    Release {
        /// Clock [s].
        t: Real,
        /// The item.
        item: String,
        /// What it rests on (`floor` if nothing).
        on: String,
        /// Where its centre came to rest (true frame).
        at: [Real; 3],
    },
    /// The base drove.
    Drive {
        /// Clock at arrival [s].
        t: Real,
        /// Way-points driven (true positions).
        path: Vec<[Real; 2]>,
        /// Path length [m].
        distance: Real,
        /// Duration [s].
        duration: Real,
        /// True arrival pose `[x, y, yaw]`.
        arrived: [Real; 3],
    },
    /// A held box was tipped over a feeder and emptied into it.
    Pour {
        /// Clock [s].
        t: Real,
        /// The box.
        item: String,
        /// The feeder.
        into: String,
    },
    /// A machine's push button switched.
    Button {
        /// Clock [s].
        t: Real,
        /// The machine.
        machine: String,
        /// How far the cap was pushed [m].
        depth: Real,
    },
    /// Perception ran.
    Detect {
        /// Clock [s].
        t: Real,
        /// Labels (or kinds) seen.
        seen: Vec<String>,
    },
    /// A scripted disturbance happened.
    Disturbance {
        /// Clock [s].
        t: Real,
        /// What it did.
        what: String,
    },
    /// A decision of the host (e.g. the execution monitor's plans and replans).
    Host {
        /// Clock [s].
        t: Real,
        /// Who decided.
        source: String,
        /// What, and why.
        message: String,
    },
}

/// Rounds to 0.1 mm / 0.1 ms so logs stay readable; determinism does not depend on it.
pub(crate) fn r(v: Real) -> Real {
    (v * 1e4).round() / 1e4
}

/// Serialises events as JSON lines.
pub fn to_json_lines(events: &[Event]) -> String {
    let mut s = String::new();
    for e in events {
        s.push_str(&serde_json::to_string(e).expect("events serialise"));
        s.push('\n');
    }
    s
}

/// Reads JSON lines back (for `skillhost sim render --run`).
pub fn from_json_lines(text: &str) -> Result<Vec<Event>, String> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| serde_json::from_str(l).map_err(|e| format!("line {}: {e}", i + 1)))
        .collect()
}
