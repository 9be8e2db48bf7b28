//! Checking a goal against the world itself, not only the model. Before the monitor
//! calls a goal reached, every item the goal depends on must be confirmed: seen where
//! the model has it by a look that covered its place, or held or carried by the robot
//! (its own state). The check drives to each location with the `drive-to` skill, looks
//! (aiming at items the first look did not cover), tries other viewpoints around the
//! location for what is still unseen, searches for items the model lost, and corrects
//! the model by what it sees. What it cannot confirm is returned, so the run ends
//! unverified instead of reached.

use super::look::{Look, look_at};
use super::{Decision, Monitor};
use crate::run::execute_step;
use skillhost_contract as contract;
use skillhost_domain::{Condition, Term};
use skillhost_planning::{ROBOT_AT_TOLERANCE, approach_offset};
use skillhost_robot::GripState;
use skillhost_runtime::{Argument, Context};
use skillhost_world::math::{Isometry, Point, Vector};
use skillhost_world::{ATTACHED, Change, Entity, HOLDING, Query, Value, View};
use std::collections::BTreeMap;

/// What a goal check found.
#[derive(Debug, Default)]
pub(crate) struct GoalCheck {
    /// Corrections made to the world model: the goal must be planned for again.
    pub corrections: Vec<String>,
    /// Facts the goal depends on that no observation confirmed, as sentences.
    pub unconfirmed: Vec<String>,
}

/// Offsets of the extra viewpoints from a location's approach pose, in its frame
/// (x towards the location, y to the left) [m]: back off, then step aside.
const VIEWPOINTS: [(f64, f64); 6] = [
    (-0.3, 0.0),
    (0.0, 0.35),
    (0.0, -0.35),
    (-0.3, 0.35),
    (-0.3, -0.35),
    (-0.6, 0.0),
];

/// The locations of `(at ?x L)` facts in a goal.
pub(crate) fn goal_locations(c: &Condition, out: &mut Vec<String>) {
    match c {
        Condition::Atom(a) if a.name == "at" => {
            if let Some(Term::Const(l)) = a.args.get(1)
                && !out.contains(l)
            {
                out.push(l.clone());
            }
        }
        Condition::And(cs) | Condition::Or(cs) => cs.iter().for_each(|c| goal_locations(c, out)),
        Condition::Imply(a, b) => {
            goal_locations(a, out);
            goal_locations(b, out);
        }
        Condition::Not(c) | Condition::Forall(_, c) | Condition::Exists(_, c) => {
            goal_locations(c, out)
        }
        Condition::Atom(_) | Condition::Same(..) | Condition::Compare(..) => {}
    }
}

/// The entity ids a goal names.
pub(crate) fn goal_ids(c: &Condition, out: &mut Vec<String>) {
    let terms = |ts: &[Term], out: &mut Vec<String>| {
        for t in ts {
            if let Term::Const(id) = t
                && !out.contains(id)
            {
                out.push(id.clone());
            }
        }
    };
    match c {
        Condition::Atom(a) => terms(&a.args, out),
        Condition::Same(a, b) => terms(&[a.clone(), b.clone()], out),
        Condition::And(cs) | Condition::Or(cs) => cs.iter().for_each(|c| goal_ids(c, out)),
        Condition::Imply(a, b) => {
            goal_ids(a, out);
            goal_ids(b, out);
        }
        Condition::Not(c) | Condition::Forall(_, c) | Condition::Exists(_, c) => goal_ids(c, out),
        Condition::Compare(..) => {}
    }
}

/// Locations the robot can drive to and look at (an approach pose, not on the robot),
/// nearest first: (id, distance [m], whether the robot is there now).
fn reachable_locations(ctx: &Context) -> Vec<(String, f64, bool)> {
    let world = ctx.world.read();
    let robot: Option<Entity> = world
        .entities()
        .into_iter()
        .find(|e| world.kinds().is_a(&e.kind, "robot"))
        .cloned();
    let Some(robot) = robot else {
        return Vec::new();
    };
    let mut out: Vec<(String, f64, bool)> = world
        .entities()
        .into_iter()
        .filter(|e| world.kinds().is_a(&e.kind, "location"))
        .filter(|e| {
            world
                .relations(Some(ATTACHED), Some(&e.id), None)
                .is_empty()
        })
        .filter_map(|e| {
            let (d, dyaw) = approach_offset(&robot, e)?;
            let here = d <= ROBOT_AT_TOLERANCE.0 && dyaw <= ROBOT_AT_TOLERANCE.1;
            Some((e.id.clone(), d, here))
        })
        .collect();
    out.sort_by(|a, b| a.1.total_cmp(&b.1));
    out
}

