//! The predicates and numeric functions descriptors may use.
//!
//! Every one of them is derived from the world model by a documented rule
//! (docs/descriptor-language.md), which is why the vocabulary is the host's and not
//! each skill's: a planner can only reason about facts it can read off the world.

use std::collections::BTreeMap;

/// Parameter kinds of a predicate or function.
#[derive(Debug, Clone, PartialEq)]
pub struct Signature {
    /// Kind of each argument, in order.
    pub params: Vec<String>,
    /// How the host derives it from the world model.
    pub doc: String,
}

/// The predicate and function vocabulary.
#[derive(Debug, Clone, PartialEq)]
pub struct Vocabulary {
    predicates: BTreeMap<String, Signature>,
    functions: BTreeMap<String, Signature>,
}

/// The reserved function that accumulates plan cost; skills set it through `cost`.
pub const TOTAL_COST: &str = "total-cost";

impl Default for Vocabulary {
    fn default() -> Self {
        let sig = |params: &[&str], doc: &str| Signature {
            params: params.iter().map(|s| s.to_string()).collect(),
            doc: doc.into(),
        };
        let predicates = BTreeMap::from([
            (
                "robot-at".into(),
                sig(
                    &["location"],
                    "the robot's base is within tolerance of the location's approach pose",
                ),
            ),
            (
                "at".into(),
                sig(
                    &["item", "location"],
                    "the item's position lies in the location's footprint and it is not held",
                ),
            ),
            (
                "holding".into(),
                sig(&["item"], "relation holding(robot, item)"),
            ),
            (
                "hand-empty".into(),
                sig(&[], "no holding(robot, _) relation"),
            ),
            (
                "grasping".into(),
                sig(
                    &[],
                    "the gripper feels an object between its fingers, as the gripper reports \
                     it while the skill runs; only in hold conditions",
                ),
            ),
            (
                "empty".into(),
                sig(&["entity"], "attribute full = false (boxes, feeders)"),
            ),
            (
                "accepts-full".into(),
                sig(
                    &["location"],
                    "attribute accepts = \"full\": the location stores full boxes",
                ),
            ),
            (
                "accepts-empty".into(),
                sig(
                    &["location"],
                    "attribute accepts = \"empty\": the location stores empty boxes",
                ),
            ),
            (
                "on-robot".into(),
                sig(
                    &["location"],
                    "the location travels with the robot (its rack)",
                ),
            ),
            (
                "calibrated".into(),
                sig(&["location"], "attribute calibrated = true"),
            ),
            (
                "activated".into(),
                sig(&["machine"], "attribute activated = true"),
            ),
        ]);
        let functions = BTreeMap::from([
            (
                "load".into(),
                sig(&["location"], "number of items at the location"),
            ),
            (
                "load-limit".into(),
                sig(
                    &["location"],
                    "floor(location width / box width), or attribute capacity",
                ),
            ),
            (
                TOTAL_COST.into(),
                sig(
                    &[],
                    "accumulated cost of the plan (reserved: set by each skill's cost)",
                ),
            ),
        ]);
        Vocabulary {
            predicates,
            functions,
        }
    }
}

impl Vocabulary {
    /// The predicate's signature.
    pub fn predicate(&self, name: &str) -> Option<&Signature> {
        self.predicates.get(name)
    }

    /// The numeric function's signature.
    pub fn function(&self, name: &str) -> Option<&Signature> {
        self.functions.get(name)
    }

    /// All predicates, sorted by name.
    pub fn predicates(&self) -> impl Iterator<Item = (&str, &Signature)> {
        self.predicates.iter().map(|(k, v)| (k.as_str(), v))
    }

    /// All numeric functions, sorted by name.
    pub fn functions(&self) -> impl Iterator<Item = (&str, &Signature)> {
        self.functions.iter().map(|(k, v)| (k.as_str(), v))
    }
}
