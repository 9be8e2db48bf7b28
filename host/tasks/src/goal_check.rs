//! Checking a goal against the world itself, not only the model: before the monitor
//! calls a goal reached it looks at every location the goal's `at` facts name (driving
//! there with the `drive-to` skill), and corrects the model by what it sees; and when
//! the goal names an item the model has lost, it searches the locations for it.

use crate::library::Library;
use crate::look::look_at;
use crate::monitor::{Decision, GoalReport};
use crate::run::execute_step;
use skillhost_domain::{Condition, Term};
use skillhost_planning::{ROBOT_AT_TOLERANCE, approach_offset};
use skillhost_runtime::{Argument, Context, Runtime};
use skillhost_world::{ATTACHED, Entity, View};
use std::collections::BTreeMap;

/// Records a decision in the report (and wherever else the monitor sends them).
pub(crate) type Decide<'a> = dyn FnMut(&mut GoalReport, Decision) + 'a;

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
    let world = ctx.world.read().unwrap_or_else(|p| p.into_inner());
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

/// Drives to `location` unless the robot is there, then looks; the corrections made.
/// `None` when the robot could not get there.
#[allow(
    clippy::too_many_arguments,
    reason = "the monitor's state, spelled out"
)]
fn visit(
    rt: &Runtime,
    library: &Library,
    ctx: &Context,
    location: &str,
    here: bool,
    lost: &mut BTreeMap<String, Entity>,
    report: &mut GoalReport,
    decide: &mut Decide,
) -> Option<Vec<String>> {
    if !here {
        let n = report.skills_executed + 1;
        let r = execute_step(
            rt,
            library,
            ctx,
            n,
            "drive-to",
            vec![Argument::entity("to", location)],
            Vec::new(),
        );
        report.skills_executed += 1;
        report.sim_time += r.sim_time;
        let ok = r.succeeded();
        decide(report, Decision::Step(Box::new(r)));
        if !ok {
            return None;
        }
    }
    match look_at(ctx, location, lost) {
        Ok(look) => {
            report.sim_time += look.sim_time;
            for what in &look.corrections {
                decide(report, Decision::Corrected { what: what.clone() });
            }
            Some(look.corrections)
        }
        Err(why) => {
            decide(
                report,
                Decision::Corrected {
                    what: format!("could not look at {location}: {why}"),
                },
            );
            None
        }
    }
}

/// Looks at every location of the goal's `at` facts (the robot's own first); the
/// corrections made (none: the world agrees with the model there).
pub(crate) fn check_goal(
    rt: &Runtime,
    library: &Library,
    ctx: &Context,
    goal: &Condition,
    lost: &mut BTreeMap<String, Entity>,
    report: &mut GoalReport,
    decide: &mut Decide,
) -> Vec<String> {
    let mut wanted = Vec::new();
    goal_locations(goal, &mut wanted);
    let mut found = Vec::new();
    loop {
        // Nearest first, from wherever the last visit left the robot.
        let next = reachable_locations(ctx)
            .into_iter()
            .find(|(id, ..)| wanted.contains(id));
        let Some((id, _, here)) = next else {
            return found;
        };
        wanted.retain(|w| *w != id);
        found.extend(visit(rt, library, ctx, &id, here, lost, report, decide).unwrap_or_default());
    }
}

/// Searches the locations (nearest first) until every one of `missing` is seen again;
/// those still missing.
pub(crate) fn search(
    rt: &Runtime,
    library: &Library,
    ctx: &Context,
    missing: &[String],
    lost: &mut BTreeMap<String, Entity>,
    report: &mut GoalReport,
    decide: &mut Decide,
) -> Vec<String> {
    let mut unvisited: Vec<String> = reachable_locations(ctx).into_iter().map(|l| l.0).collect();
    let still = |lost: &BTreeMap<String, Entity>| -> Vec<String> {
        missing
            .iter()
            .filter(|m| lost.contains_key(*m))
            .cloned()
            .collect()
    };
    while !still(lost).is_empty() {
        let next = reachable_locations(ctx)
            .into_iter()
            .find(|(id, ..)| unvisited.contains(id));
        let Some((id, _, here)) = next else { break };
        unvisited.retain(|u| *u != id);
        visit(rt, library, ctx, &id, here, lost, report, decide);
    }
    still(lost)
}
