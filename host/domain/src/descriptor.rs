//! Skill descriptors as the host receives them, and their validation.

use crate::ast::{Condition, Effect, NumExpr};
use crate::check::{Checker, Scope};
use crate::error::DescriptorError;
use crate::parse::{is_kebab, parse_effect, parse_num_expr, parse_preconditions};
use crate::vocabulary::Vocabulary;
use serde::{Deserialize, Serialize};
use skillhost_world::Kinds;

/// The parameter type of numeric parameters.
pub const NUMBER_TYPE: &str = "number";

/// One parameter of a skill.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parameter {
    /// Kebab-case name.
    pub name: String,
    /// A kind, or `number`.
    pub type_name: String,
    /// For people.
    pub description: String,
}

impl Parameter {
    /// A parameter.
    pub fn new(name: &str, type_name: &str, description: &str) -> Parameter {
        Parameter {
            name: name.into(),
            type_name: type_name.into(),
            description: description.into(),
        }
    }
}

/// A skill's descriptor, fields as the WIT `descriptor` record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Descriptor {
    /// Kebab-case skill name.
    pub name: String,
    /// Semantic version.
    pub version: String,
    /// One line.
    pub summary: String,
    /// Parameters in task order.
    pub parameters: Vec<Parameter>,
    /// Condition source.
    pub preconditions: String,
    /// Effect source.
    pub effects: String,
    /// Numeric expression source.
    pub cost: String,
    /// Required capabilities (kebab-case names).
    pub capabilities: Vec<String>,
}

/// A descriptor whose every field passed validation, with its expressions parsed.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedDescriptor {
    /// The descriptor as given.
    pub descriptor: Descriptor,
    /// The parsed version.
    pub version: semver::Version,
    /// Parsed preconditions, checked before the skill runs (without the hold
    /// conditions).
    pub preconditions: Condition,
    /// Hold conditions, `(over all C)` in the preconditions: what must stay true while
    /// the skill runs; the host checks them before execution and after every motion.
    pub holds: Vec<Condition>,
    /// Parsed effects.
    pub effects: Effect,
    /// Parsed cost.
    pub cost: NumExpr,
}

/// Longest summary accepted [characters].
const MAX_SUMMARY: usize = 200;
/// Longest expression source accepted [bytes].
const MAX_EXPRESSION: usize = 16 * 1024;
/// Most parameters a skill may declare: each entity parameter multiplies the calls the
/// planner must consider (the shipped skills take at most 4).
pub const MAX_PARAMETERS: usize = 6;

fn field(field: impl Into<String>, message: impl Into<String>) -> DescriptorError {
    DescriptorError::Field {
        field: field.into(),
        message: message.into(),
    }
}

/// The predicate the host senses for hold conditions instead of reading the model.
const SENSED: &str = "grasping";

/// Whether `name` is read or changed by any of `conditions` or `effect`.
fn mentions(name: &str, conditions: &[&Condition], effect: &Effect) -> bool {
    let mut used = std::collections::BTreeSet::new();
    conditions.iter().for_each(|c| c.symbols(&mut used));
    effect.symbols(&mut used);
    used.contains(name)
}

