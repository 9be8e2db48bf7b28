//! The write scope of one execution: a skill may write only the entities that are its
//! business — the ones it was given as arguments, the robot, what stands at an
//! argument (a location's contents, as the model's `at` query places them), what all those carry or are carried by (`holding`,
//! `attached`, transitively), the entities it created and the ones its perception
//! reported during the execution. Anything else (rewriting
//! `SHELF-1` from a `pick-up BOX-1`, removing `FEEDER`) is refused with an error that
//! names the entity.

use skillhost_world::{ATTACHED, Change, HOLDING, Query, View};
use std::collections::BTreeSet;

/// What one execution may write.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scope {
    writable: BTreeSet<String>,
    robot: String,
}

impl Scope {
    /// The scope of an execution with `arguments` (entity ids) on `robot`, seen in
    /// `world`.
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
        let relations = world.all_relations();
        // What is rigidly connected to a member moves and changes with it.
        let links: Vec<(String, String)> = relations
            .into_iter()
            .filter(|r| r.name == HOLDING || r.name == ATTACHED)
            .map(|r| (r.subject, r.object))
            .collect();
        let mut todo: Vec<String> = writable.iter().cloned().collect();
        while let Some(id) = todo.pop() {
            for (a, b) in &links {
                let other = if *a == id {
                    b
                } else if *b == id {
                    a
                } else {
                    continue;
                };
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
