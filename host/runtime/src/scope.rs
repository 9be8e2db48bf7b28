//! The write scope of one execution: a skill may write only the entities that are its
//! business — the ones it was given as arguments, the robot, what stands at an
//! argument (a location's contents, as the model's `at` query places them), what all those carry or are carried by (`holding`,
//! `attached`, transitively), the entities it created and the ones its perception
//! reported during the execution. Anything else (rewriting
//! `SHELF-1` from a `pick-up BOX-1`, removing `FEEDER`) is refused with an error that
//! names the entity.

use skillhost_world::{ATTACHED, Change, HOLDING, Query, View};
use std::collections::{BTreeMap, BTreeSet};

/// What one execution may write.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scope {
    writable: BTreeSet<String>,
    robot: String,
}

impl Scope {
    /// The scope of an execution with `arguments` (entity ids) on `robot`, seen in
    /// `world`: linear in the model's size (one `at` query per argument, one pass over
    /// the relations).
    pub fn new<'a>(
        world: &dyn View,
        robot: &str,
        arguments: impl IntoIterator<Item = &'a str>,
    ) -> Scope {
        let mut writable: BTreeSet<String> = arguments.into_iter().map(String::from).collect();
        writable.insert(robot.to_string());
        // A location's contents are its business ("pick whatever stands there"): what
        // the model places at an argument (a query error means it is no location).
        let contents: Vec<String> = writable
            .iter()
            .filter_map(|id| world.find(&Query::default().at(id)).ok())
            .flatten()
            .map(|e| e.id.clone())
            .collect();
        writable.extend(contents);
        // What is rigidly connected to a member moves and changes with it: one pass
        // over the relations builds the links both ways, then a walk over them.
        let mut links: BTreeMap<String, Vec<String>> = BTreeMap::new();
        for r in world.all_relations() {
            if r.name == HOLDING || r.name == ATTACHED {
                links
                    .entry(r.subject.clone())
                    .or_default()
                    .push(r.object.clone());
                links.entry(r.object).or_default().push(r.subject);
            }
        }
        let mut todo: Vec<String> = writable.iter().cloned().collect();
        while let Some(id) = todo.pop() {
            for other in links.get(&id).into_iter().flatten() {
                if writable.insert(other.clone()) {
                    todo.push(other.clone());
                }
            }
        }
        Scope {
            writable,
            robot: robot.to_string(),
        }
    }

    /// An entity the execution created.
    pub fn add(&mut self, id: String) {
        self.writable.insert(id);
    }

    /// An entity the execution's perception reported (by its label).
    pub fn perceived(&mut self, label: &str) {
        self.writable.insert(label.to_string());
    }

    fn check(&self, id: &str, what: &str) -> Result<(), String> {
        if self.writable.contains(id) {
            Ok(())
        } else {
            Err(format!(
                "{what} `{id}` is outside this skill's write scope: a skill writes only \
                 its arguments, the robot, what they carry, and entities it created or \
                 perceived in this execution"
            ))
        }
    }

    /// `Err` with the reason when `change` is outside the scope.
    pub fn allows(&self, change: &Change) -> Result<(), String> {
        match change {
            Change::AddEntity { .. } => Ok(()),
            Change::RemoveEntity { id } if *id == self.robot => {
                Err(format!("the robot `{id}` cannot be removed by a skill"))
            }
            Change::RemoveEntity { id } => self.check(id, "removing"),
            Change::SetPose { id, .. }
            | Change::SetAttribute { id, .. }
            | Change::RemoveAttribute { id, .. } => self.check(id, "writing"),
            // A carrying relation makes one end move with the other: both must be the
            // skill's business, or `attached(SHELF-1, robot)` and a drive would move
            // the shelf.
            Change::AddRelation { relation } | Change::RemoveRelation { relation }
                if relation.name == HOLDING || relation.name == ATTACHED =>
            {
                self.check(&relation.subject, "carrying relation on")?;
                self.check(&relation.object, "carrying relation on")
            }
            Change::AddRelation { relation } | Change::RemoveRelation { relation } => {
                if self.writable.contains(&relation.subject) {
                    Ok(())
                } else {
                    self.check(
                        &relation.object,
                        &format!("relating `{}` to", relation.subject),
                    )
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use skillhost_world::math::Isometry;
    use skillhost_world::{Entity, Relation, WorldModel};

    fn world() -> WorldModel {
        let mut w = WorldModel::new();
        // Each entity somewhere of its own: nothing stands at anything else.
        for (i, (id, kind)) in [
            ("robot", "robot"),
            ("RACK", "rack"),
            ("BOX-1", "box"),
            ("BOX-2", "box"),
            ("SHELF-1", "shelf"),
        ]
        .into_iter()
        .enumerate()
        {
            let at = Isometry::translation(3.0 * i as f64, 0.0, 0.5);
            w.insert(Entity::new(id, kind).at(at)).unwrap();
        }
        w.relate(Relation::new(ATTACHED, "RACK", "robot")).unwrap();
        w.relate(Relation::new(ATTACHED, "BOX-2", "RACK")).unwrap();
        w
    }

    fn set(id: &str) -> Change {
        Change::SetAttribute {
            id: id.into(),
            name: "x".into(),
            value: true.into(),
        }
    }

    #[test]
    fn the_scope_covers_arguments_the_robot_and_what_they_carry() {
        let w = world();
        let s = Scope::new(&w, "robot", ["BOX-1"]);
        for id in ["BOX-1", "robot", "RACK", "BOX-2"] {
            assert!(s.allows(&set(id)).is_ok(), "{id}");
        }
        let e = s.allows(&set("SHELF-1")).unwrap_err();
        assert!(
            e.contains("`SHELF-1` is outside this skill's write scope"),
            "{e}"
        );
        assert!(
            s.allows(&Change::RemoveEntity { id: "robot".into() })
                .unwrap_err()
                .contains("cannot be removed")
        );
    }

    #[test]
    fn a_carrying_relation_needs_both_ends_in_scope() {
        let w = world();
        let s = Scope::new(&w, "robot", ["BOX-1"]);
        let attach = |subject: &str| Change::AddRelation {
            relation: Relation::new(ATTACHED, subject, "robot"),
        };
        // A box it was given onto the robot: yes; the shelf onto the robot: no (a drive
        // would carry the shelf along).
        assert!(s.allows(&attach("BOX-1")).is_ok());
        let e = s.allows(&attach("SHELF-1")).unwrap_err();
        assert!(e.contains("`SHELF-1`"), "{e}");
        // Other relations need one end in scope.
        let near = Change::AddRelation {
            relation: Relation::new("near", "BOX-1", "SHELF-1"),
        };
        assert!(s.allows(&near).is_ok());
    }
}
