//! The write scope of one execution: a skill may write only the entities that are its
//! business — the ones it was given as arguments, the robot, what stands at an
//! argument (a location's contents, as the model's `at` query places them), what all those carry or are carried by (`holding`,
//! `attached`, transitively), the entities it created and the ones its perception
//! reported during the execution. Anything else (rewriting
//! `SHELF-1` from a `pick-up BOX-1`, removing `FEEDER`) is refused with an error that
//! names the entity.

use skillhost_world::math::Vector;
use skillhost_world::{ATTACHED, Change, HOLDING, Query, View};
use std::collections::{BTreeMap, BTreeSet};

/// Something the execution's perception reported: an entity it names (a code's
/// payload) or, for a detection by object model, the model's entity within `reach` of
/// where it was seen. Resolved only when a write needs it, so looking costs nothing.
#[derive(Debug, Clone)]
pub(crate) struct Seen {
    /// The code's payload or the object database's label.
    pub label: Option<String>,
    /// Where it was seen (world frame).
    pub at: Vector,
    /// How far from there an entity counts as the one seen [m].
    pub reach: f64,
}

impl Seen {
    fn is(&self, id: &str, world: &dyn View) -> bool {
        self.label.as_deref() == Some(id)
            || world
                .get(id)
                .is_some_and(|e| (e.pose.translation.vector - self.at).norm() <= self.reach)
    }
}

/// What one execution may write.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scope {
    writable: BTreeSet<String>,
    robot: String,
}