impl Descriptor {
    /// Checks every field: kebab-case names, semver version, a one-line summary,
    /// unique parameters of known kinds, and expressions that parse and type-check
    /// against `vocab` and `kinds`.
    pub fn validate(
        &self,
        vocab: &Vocabulary,
        kinds: &Kinds,
    ) -> Result<CheckedDescriptor, DescriptorError> {
        if !is_kebab(&self.name) || self.name.len() > 64 {
            return Err(field(
                "name",
                format!(
                    "{:?} must be kebab-case (a-z, 0-9, -), at most 64 characters",
                    self.name
                ),
            ));
        }
        let version = semver::Version::parse(&self.version).map_err(|e| {
            field(
                "version",
                format!("{:?} is not a semantic version: {e}", self.version),
            )
        })?;
        let summary = self.summary.trim();
        if summary.is_empty() || summary.chars().count() > MAX_SUMMARY || summary.contains('\n') {
            return Err(field(
                "summary",
                format!("must be one non-empty line of at most {MAX_SUMMARY} characters"),
            ));
        }
        if self.parameters.len() > MAX_PARAMETERS {
            return Err(field(
                "parameters",
                format!(
                    "{} parameters: a skill takes at most {MAX_PARAMETERS} (each entity parameter multiplies the calls a planner must consider)",
                    self.parameters.len()
                ),
            ));
        }
        let mut scope: Scope = Vec::new();
        for (i, p) in self.parameters.iter().enumerate() {
            let at = |part: &str| format!("parameters[{i}].{part}");
            if !is_kebab(&p.name) {
                return Err(field(
                    at("name"),
                    format!("{:?} must be kebab-case", p.name),
                ));
            }
            if scope.iter().any(|(n, _)| *n == p.name) {
                return Err(field(at("name"), format!("`{}` is declared twice", p.name)));
            }
            if p.type_name != NUMBER_TYPE && !kinds.contains(&p.type_name) {
                return Err(field(
                    at("type-name"),
                    format!(
                        "unknown type `{}`: use `number` or a kind ({})",
                        p.type_name,
                        kinds.all().collect::<Vec<_>>().join(", ")
                    ),
                ));
            }
            if p.description.trim().is_empty() {
                return Err(field(
                    at("description"),
                    format!("parameter `{}` needs a description", p.name),
                ));
            }
            scope.push((p.name.clone(), p.type_name.clone()));
        }
        for (i, c) in self.capabilities.iter().enumerate() {
            if !is_kebab(c) {
                return Err(field(
                    format!("capabilities[{i}]"),
                    format!("{c:?} is not a capability name"),
                ));
            }
        }
        for (name, src) in [
            ("preconditions", &self.preconditions),
            ("effects", &self.effects),
            ("cost", &self.cost),
        ] {
            if src.len() > MAX_EXPRESSION {
                return Err(field(
                    name,
                    format!(
                        "{} bytes is longer than the {MAX_EXPRESSION} allowed",
                        src.len()
                    ),
                ));
            }
        }
        let expr = |f: &'static str| move |error| DescriptorError::Expression { field: f, error };
        let (pre, holds) =
            parse_preconditions(&self.preconditions).map_err(expr("preconditions"))?;
        let checker = Checker {
            vocab,
            kinds,
            src: &self.preconditions,
        };
        for c in std::iter::once(&pre).chain(&holds) {
            checker
                .condition(c, &mut scope)
                .map_err(expr("preconditions"))?;
        }
        let eff = parse_effect(&self.effects).map_err(expr("effects"))?;
        Checker {
            vocab,
            kinds,
            src: &self.effects,
        }
        .effect(&eff, &mut scope)
        .map_err(expr("effects"))?;
        if mentions(SENSED, &[&pre], &eff) {
            return Err(field(
                "preconditions",
                format!(
                    "`({SENSED})` is read from the gripper while the skill runs: use it only \
                     in a hold condition, `(over all …)`"
                ),
            ));
        }
        let cost = parse_num_expr(&self.cost).map_err(expr("cost"))?;
        Checker {
            vocab,
            kinds,
            src: &self.cost,
        }
        .num(&cost, &mut scope, true)
        .map_err(expr("cost"))?;
        if let NumExpr::Number(n) = cost
            && n < 0.0
        {
            return Err(field("cost", format!("{n} is negative")));
        }
        Ok(CheckedDescriptor {
            descriptor: self.clone(),
            version,
            preconditions: pre,
            holds,
            effects: eff,
            cost,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pick() -> Descriptor {
        Descriptor {
            name: "pick-up".into(),
            version: "0.1.0".into(),
            summary: "Pick up an item".into(),
            parameters: vec![
                Parameter::new("object", "item", "what"),
                Parameter::new("from", "location", "where"),
            ],
            preconditions: "(and (robot-at ?from) (at ?object ?from) (hand-empty))".into(),
            effects: "(and (holding ?object) (not (at ?object ?from)) (decrease (load ?from) 1))"
                .into(),
            cost: "(if (on-robot ?from) 1 2)".into(),
            capabilities: vec!["arm".into()],
        }
    }

    fn err(d: Descriptor) -> String {
        d.validate(&Vocabulary::default(), &Kinds::default())
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn accepts_the_logistics_pick() {
        assert!(
            pick()
                .validate(&Vocabulary::default(), &Kinds::default())
                .is_ok()
        );
    }

    #[test]
    fn each_mistake_gets_its_own_message() {
        let mut d = pick();
        d.version = "1.0".into();
        assert!(err(d).contains("`version`"));
        let mut d = pick();
        d.parameters[1].type_name = "shelve".into();
        assert!(err(d).contains("parameters[1].type-name"));
        let mut d = pick();
        d.preconditions = "(and (robot-at ?from) (at ?from ?object))".into();
        let m = err(d);
        assert!(
            m.contains("`at` expects kind `item`, but `?from` is of kind `location`"),
            "{m}"
        );
        let mut d = pick();
        d.effects = "(and (holding ?thing))".into();
        assert!(err(d).contains("`?thing` is not a parameter"));
        let mut d = pick();
        d.effects = "(holding ?object ?from)".into();
        assert!(err(d).contains("takes 1 argument"));
        let mut d = pick();
        d.effects = "(flying ?object)".into();
        assert!(err(d).contains("unknown predicate `flying`"));
        let mut d = pick();
        d.effects = "(increase (total-cost) 2)".into();
        assert!(err(d).contains("set by the descriptor's `cost` field"));
        let mut d = pick();
        d.preconditions = "(at BOX-1 ?from)".into();
        assert!(err(d).contains("skills are parametric"));
        let mut d = pick();
        d.cost = "-1".into();
        assert!(err(d).contains("negative"));
        let mut d = pick();
        d.parameters.push(Parameter::new("object", "box", "again"));
        assert!(err(d).contains("declared twice"));
        let mut d = pick();
        for i in 0..6 {
            d.parameters
                .push(Parameter::new(&format!("extra-{i}"), "item", "one more"));
        }
        let m = err(d);
        assert!(m.contains("8 parameters: a skill takes at most 6"), "{m}");
    }

    #[test]
    fn quantified_variables_are_scoped_and_typed() {
        let mut d = pick();
        d.preconditions = "(forall (?b - box) (imply (holding ?b) (empty ?b)))".into();
        assert!(
            d.validate(&Vocabulary::default(), &Kinds::default())
                .is_ok()
        );
        d.preconditions = "(and (forall (?b - box) (empty ?b)) (empty ?b))".into();
        assert!(err(d.clone()).contains("`?b` is not a parameter"));
        d.preconditions = "(forall (?b - boxx) (empty ?b))".into();
        assert!(err(d).contains("unknown kind `boxx`"));
    }

    #[test]
    fn hold_conditions_are_split_from_the_preconditions_and_checked() {
        let mut d = pick();
        d.preconditions =
            "(and (robot-at ?from) (over all (imply (holding ?object) (grasping))))".into();
        let c = d
            .validate(&Vocabulary::default(), &Kinds::default())
            .unwrap();
        assert_eq!(c.preconditions.to_string(), "(and (robot-at ?from))");
        assert_eq!(c.holds.len(), 1);
        assert_eq!(
            c.holds[0].to_string(),
            "(imply (holding ?object) (grasping))"
        );
        d.preconditions = "(over all (holding ?thing))".into();
        assert!(err(d.clone()).contains("`?thing` is not a parameter"));
        d.preconditions = "(over (holding ?object))".into();
        assert!(err(d.clone()).contains("`(over all CONDITION)`"));
        d.preconditions = "(not (over all (holding ?object)))".into();
        assert!(err(d.clone()).contains("only be a top-level part"));
        d.preconditions = "(and (grasping))".into();
        assert!(err(d).contains("only in a hold condition"));
    }

    #[test]
    fn deeply_nested_expressions_are_rejected_with_the_field() {
        let deep = |open: &str, n: usize, inner: &str| open.repeat(n) + inner + &")".repeat(n);
        let limit = format!("nesting deeper than {} levels", crate::MAX_DEPTH);
        // 10^5 levels do not fit in a field at all; 2 000 (12 kB) fit and are too deep.
        for n in [100_000, 2_000] {
            let mut d = pick();
            d.preconditions = deep("(not ", n, "(hand-empty)");
            let e = err(d);
            assert!(e.contains("`preconditions`"), "{e}");
            assert!(n > 2_000 || e.contains(&limit), "{e}");
            let mut d = pick();
            d.effects = deep("(and ", n, "");
            let e = err(d);
            assert!(e.contains("`effects`"), "{e}");
            assert!(n > 2_000 || e.contains(&limit), "{e}");
            let mut d = pick();
            d.cost = deep("(- ", n, "1");
            let e = err(d);
            assert!(e.contains("`cost`"), "{e}");
            assert!(n > 2_000 || e.contains(&limit), "{e}");
        }
    }
}
