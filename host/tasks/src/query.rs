//! Entity queries: "the full box at WAREHOUSE", `{ kind = "box", at = "WAREHOUSE", full =
//! true }`, as a step argument (the first match) or the set a `foreach` runs over.

use serde::Serialize;
use skillhost_world::{HOLDING, Query, Value, View};

/// "The full box at WAREHOUSE": `{ kind = "box", at = "WAREHOUSE", full = true }`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EntityQuery {
    /// Kind or a sub-kind of it.
    pub kind: Option<String>,
    /// At this location (position inside its footprint); `?name` is a loop variable
    /// bound by an enclosing `foreach`.
    pub at: Option<String>,
    /// Held by a robot (`holding(robot, it)`), or not.
    pub held: Option<bool>,
    /// Attributes with exactly these values (every other key of the table).
    pub attributes: Vec<(String, Value)>,
}

impl std::fmt::Display for EntityQuery {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the")?;
        for (name, value) in &self.attributes {
            match value {
                Value::Bool(true) => write!(f, " {name}")?,
                Value::Bool(false) => write!(f, " not-{name}")?,
                v => write!(f, " {name}={v}")?,
            }
        }
        write!(f, " {}", self.kind.as_deref().unwrap_or("entity"))?;
        match self.held {
            Some(true) => write!(f, " held")?,
            Some(false) => write!(f, " not held")?,
            None => {}
        }
        if let Some(at) = &self.at {
            write!(f, " at {at}")?;
        }
        Ok(())
    }
}

impl EntityQuery {
    /// The ids of the matching entities, in id order.
    pub fn matches(&self, world: &dyn View) -> Result<Vec<String>, String> {
        let q = Query {
            kind: self.kind.clone(),
            at: self.at.clone(),
            ..Query::default()
        };
        let found = world.find(&q).map_err(|e| e.to_string())?;
        let mut ids: Vec<String> = found
            .into_iter()
            .filter(|e| {
                self.attributes
                    .iter()
                    .all(|(n, v)| e.attribute(n).is_some_and(|a| same(a, v)))
                    && self.held.is_none_or(|h| {
                        h != world.relations(Some(HOLDING), None, Some(&e.id)).is_empty()
                    })
            })
            .map(|e| e.id.clone())
            .collect();
        ids.sort();
        Ok(ids)
    }
}

/// Attribute equality, numbers compared by value (`1` matches `1.0`).
fn same(a: &Value, b: &Value) -> bool {
    let num = |v: &Value| match v {
        Value::Int(i) => Some(*i as f64),
        Value::Number(x) => Some(*x),
        _ => None,
    };
    match (num(a), num(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

impl EntityQuery {
    /// Reads a query table; `name` (the parameter, or `foreach`) prefixes messages.
    pub(crate) fn from_table(name: &str, t: &toml::Table) -> Result<EntityQuery, String> {
        let mut q = EntityQuery {
            kind: None,
            at: None,
            held: None,
            attributes: Vec::new(),
        };
        for (k, v) in t {
            match (k.as_str(), v) {
                ("kind", toml::Value::String(s)) => q.kind = Some(s.clone()),
                ("at", toml::Value::String(s)) => q.at = Some(s.clone()),
                ("held", toml::Value::Boolean(b)) => q.held = Some(*b),
                ("held", _) => return Err(format!("`{name}.held` must be true or false")),
                ("kind" | "at", _) => return Err(format!("`{name}.{k}` must be a string")),
                _ => match attribute_value(v) {
                    Some(a) => q.attributes.push((k.clone(), a)),
                    None => {
                        return Err(format!(
                            "`{name}.{k}`: an attribute must be a boolean, number or string"
                        ));
                    }
                },
            }
        }
        Ok(q)
    }

    /// The query with a loop variable in `at` (`at = "?shelf"`) replaced by its entity.
    pub(crate) fn bound(&self, env: &[(String, String)]) -> EntityQuery {
        let mut q = self.clone();
        if let Some(at) = &self.at
            && let Some(var) = at.strip_prefix('?')
            && let Some((_, id)) = env.iter().rev().find(|(n, _)| n == var)
        {
            q.at = Some(id.clone());
        }
        q
    }
}

/// A TOML value as a world-model attribute value (boolean, integer, float, string);
/// `None` for tables, arrays and dates. Task queries and conformance cases share it.
pub fn attribute_value(v: &toml::Value) -> Option<Value> {
    Some(match v {
        toml::Value::Boolean(b) => Value::Bool(*b),
        toml::Value::Integer(i) => Value::Int(*i),
        toml::Value::Float(x) => Value::Number(*x),
        toml::Value::String(s) => Value::Text(s.clone()),
        _ => return None,
    })
}