/// Whether the goal quantifies (`forall` / `exists`): then every item counts.
fn quantified(c: &Condition) -> bool {
    match c {
        Condition::Forall(..) | Condition::Exists(..) => true,
        Condition::And(cs) | Condition::Or(cs) => cs.iter().any(quantified),
        Condition::Imply(a, b) => quantified(a) || quantified(b),
        Condition::Not(c) => quantified(c),
        Condition::Atom(_) | Condition::Same(..) | Condition::Compare(..) => false,
    }
}

/// Where an item the goal depends on is, in the model.
enum Whereabouts {
    /// Held in the gripper.
    Held,
    /// Carried by the robot (attached to it or to its rack).
    Carried,
    /// At this location.
    At(String),
    /// At no location the robot can look at.
    Nowhere,
}

/// The items the goal depends on and where the model has them: the ones it names, or
/// every item when it quantifies.
fn relevant_items(ctx: &Context, goal: &Condition) -> Vec<(String, Whereabouts)> {
    let world = ctx.world.read();
    let mut ids = Vec::new();
    goal_ids(goal, &mut ids);
    let everything = quantified(goal);
    let robot = world
        .entities()
        .into_iter()
        .find(|e| world.kinds().is_a(&e.kind, "robot"))
        .map(|e| e.id.clone());
    let location_ids: Vec<String> = world
        .entities()
        .into_iter()
        .filter(|e| world.kinds().is_a(&e.kind, "location"))
        .map(|e| e.id.clone())
        .collect();
    let mut at: BTreeMap<String, String> = BTreeMap::new();
    for l in &location_ids {
        for e in world.find(&Query::kind("item").at(l)).unwrap_or_default() {
            at.entry(e.id.clone()).or_insert_with(|| l.clone());
        }
    }
    // What is attached to the robot, directly or through its rack.
    let carried = |id: &str| -> bool {
        let mut cur = id.to_string();
        for _ in 0..8 {
            let Some(r) = world
                .relations(Some(ATTACHED), Some(&cur), None)
                .into_iter()
                .next()
            else {
                return false;
            };
            if Some(&r.object) == robot.as_ref() {
                return true;
            }
            cur = r.object;
        }
        false
    };
    let mut out = Vec::new();
    for e in world.entities() {
        if !world.kinds().is_a(&e.kind, "item") {
            continue;
        }
        let located = at.get(&e.id);
        if !everything && !ids.contains(&e.id) {
            continue;
        }
        let held = !world.relations(Some(HOLDING), None, Some(&e.id)).is_empty();
        let w = if held {
            Whereabouts::Held
        } else if carried(&e.id) {
            Whereabouts::Carried
        } else if let Some(l) = located {
            if location_ids.contains(l) && carried(l) {
                Whereabouts::Carried
            } else {
                Whereabouts::At(l.clone())
            }
        } else {
            Whereabouts::Nowhere
        };
        out.push((e.id.clone(), w));
    }
    out
}

fn number(v: Option<&Value>) -> Option<f64> {
    match v {
        Some(Value::Number(n)) => Some(*n),
        _ => None,
    }
}

/// Base poses around a location's approach pose to look from, facing the location.
fn viewpoints(place: &Entity) -> Vec<Isometry> {
    let (Some(x), Some(y), Some(yaw)) = (
        number(place.attribute(contract::APPROACH_X)),
        number(place.attribute(contract::APPROACH_Y)),
        number(place.attribute(contract::APPROACH_YAW)),
    ) else {
        return Vec::new();
    };
    let approach = Isometry::new(Vector::new(x, y, 0.0), Vector::z() * yaw);
    let c = place.pose.translation.vector;
    VIEWPOINTS
        .iter()
        .map(|&(dx, dy)| {
            let p = approach * Point::new(dx, dy, 0.0);
            let face = (c.y - p.y).atan2(c.x - p.x);
            Isometry::new(Vector::new(p.x, p.y, 0.0), Vector::z() * face)
        })
        .collect()
}

