//! Which relations make an entity carry another: `attached(child, parent)` and
//! `holding(parent, child)`, indexed by the carrier so that moving it visits only its
//! own relations (a move is O(children), however many relations the model has).

use crate::entity::Relation;
use skillhost_contract::{ATTACHED, HOLDING};
use std::collections::{BTreeMap, BTreeSet};

/// The carrying relations by carrier id.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct CarryIndex(BTreeMap<String, BTreeSet<Relation>>);

/// (carrier, carried) if `r` is a carrying relation.
pub(crate) fn carrying(r: &Relation) -> Option<(&str, &str)> {
    match r.name.as_str() {
        ATTACHED => Some((&r.object, &r.subject)),
        HOLDING => Some((&r.subject, &r.object)),
        _ => None,
    }
}

impl CarryIndex {
    /// Records `r` (ignored unless it is a carrying relation).
    pub(crate) fn insert(&mut self, r: &Relation) {
        if let Some((carrier, _)) = carrying(r) {
            self.0.entry(carrier.into()).or_default().insert(r.clone());
        }
    }

    /// Forgets `r`.
    pub(crate) fn remove(&mut self, r: &Relation) {
        if let Some((carrier, _)) = carrying(r)
            && let Some(set) = self.0.get_mut(carrier)
        {
            set.remove(r);
            if set.is_empty() {
                self.0.remove(carrier);
            }
        }
    }

    /// The carrying relations whose carrier is `id`.
    pub(crate) fn of<'a>(&'a self, id: &str) -> impl Iterator<Item = &'a Relation> + 'a {
        self.0.get(id).into_iter().flatten()
    }
}