/// Whether `change` touches only `arguments` (and, for a relation, the robot), so that
/// it is in the scope without building it: the common case (a pick writes its object
/// and `holding(robot, object)`), which then costs no query of the model. `robot` is
/// asked only for relations.
pub(crate) fn plainly_allowed(
    change: &Change,
    arguments: &[String],
    robot: impl FnOnce() -> String,
) -> bool {
    let given = |id: &str| arguments.iter().any(|a| a == id);
    match change {
        Change::AddEntity { .. } => true,
        Change::RemoveEntity { id }
        | Change::SetPose { id, .. }
        | Change::SetAttribute { id, .. }
        | Change::RemoveAttribute { id, .. } => given(id),
        Change::AddRelation { relation } | Change::RemoveRelation { relation } => {
            let (s, o) = (given(&relation.subject), given(&relation.object));
            (s && o)
                || ((s || o) && {
                    let robot = robot();
                    relation.subject == robot || relation.object == robot
                })
        }
    }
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

    /// Whether `id` is writable: in the scope, or perceived (then it joins the scope,
    /// so that moving it away keeps it writable).
    fn check(
        &mut self,
        id: &str,
        what: &str,
        seen: &[Seen],
        world: &dyn View,
    ) -> Result<(), String> {
        if self.writable.contains(id) {
            Ok(())
        } else if seen.iter().any(|s| s.is(id, world)) {
            self.writable.insert(id.to_string());
            Ok(())
        } else {
            Err(format!(
                "{what} `{id}` is outside this skill's write scope: a skill writes only \
                 its arguments, the robot, what they carry, and entities it created or \
                 perceived in this execution"
            ))
        }
    }

    /// `Err` with the reason when `change` is outside the scope; `seen` is what the
    /// execution perceived so far, `world` the model as the execution sees it.
    pub fn allows(
        &mut self,
        change: &Change,
        seen: &[Seen],
        world: &dyn View,
    ) -> Result<(), String> {
        match change {
            Change::AddEntity { .. } => Ok(()),
            Change::RemoveEntity { id } if *id == self.robot => {
                Err(format!("the robot `{id}` cannot be removed by a skill"))
            }
            Change::RemoveEntity { id } => self.check(id, "removing", seen, world),
            Change::SetPose { id, .. }
            | Change::SetAttribute { id, .. }
            | Change::RemoveAttribute { id, .. } => self.check(id, "writing", seen, world),
            // A carrying relation makes one end move with the other: both must be the
            // skill's business, or `attached(SHELF-1, robot)` and a drive would move
            // the shelf.
            Change::AddRelation { relation } | Change::RemoveRelation { relation }
                if relation.name == HOLDING || relation.name == ATTACHED =>
            {
                self.check(&relation.subject, "carrying relation on", seen, world)?;
                self.check(&relation.object, "carrying relation on", seen, world)
            }
            Change::AddRelation { relation } | Change::RemoveRelation { relation } => {
                if self
                    .check(&relation.subject, "relating", seen, world)
                    .is_ok()
                {
                    Ok(())
                } else {
                    self.check(
                        &relation.object,
                        &format!("relating `{}` to", relation.subject),
                        seen,
                        world,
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
        let mut s = Scope::new(&w, "robot", ["BOX-1"]);
        for id in ["BOX-1", "robot", "RACK", "BOX-2"] {
            assert!(s.allows(&set(id), &[], &w).is_ok(), "{id}");
        }
        let e = s.allows(&set("SHELF-1"), &[], &w).unwrap_err();
        assert!(
            e.contains("`SHELF-1` is outside this skill's write scope"),
            "{e}"
        );
        assert!(
            s.allows(&Change::RemoveEntity { id: "robot".into() }, &[], &w)
                .unwrap_err()
                .contains("cannot be removed")
        );
    }

    #[test]
    fn a_carrying_relation_needs_both_ends_in_scope() {
        let w = world();
        let mut s = Scope::new(&w, "robot", ["BOX-1"]);
        let attach = |subject: &str| Change::AddRelation {
            relation: Relation::new(ATTACHED, subject, "robot"),
        };
        // A box it was given onto the robot: yes; the shelf onto the robot: no (a drive
        // would carry the shelf along).
        assert!(s.allows(&attach("BOX-1"), &[], &w).is_ok());
        let e = s.allows(&attach("SHELF-1"), &[], &w).unwrap_err();
        assert!(e.contains("`SHELF-1`"), "{e}");
        // Other relations need one end in scope.
        let near = Change::AddRelation {
            relation: Relation::new("near", "BOX-1", "SHELF-1"),
        };
        assert!(s.allows(&near, &[], &w).is_ok());
    }

    #[test]
    fn what_perception_reported_joins_the_scope_when_written() {
        let w = world();
        let mut s = Scope::new(&w, "robot", ["BOX-1"]);
        assert!(s.allows(&set("SHELF-1"), &[], &w).is_err());
        // A code names it, or a detection by model saw something where it stands.
        let by_code = Seen {
            label: Some("SHELF-1".into()),
            at: Vector::zeros(),
            reach: 0.1,
        };
        assert!(s.allows(&set("SHELF-1"), &[by_code], &w).is_ok());
        // Once written it stays writable, wherever it is now.
        assert!(s.allows(&set("SHELF-1"), &[], &w).is_ok());
        let mut s = Scope::new(&w, "robot", ["BOX-1"]);
        let shelf = w.get("SHELF-1").unwrap().pose.translation.vector;
        let near = |d: f64| Seen {
            label: None,
            at: shelf + Vector::new(d, 0.0, 0.0),
            reach: 0.1,
        };
        assert!(s.allows(&set("SHELF-1"), &[near(0.5)], &w).is_err());
        assert!(s.allows(&set("SHELF-1"), &[near(0.05)], &w).is_ok());
    }

    #[test]
    fn writes_to_the_arguments_alone_need_no_scope() {
        let args = vec!["BOX-1".to_string()];
        let robot = || "robot".to_string();
        assert!(plainly_allowed(&set("BOX-1"), &args, robot));
        assert!(!plainly_allowed(&set("SHELF-1"), &args, robot));
        let holding = |s: &str, o: &str| Change::AddRelation {
            relation: Relation::new(HOLDING, s, o),
        };
        assert!(plainly_allowed(&holding("robot", "BOX-1"), &args, robot));
        assert!(!plainly_allowed(&holding("robot", "BOX-2"), &args, robot));
        assert!(!plainly_allowed(
            &Change::RemoveEntity { id: "robot".into() },
            &args,
            robot
        ));
    }
}