impl Monitor<'_> {
    /// Checks the goal against what the robot senses: visits the location of every
    /// item the goal depends on (nearest first; more viewpoints where a look did not
    /// cover an item), confirms held and carried items by the robot's own state, and
    /// searches for items the goal depends on that the model lost (`lost`). Returns the
    /// corrections made and the facts no observation confirmed.
    pub(super) fn check_goal(&mut self, lost: &mut BTreeMap<String, Entity>) -> GoalCheck {
        let goal = self.syntax.clone();
        let mut out = GoalCheck::default();
        let items = relevant_items(self.ctx, &goal);
        let gripping = {
            let robot = self.ctx.robot.lock();
            robot.gripper_status().state == GripState::Holding
        };
        let mut wanted: Vec<String> = Vec::new();
        goal_locations(&goal, &mut wanted);
        for (id, w) in &items {
            match w {
                Whereabouts::Held if !gripping => out.unconfirmed.push(format!(
                    "`{id}` held: the model says so, the gripper holds nothing"
                )),
                Whereabouts::Held | Whereabouts::Carried => {}
                Whereabouts::At(l) => {
                    if !wanted.contains(l) {
                        wanted.push(l.clone());
                    }
                }
                Whereabouts::Nowhere => out
                    .unconfirmed
                    .push(format!("`{id}`: at no location the robot can look at")),
            }
        }
        let expected_at = |l: &str| -> Vec<String> {
            items
                .iter()
                .filter(|(_, w)| matches!(w, Whereabouts::At(x) if x == l))
                .map(|(id, _)| id.clone())
                .collect()
        };
        loop {
            // Nearest first, from wherever the last visit left the robot.
            let next = reachable_locations(self.ctx)
                .into_iter()
                .find(|(id, ..)| wanted.contains(id));
            let Some((location, _, here)) = next else {
                break;
            };
            wanted.retain(|w| *w != location);
            let Some(look) = self.visit(&location, here, lost) else {
                for id in expected_at(&location) {
                    out.unconfirmed.push(format!(
                        "`{id}` on {location}: the robot could not look there"
                    ));
                }
                continue;
            };
            out.corrections.extend(look.corrections);
            out.unconfirmed.extend(look.refused);
            let relevant = expected_at(&location);
            let unseen: Vec<(String, String)> = look
                .unseen
                .into_iter()
                .filter(|(id, _)| relevant.contains(id))
                .collect();
            let again = self.look_around(&location, unseen, lost);
            out.corrections.extend(again.corrections);
            out.unconfirmed.extend(again.unconfirmed);
        }
        // Items the goal depends on that the model lost (taken, or not where it had
        // them) are searched for, not assumed gone: a `forall` must not hold because its
        // items vanished from the model.
        let everything = quantified(&goal);
        let mut named = Vec::new();
        goal_ids(&goal, &mut named);
        let missing: Vec<String> = lost
            .keys()
            .filter(|id| everything || named.contains(id))
            .cloned()
            .collect();
        if !missing.is_empty() {
            let still = self.search(&missing, lost);
            let found: Vec<String> = missing
                .iter()
                .filter(|id| !still.contains(id))
                .map(|id| format!("`{id}`"))
                .collect();
            if !found.is_empty() {
                out.corrections
                    .push(format!("found {} again", found.join(", ")));
            }
            for id in still {
                out.unconfirmed.push(format!(
                    "`{id}`: lost from the world model and not found at any location"
                ));
            }
        }
        out
    }

    /// Looks at `location` again from the viewpoints around it until the items of
    /// `unseen` (id, what the looks reported) are in view; what those looks corrected,
    /// and the items still not in view.
    fn look_around(
        &mut self,
        location: &str,
        mut unseen: Vec<(String, String)>,
        lost: &mut BTreeMap<String, Entity>,
    ) -> GoalCheck {
        let mut out = GoalCheck::default();
        if !unseen.is_empty() {
            let place = self.ctx.world.read().get(location).cloned();
            for pose in place.as_ref().map(viewpoints).unwrap_or_default() {
                if unseen.is_empty() {
                    break;
                }
                if let Err(why) = self.move_base(&pose) {
                    for (_, w) in unseen.iter_mut() {
                        w.push_str(&format!("; a viewpoint failed: {why}"));
                    }
                    continue;
                }
                let t = pose.translation.vector;
                self.decide(Decision::LookAgain {
                    location: location.to_string(),
                    from: [t.x, t.y],
                    unseen: unseen.iter().map(|(id, _)| id.clone()).collect(),
                });
                let Ok(again) = look_at(self.ctx, location, lost) else {
                    continue;
                };
                self.report.sim_time += again.sim_time;
                for what in &again.corrections {
                    self.decide(Decision::Corrected { what: what.clone() });
                }
                out.corrections.extend(again.corrections);
                out.unconfirmed.extend(again.refused);
                unseen.retain(|(id, _)| {
                    !again.confirmed.contains(id) && again.unseen.iter().any(|(u, _)| u == id)
                });
            }
        }
        for (id, why) in unseen {
            out.unconfirmed.push(format!(
                "`{id}` on {location}: not in view from any pose tried ({why})"
            ));
        }
        out
    }

    /// Searches the locations (nearest first) until every one of `missing` is seen
    /// again (found items leave `lost`); those still missing.
    pub(super) fn search(
        &mut self,
        missing: &[String],
        lost: &mut BTreeMap<String, Entity>,
    ) -> Vec<String> {
        let mut unvisited: Vec<String> = reachable_locations(self.ctx)
            .into_iter()
            .map(|l| l.0)
            .collect();
        let still = |lost: &BTreeMap<String, Entity>| -> Vec<String> {
            missing
                .iter()
                .filter(|m| lost.contains_key(*m))
                .cloned()
                .collect()
        };
        while !still(lost).is_empty() {
            let next = reachable_locations(self.ctx)
                .into_iter()
                .find(|(id, ..)| unvisited.contains(id));
            let Some((id, _, here)) = next else { break };
            unvisited.retain(|u| *u != id);
            self.visit(&id, here, lost);
        }
        still(lost)
    }

    /// Drives to `location` with the `drive-to` skill unless the robot is there
    /// (`here`), then looks; what the look found. `None` when the robot could not get
    /// there or look.
    fn visit(
        &mut self,
        location: &str,
        here: bool,
        lost: &mut BTreeMap<String, Entity>,
    ) -> Option<Look> {
        if !here {
            let n = self.report.skills_executed + 1;
            let r = execute_step(
                self.rt,
                &self.library,
                self.ctx,
                n,
                "drive-to",
                vec![Argument::entity("to", location)],
                Vec::new(),
            );
            self.report.skills_executed += 1;
            self.report.sim_time += r.sim_time;
            let ok = r.succeeded();
            self.decide(Decision::Step(Box::new(r)));
            if !ok {
                return None;
            }
        }
        match look_at(self.ctx, location, lost) {
            Ok(look) => {
                self.report.sim_time += look.sim_time;
                for what in &look.corrections {
                    self.decide(Decision::Corrected { what: what.clone() });
                }
                Some(look)
            }
            Err(why) => {
                self.decide(Decision::Corrected {
                    what: format!("could not look at {location}: {why}"),
                });
                None
            }
        }
    }

    /// Drives the base to `pose` (the monitor's own move, not a skill) and records
    /// where it arrived; why not, if it did not (it could not drive there, or the model
    /// could not store the arrival).
    fn move_base(&mut self, pose: &Isometry) -> Result<(), String> {
        let (id, arrived) = {
            let mut robot = self.ctx.robot.lock();
            let before = robot.clock();
            let arrived = robot.navigate_to(pose);
            self.report.sim_time += robot.clock() - before;
            (robot.info().id, arrived)
        };
        let arrived = arrived.map_err(|e| format!("the base did not get there: {e}"))?;
        self.ctx
            .correct(Change::SetPose {
                id,
                pose: arrived.pose,
            })
            .map(|_| ())
            .map_err(|e| format!("the model could not store where the base arrived: {e}"))
    }
}
