//! The planning domain: one action per loaded skill, from its checked descriptor.

use skillhost_domain::{CheckedDescriptor, Condition, Effect, NUMBER_TYPE, NumExpr};

/// A skill as a planning action.
#[derive(Debug, Clone, PartialEq)]
pub struct Action {
    /// The skill's name.
    pub name: String,
    /// The skill's version.
    pub version: String,
    /// Typed parameters: (name, kind).
    pub params: Vec<(String, String)>,
    /// Preconditions.
    pub pre: Condition,
    /// Effects.
    pub effect: Effect,
    /// Cost (may depend on the state, e.g. on the rack or not).
    pub cost: NumExpr,
}

/// A loaded skill the planner cannot use, and why.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Excluded {
    /// The skill.
    pub skill: String,
    /// Why.
    pub reason: String,
}

/// The actions the planner may sequence.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Domain {
    /// One per plannable skill, by name.
    pub actions: Vec<Action>,
    /// The loaded skills left out.
    pub excluded: Vec<Excluded>,
}

impl Domain {
    /// The domain of the skills with these descriptors. A skill with a `number`
    /// parameter is left out (the planner chooses entities, not coordinates); so is one
    /// whose effects are empty (it cannot bring a goal closer).
    pub fn from_skills<'a>(skills: impl IntoIterator<Item = &'a CheckedDescriptor>) -> Domain {
        let mut d = Domain::default();
        for s in skills {
            let name = s.descriptor.name.clone();
            if let Some(p) = s
                .descriptor
                .parameters
                .iter()
                .find(|p| p.type_name == NUMBER_TYPE)
            {
                d.excluded.push(Excluded {
                    skill: name,
                    reason: format!(
                        "parameter `{}` is a number; the planner binds entities only",
                        p.name
                    ),
                });
                continue;
            }
            if s.effects == Effect::And(Vec::new()) {
                d.excluded.push(Excluded {
                    skill: name,
                    reason: "it declares no effects".into(),
                });
                continue;
            }
            d.actions.push(Action {
                name,
                version: s.version.to_string(),
                params: s
                    .descriptor
                    .parameters
                    .iter()
                    .map(|p| (p.name.clone(), p.type_name.clone()))
                    .collect(),
                pre: s.preconditions.clone(),
                effect: s.effects.clone(),
                cost: s.cost.clone(),
            });
        }
        d.actions.sort_by(|a, b| a.name.cmp(&b.name));
        d
    }
}

impl Domain {
    /// How this domain differs from `old` for planning, one line per skill, e.g.
    /// "versioned 1.0.0 → 2.0.0: effects" or "press-button 0.1.0 added". Versions
    /// alone do not count: a new version with the same parameters, preconditions,
    /// effects and cost plans the same.
    pub fn changes_from(&self, old: &Domain) -> Vec<String> {
        let mut out = Vec::new();
        for a in &self.actions {
            match old.actions.iter().find(|o| o.name == a.name) {
                None => out.push(format!("{} {} added", a.name, a.version)),
                Some(o) => {
                    let parts: Vec<&str> = [
                        (o.params != a.params, "parameters"),
                        (o.pre != a.pre, "preconditions"),
                        (o.effect != a.effect, "effects"),
                        (o.cost != a.cost, "cost"),
                    ]
                    .into_iter()
                    .filter_map(|(changed, what)| changed.then_some(what))
                    .collect();
                    if !parts.is_empty() {
                        out.push(format!(
                            "{} {} → {}: {}",
                            a.name,
                            o.version,
                            a.version,
                            parts.join(", ")
                        ));
                    }
                }
            }
        }
        for o in &old.actions {
            if !self.actions.iter().any(|a| a.name == o.name) {
                out.push(format!("{} {} removed", o.name, o.version));
            }
        }
        out
    }
}
