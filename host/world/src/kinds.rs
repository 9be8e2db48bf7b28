//! The kind hierarchy: every kind but `entity` has one parent.

use crate::error::{Result, WorldError};
use std::collections::BTreeMap;

/// The kind hierarchy. [`Kinds::default`] is the factory vocabulary of
/// docs/world-model.md; scenarios may add kinds under existing ones.
#[derive(Debug, Clone, PartialEq)]
pub struct Kinds {
    parent: BTreeMap<String, Option<String>>,
}

impl Default for Kinds {
    fn default() -> Self {
        let mut k = Kinds {
            parent: BTreeMap::from([("entity".to_string(), None)]),
        };
        for (kind, parent) in [
            ("item", "entity"),
            ("box", "item"),
            ("part", "item"),
            ("location", "entity"),
            ("shelf", "location"),
            ("workstation", "location"),
            ("feeder", "location"),
            ("table", "location"),
            ("warehouse", "location"),
            ("platform", "location"),
            ("rack", "location"),
            ("station", "location"),
            ("robot", "entity"),
            ("machine", "entity"),
        ] {
            k.define(kind, parent)
                .expect("the default vocabulary is well-formed");
        }
        k
    }
}

impl Kinds {
    /// Adds `kind` under `parent`. Redefining a kind under the same parent is a no-op.
    pub fn define(&mut self, kind: &str, parent: &str) -> Result<()> {
        crate::validate_name("kind", kind)?;
        if !self.parent.contains_key(parent) {
            return Err(WorldError::InvalidArgument(format!(
                "kind `{kind}`: parent kind `{parent}` is not defined"
            )));
        }
        match self.parent.get(kind) {
            Some(Some(p)) if p == parent => Ok(()),
            Some(old) => Err(WorldError::InvalidArgument(format!(
                "kind `{kind}` is already defined under `{}`",
                old.as_deref().unwrap_or("nothing")
            ))),
            None => {
                self.parent.insert(kind.into(), Some(parent.into()));
                Ok(())
            }
        }
    }

    /// Whether `kind` is defined.
    pub fn contains(&self, kind: &str) -> bool {
        self.parent.contains_key(kind)
    }

    /// Checks that `kind` is defined.
    pub fn check(&self, kind: &str) -> Result<()> {
        if self.contains(kind) {
            Ok(())
        } else {
            Err(WorldError::InvalidArgument(format!(
                "unknown kind `{kind}` (known: {})",
                self.parent.keys().cloned().collect::<Vec<_>>().join(", ")
            )))
        }
    }

    /// Whether `kind` is `ancestor` or below it.
    pub fn is_a(&self, kind: &str, ancestor: &str) -> bool {
        let mut cur = Some(kind);
        while let Some(k) = cur {
            if k == ancestor {
                return true;
            }
            cur = self.parent.get(k).and_then(|p| p.as_deref());
        }
        false
    }

    /// Every kind but the root with its parent, sorted by kind.
    pub fn parents(&self) -> BTreeMap<String, String> {
        self.parent
            .iter()
            .filter_map(|(k, p)| Some((k.clone(), p.clone()?)))
            .collect()
    }

    /// Every defined kind, sorted.
    pub fn all(&self) -> impl Iterator<Item = &str> {
        self.parent.keys().map(String::as_str)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hierarchy() {
        let mut k = Kinds::default();
        assert!(k.is_a("box", "item"));
        assert!(k.is_a("box", "entity"));
        assert!(!k.is_a("box", "location"));
        k.define("klt", "box").unwrap();
        assert!(k.is_a("klt", "item"));
        assert!(k.define("klt", "shelf").is_err());
        assert!(k.define("x", "nope").is_err());
        assert!(k.check("nope").is_err());
    }
}
