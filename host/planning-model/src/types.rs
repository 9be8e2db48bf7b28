//! The type hierarchy of a problem: the world model's kinds, or a PDDL file's `:types`.

use skillhost_world::Kinds;
use std::collections::BTreeMap;

/// Types and their parents; one root (`entity` for world problems, `object` for PDDL).
#[derive(Debug, Clone, PartialEq)]
pub struct Types {
    parent: BTreeMap<String, Option<String>>,
    root: String,
}

impl Types {
    /// A hierarchy with only `root`.
    pub fn new(root: &str) -> Types {
        Types {
            parent: BTreeMap::from([(root.to_string(), None)]),
            root: root.to_string(),
        }
    }

    /// The world model's kinds.
    pub fn from_kinds(kinds: &Kinds) -> Types {
        let mut t = Types::new("entity");
        // Parents before children: define in order of depth.
        let mut todo: Vec<&str> = kinds.all().filter(|k| *k != "entity").collect();
        todo.sort_by_key(|k| kinds.all().filter(|a| kinds.is_a(k, a)).count());
        for k in todo {
            let ancestors: Vec<&str> = kinds
                .all()
                .filter(|a| *a != k && kinds.is_a(k, a))
                .collect();
            let parent = ancestors
                .iter()
                .find(|a| ancestors.iter().all(|b| kinds.is_a(a, b)))
                .copied()
                .unwrap_or("entity");
            let _ = t.define(k, parent);
        }
        t
    }

    /// Adds `kind` under `parent` (which must exist). Redefining under the same parent is
    /// a no-op; under another one an error.
    pub fn define(&mut self, kind: &str, parent: &str) -> Result<(), String> {
        if !self.parent.contains_key(parent) {
            return Err(format!(
                "type `{kind}`: parent type `{parent}` is not defined"
            ));
        }
        if self.is_a(parent, kind) {
            return Err(format!(
                "type `{kind}` cannot be below itself (via `{parent}`)"
            ));
        }
        match self.parent.get(kind) {
            Some(Some(p)) if p == parent => Ok(()),
            Some(old) => Err(format!(
                "type `{kind}` is already defined under `{}`",
                old.as_deref().unwrap_or("nothing")
            )),
            None => {
                self.parent.insert(kind.into(), Some(parent.into()));
                Ok(())
            }
        }
    }

    /// The root type.
    pub fn root(&self) -> &str {
        &self.root
    }

    /// Whether `kind` is defined (for `(either a b)`: each of its members).
    pub fn contains(&self, kind: &str) -> bool {
        match either(kind) {
            Some(members) => members.into_iter().all(|m| self.parent.contains_key(m)),
            None => self.parent.contains_key(kind),
        }
    }

    /// Whether `kind` is `ancestor` or below it. A union `(either a b)` is below
    /// `ancestor` when all its members are; `kind` is below a union when it is below
    /// one of its members.
    pub fn is_a(&self, kind: &str, ancestor: &str) -> bool {
        if let Some(members) = either(kind) {
            return members.into_iter().all(|m| self.is_a(m, ancestor));
        }
        if let Some(members) = either(ancestor) {
            return members.into_iter().any(|m| self.is_a(kind, m));
        }
        let mut k = Some(kind);
        while let Some(now) = k {
            if now == ancestor {
                return true;
            }
            k = self.parent.get(now).and_then(|p| p.as_deref());
        }
        false
    }

    /// `kind`'s parent (`None` for the root or an unknown type).
    pub fn parent(&self, kind: &str) -> Option<&str> {
        self.parent.get(kind).and_then(|p| p.as_deref())
    }

    /// The unions (`(either …)` names) `kinds` mention, for their member lists.
    pub fn unions<'k>(kinds: impl IntoIterator<Item = &'k str>) -> Vec<String> {
        let mut out: Vec<String> = kinds
            .into_iter()
            .filter(|k| either(k).is_some())
            .map(str::to_string)
            .collect();
        out.sort();
        out.dedup();
        out
    }

    /// Every type, in name order.
    pub fn all(&self) -> impl Iterator<Item = &str> {
        self.parent.keys().map(String::as_str)
    }
}

/// The members of a union type name `(either a b …)`, or `None` for a plain type.
fn either(kind: &str) -> Option<Vec<&str>> {
    let inner = kind.strip_prefix("(either ")?.strip_suffix(')')?;
    Some(inner.split_whitespace().collect())
}
