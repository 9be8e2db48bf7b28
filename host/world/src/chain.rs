//! Carrying chains seen through a transaction: who carries an entity, and how deep a
//! chain of carriers goes. Each carrying relation keeps its entity within
//! [`MAX_CARRY_DISTANCE`] of its carrier (when made and at every later pose) and chains
//! are at most [`MAX_CARRY_DEPTH`] deep, so nothing carried is ever farther than their
//! product from the robot (or whatever heads the chain): the next drive can always
//! carry everything along without leaving the world's bounds.

use crate::change::Overlay;
use crate::entity::Relation;
use crate::model::View as _;
use crate::valid::MAX_CARRY_DISTANCE;
use skillhost_contract::{ATTACHED, HOLDING};
use std::collections::BTreeSet;

/// The deepest chain of carriers: a robot holding a box on a rack that is attached to
/// it is 2 deep.
pub const MAX_CARRY_DEPTH: usize = 8;

impl Overlay<'_> {
    /// Who carries `id` directly: `c` of every `attached(id, c)` and `holding(c, id)`.
    pub(crate) fn carriers_of(&self, id: &str) -> Vec<String> {
        let (base, tx) = self.parts();
        let mut out = BTreeSet::new();
        for set in [&base.relations, &tx.added] {
            let from = Relation::new(ATTACHED, id, "");
            for r in set
                .range(from..)
                .take_while(|r| r.name == ATTACHED && r.subject == id)
            {
                out.insert(r.object.clone());
            }
            // `holding` is keyed by its carrier: a scan of the (few) holding relations.
            for r in set
                .range(Relation::new(HOLDING, "", "")..)
                .take_while(|r| r.name == HOLDING)
                .filter(|r| r.object == id)
            {
                out.insert(r.subject.clone());
            }
        }
        // Only those that hold through the transaction.
        out.retain(|c| {
            self.holds(&Relation::new(ATTACHED, id, c))
                || self.holds(&Relation::new(HOLDING, c, id))
        });
        out.into_iter().collect()
    }

    /// The longest chain of carriers above `id` (0: nothing carries it), and whether
    /// `target` is among them. Stops counting past [`MAX_CARRY_DEPTH`].
    pub(crate) fn carriers_above(&self, id: &str, target: &str) -> (usize, bool) {
        let mut level = vec![id.to_string()];
        let mut seen = BTreeSet::from([id.to_string()]);
        let (mut depth, mut found) = (0, false);
        while !level.is_empty() && depth <= MAX_CARRY_DEPTH {
            let next: Vec<String> = level
                .iter()
                .flat_map(|e| self.carriers_of(e))
                .filter(|c| seen.insert(c.clone()))
                .collect();
            found |= next.iter().any(|c| c == target);
            if next.is_empty() {
                break;
            }
            depth += 1;
            level = next;
        }
        (depth, found)
    }

    /// The longest chain carried below `id` (0: it carries nothing). Stops counting past
    /// [`MAX_CARRY_DEPTH`].
    pub(crate) fn carried_below(&self, id: &str) -> usize {
        let mut level = vec![id.to_string()];
        let mut seen = BTreeSet::from([id.to_string()]);
        let mut depth = 0;
        while depth <= MAX_CARRY_DEPTH {
            let next: Vec<String> = level
                .iter()
                .flat_map(|e| self.carried_by(e))
                .filter(|c| seen.insert(c.clone()))
                .collect();
            if next.is_empty() {
                break;
            }
            depth += 1;
            level = next;
        }
        depth
    }
}

/// Whether `a` and `b` are near enough for one to carry the other, or how far apart.
pub(crate) fn too_far(a: &crate::Entity, b: &crate::Entity) -> Option<f64> {
    let d = (a.pose.translation.vector - b.pose.translation.vector).norm();
    (d > MAX_CARRY_DISTANCE).then_some(d)
}
