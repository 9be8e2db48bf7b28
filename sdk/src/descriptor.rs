//! Building a skill's descriptor.

use crate::Capability;
use crate::bindings::exports::skillhost::skill::skill as wit;

/// A parameter declaration.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Kebab-case name (`?name` in expressions).
    pub name: String,
    /// A kind (`item`, `box`, `location`, ...) or `number`.
    pub type_name: String,
    /// What it means.
    pub description: String,
}

/// A skill's descriptor: name, version, parameters, declarative preconditions and
/// effects (docs/descriptor-language.md), cost and required capabilities.
#[derive(Debug, Clone, PartialEq)]
pub struct Descriptor {
    name: String,
    version: String,
    summary: String,
    params: Vec<Param>,
    preconditions: String,
    holds: Vec<String>,
    effects: String,
    cost: String,
    capabilities: Vec<Capability>,
}

impl Descriptor {
    /// A descriptor with no parameters, no conditions, no effects and cost 1.
    pub fn new(name: &str, version: &str, summary: &str) -> Descriptor {
        Descriptor {
            name: name.into(),
            version: version.into(),
            summary: summary.into(),
            params: Vec::new(),
            preconditions: "(and)".into(),
            holds: Vec::new(),
            effects: "(and)".into(),
            cost: "1".into(),
            capabilities: Vec::new(),
        }
    }

    /// Adds a parameter.
    pub fn param(mut self, name: &str, type_name: &str, description: &str) -> Descriptor {
        self.params.push(Param {
            name: name.into(),
            type_name: type_name.into(),
            description: description.into(),
        });
        self
    }

    /// Sets the declarative preconditions (a condition expression).
    pub fn preconditions(mut self, condition: &str) -> Descriptor {
        self.preconditions = condition.into();
        self
    }

    /// Adds a hold condition: a condition that must stay true while the skill runs,
    /// e.g. `(imply (holding ?object) (grasping))` ("what it holds stays in the
    /// gripper"). The host checks it before `execute` and after every arm and base
    /// motion, and ends the skill with "hold condition failed" where it breaks. It goes
    /// into the descriptor's preconditions as `(over all CONDITION)`.
    pub fn holds(mut self, condition: &str) -> Descriptor {
        self.holds.push(condition.into());
        self
    }

    /// Sets the declarative effects (an effect expression).
    pub fn effects(mut self, effect: &str) -> Descriptor {
        self.effects = effect.into();
        self
    }

    /// Sets the cost (a numeric expression).
    pub fn cost(mut self, cost: &str) -> Descriptor {
        self.cost = cost.into();
        self
    }

    /// Requires a robot capability.
    pub fn requires(mut self, capability: Capability) -> Descriptor {
        self.capabilities.push(capability);
        self
    }

    pub(crate) fn into_wit(self) -> wit::Descriptor {
        wit::Descriptor {
            name: self.name,
            version: self.version,
            summary: self.summary,
            parameters: self
                .params
                .into_iter()
                .map(|p| wit::Parameter {
                    name: p.name,
                    type_name: p.type_name,
                    description: p.description,
                })
                .collect(),
            preconditions: if self.holds.is_empty() {
                self.preconditions
            } else {
                let holds: Vec<String> = self
                    .holds
                    .iter()
                    .map(|h| format!("(over all {h})"))
                    .collect();
                format!("(and {} {})", self.preconditions, holds.join(" "))
            },
            effects: self.effects,
            cost: self.cost,
            capabilities: self.capabilities,
        }
    }
}
