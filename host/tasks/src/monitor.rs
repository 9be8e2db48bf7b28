//! Goal-driven execution: plan from the current world model, run the plan skill by skill,
//! and replan when the world disagrees — a step fails, the goal does not hold after the
//! last one, or looking at the goal's locations shows the model was wrong (see
//! `goal_check`). Every decision is reported, in order, and written to the robot's
//! event log.

use crate::goal_check::{check_goal, goal_ids, search};
use crate::library::{Library, SkillSource};
use crate::run::{StepReport, StepResult, execute_step};
use serde::Serialize;
use skillhost_domain::parse_condition;
use skillhost_planning::{
    Domain, Goal, Options, Plan, PlanError, PlanStep, Problem, effects_missing, plan, validate,
    with_costs,
};
use skillhost_robot::GripState;
use skillhost_runtime::{Argument, Context, Outcome, Runtime};
use skillhost_world::{Change, Entity, HOLDING, Relation, View};
use std::collections::BTreeMap;
use std::time::Instant;

/// Limits of the monitor.
#[derive(Debug, Clone)]
pub struct MonitorOptions {
    /// Plans made at most (the first one included).
    pub max_plans: usize,
    /// A skill whose postconditions fail this many times is left out of later plans.
    pub exclude_after: usize,
    /// The planner's limits, per plan.
    pub planner: Options,
    /// A plan to start with instead of planning (e.g. an external planner's, see
    /// `skillhost_planning::read_plan`); checked against the world model first, and
    /// replaced by a plan of our own if it does not apply or does not reach the goal.
    pub initial_plan: Option<Vec<PlanStep>>,
}

impl Default for MonitorOptions {
    fn default() -> Self {
        MonitorOptions {
            max_plans: 6,
            exclude_after: 2,
            planner: Options::default(),
            initial_plan: None,
        }
    }
}

/// One decision of the monitor.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "decision", rename_all = "kebab-case")]
pub enum Decision {
    /// A plan was made.
    Planned {
        /// Why: "start", or what went wrong.
        cause: String,
        /// The skill calls, as `(skill arg ...)`.
        steps: Vec<String>,
        /// Its cost.
        cost: f64,
        /// Whether the planner proved it optimal.
        optimal: bool,
        /// Planning time [ms].
        planning_ms: f64,
    },
    /// A step ran (or did not start).
    Step(Box<StepReport>),
    /// The world model was corrected from what the robot senses.
    Corrected {
        /// What changed and why.
        what: String,
    },
    /// The goal check moved the robot to look at a location again, because items the
    /// goal depends on were not in view from where it looked.
    LookAgain {
        /// The location.
        location: String,
        /// The base position it looks from now (x, y) [m].
        from: [f64; 2],
        /// The items not yet in view.
        unseen: Vec<String>,
    },
    /// A step succeeded, but effects its descriptor declares do not show in the world
    /// model (by the derivation rules): counted like failed postconditions.
    EffectsMissing {
        /// The step.
        step: String,
        /// The declared facts that do not hold, in PDDL syntax.
        missing: Vec<String>,
    },
    /// A skill call is left out of the next plans: it failed with the state of its
    /// arguments as it is now, or twice in any (the monitor does not retry a failure
    /// blindly).
    Avoided {
        /// The call, as `(skill arg ...)`.
        call: String,
        /// Why it failed, each time.
        causes: Vec<String>,
    },
    /// A skill is left out of later plans.
    Excluded {
        /// The skill.
        skill: String,
        /// Why.
        reason: String,
    },
    /// The active skills changed during the run (a hot swap): what changed for
    /// planning, and whether the monitor replans because of it.
    SkillsChanged {
        /// One line per skill whose planning-relevant parts changed.
        changes: Vec<String>,
        /// Whether the rest of the plan is planned again.
        replan: bool,
    },
    /// The goal holds in the world model and every fact it depends on was confirmed by
    /// an observation that covered it or by the robot's own state.
    GoalReached,
    /// The goal holds in the world model, but facts it depends on could not be
    /// confirmed: the run ends without claiming the goal.
    Unverified {
        /// The facts no observation confirmed, with why.
        unconfirmed: Vec<String>,
    },
    /// The monitor stopped without reaching the goal.
    GaveUp {
        /// Why.
        reason: String,
    },
}

impl Decision {
    /// One line for logs, e.g. "plan (start): 5 skills, cost 26: (drive-to SHELF-1) ...".
    pub fn summary(&self) -> String {
        match self {
            Decision::Planned {
                cause,
                steps,
                cost,
                optimal,
                ..
            } => format!(
                "plan ({cause}): {} skills, cost {cost}{}: {}",
                steps.len(),
                if *optimal { " (optimal)" } else { "" },
                steps.join(" ")
            ),
            Decision::Step(r) if r.succeeded() => {
                format!(
                    "step {} ({} {}) succeeded",
                    r.step,
                    r.skill,
                    r.arguments_text()
                )
            }
            Decision::Step(r) => failure_text(r),
            Decision::Corrected { what } => format!("world model corrected: {what}"),
            Decision::LookAgain {
                location,
                from,
                unseen,
            } => format!(
                "looking at {location} again from ({:.2}, {:.2}): {} not in view yet",
                from[0],
                from[1],
                unseen
                    .iter()
                    .map(|id| format!("`{id}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Decision::EffectsMissing { step, missing } => format!(
                "{step} succeeded, but its declared effects do not show: {}",
                missing.join(" ")
            ),
            Decision::Excluded { skill, reason } => {
                format!("{skill} left out of later plans: {reason}")
            }
            Decision::Avoided { call, causes } => format!(
                "{call} left out of the next plans: it failed {} ({})",
                match causes.len() {
                    1 => "with its arguments as they are now".to_string(),
                    n => format!("{n} times"),
                },
                causes.join("; ")
            ),
            Decision::SkillsChanged { changes, replan } => match (changes.is_empty(), replan) {
                (true, _) => "the skills changed; nothing the planner uses did".into(),
                (false, true) => format!("the skills changed ({}): replanning", changes.join("; ")),
                (false, false) => format!("the skills changed ({})", changes.join("; ")),
            },
            Decision::GoalReached => "goal reached".into(),
            Decision::Unverified { unconfirmed } => format!(
                "goal unverified: the model says it holds, but {} could not be confirmed: {}",
                if unconfirmed.len() == 1 {
                    "one fact".to_string()
                } else {
                    format!("{} facts", unconfirmed.len())
                },
                unconfirmed.join("; ")
            ),
            Decision::GaveUp { reason } => format!("gave up: {reason}"),
        }
    }
}

/// The record of a goal run.
#[derive(Debug, Clone, Serialize)]
pub struct GoalReport {
    /// The goal.
    pub goal: String,
    /// Whether it was reached and verified: it holds in the model and every fact it
    /// depends on was confirmed by observation or by the robot's own state.
    pub succeeded: bool,
    /// When the run ended unverified: the facts that could not be confirmed.
    pub unconfirmed: Vec<String>,
    /// Every decision, in order.
    pub decisions: Vec<Decision>,
    /// Skill executions started.
    pub skills_executed: usize,
    /// Plans made after the first.
    pub replans: usize,
    /// Simulated time of all steps [s].
    pub sim_time: f64,
    /// Cost of the steps that succeeded.
    pub cost: f64,
}

/// Tries of one skill call that failed: the planning state before each try, and why.
#[derive(Debug, Default)]
struct Failures {
    states: Vec<u64>,
    causes: Vec<String>,
}

/// Tries of a failed call after which it is left out for the rest of the run.
pub const MAX_TRIES: usize = 2;

/// A plan around a call that failed once is taken unless it costs more than this times
/// a plan that tries the call again.
pub const ALTERNATIVE_COST_FACTOR: f64 = 1.25;

/// The part of the planning state that concerns a call: the facts and fluents that
/// name one of its arguments, hashed. Driving elsewhere and back does not change it; a
/// box put beside the place, a load raised, a slot filled do.
fn state_key(p: &Problem, step: &PlanStep) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for fact in p.describe(&p.init) {
        let names = step
            .args
            .iter()
            .any(|(_, id)| fact.split([' ', '(', ')']).any(|w| w == id));
        if names {
            fact.hash(&mut h);
        }
    }
    h.finish()
}

/// The calls to leave out of the next plan: those tried [`MAX_TRIES`] times, and
/// unless `last_tries`, also those that failed with the state of their arguments as it
/// is now.
fn avoided<'f>(
    failed: &'f BTreeMap<String, (PlanStep, Failures)>,
    now: &Problem,
    last_tries: bool,
) -> Vec<&'f str> {
    failed
        .iter()
        .filter(|(_, (step, f))| {
            f.causes.len() >= MAX_TRIES || (!last_tries && f.states.contains(&state_key(now, step)))
        })
        .map(|(call, _)| call.as_str())
        .collect()
}

/// "(pick-up BOX-2) failed: …; (pick-up BOX-3) failed: …" for the calls in `only`
/// (every failed call when `None`).
fn failures_text(failed: &BTreeMap<String, (PlanStep, Failures)>, only: Option<&[&str]>) -> String {
    failed
        .iter()
        .filter(|(c, _)| only.is_none_or(|o| o.contains(&c.as_str())))
        .map(|(c, (_, f))| format!("{c} failed: {}", f.causes.join("; ")))
        .collect::<Vec<_>>()
        .join("; ")
}

/// The items of `known` the world model no longer has.
fn lost_items(ctx: &Context, known: &BTreeMap<String, Entity>) -> BTreeMap<String, Entity> {
    let world = ctx.world.read().unwrap_or_else(|p| p.into_inner());
    known
        .iter()
        .filter(|(id, _)| world.get(id).is_none())
        .map(|(id, e)| (id.clone(), e.clone()))
        .collect()
}

/// Corrects the world model where the robot's own state contradicts it: the base is
/// elsewhere than the model has it (a skill stopped after driving, before it recorded
/// the arrival), or the model says the robot holds an item but the gripper holds
/// nothing (it was taken or dropped). The corrections made, as sentences; `Err` when the
/// model refused one.
fn reconcile(ctx: &Context) -> Result<Vec<String>, String> {
    let (gripping, id, base) = {
        let robot = ctx.robot.lock().unwrap_or_else(|p| p.into_inner());
        (
            robot.gripper_status().state == GripState::Holding,
            robot.info().id,
            robot.base_pose(),
        )
    };
    let mut out = Vec::new();
    let modelled = ctx
        .world
        .read()
        .unwrap_or_else(|p| p.into_inner())
        .get(&id)
        .map(|e| e.pose);
    if let Some(modelled) = modelled {
        let off = (modelled.translation.vector - base.translation.vector).norm();
        let turn = (modelled.rotation.inverse() * base.rotation).angle();
        if off > POSE_SLACK.0 || turn > POSE_SLACK.1 {
            ctx.correct(Change::SetPose { id, pose: base })
                .map_err(|e| format!("the model could not store the base's pose: {e}"))?;
            let t = base.translation.vector;
            out.push(format!(
                "the base is at ({:.2}, {:.2}) by its localisation, {off:.2} m from where the model had it: pose updated",
                t.x, t.y
            ));
        }
    }
    if gripping {
        return Ok(out);
    }
    let held: Vec<Relation> = ctx
        .world
        .read()
        .unwrap_or_else(|p| p.into_inner())
        .relations(Some(HOLDING), None, None);
    for r in held {
        // Taken or dropped: where it is now nobody knows, so the model forgets it.
        ctx.correct(Change::RemoveEntity {
            id: r.object.clone(),
        })
        .map_err(|e| {
            format!(
                "the gripper is empty, but the model could not forget `{}`: {e}",
                r.object
            )
        })?;
        out.push(format!(
            "the gripper is empty, so `{}` is not held; where it is now is unknown: removed from the world model",
            r.object
        ));
    }
    Ok(out)
}

/// How far [m] and how much turned [rad] the base may be from its modelled pose before
/// `reconcile` corrects the model (well inside `robot-at`'s tolerance).
const POSE_SLACK: (f64, f64) = (0.02, 0.02);

fn failure_text(r: &StepReport) -> String {
    format!(
        "step {} ({} {}) failed: {}",
        r.step,
        r.skill,
        r.arguments_text(),
        r.summary()
    )
}

/// Reaches `goal` (descriptor-language text) with the skills of `library` on `ctx`:
/// plan, execute, replan on failure or when the goal does not hold after the plan, at
/// most `opts.max_plans` plans. `progress` sees every decision as it is made. Fails
/// before anything runs if the goal does not parse or the world model cannot be read as
/// a planning problem.
pub fn run_goal(
    rt: &Runtime,
    library: &Library,
    ctx: &Context,
    goal: &str,
    opts: &MonitorOptions,
    progress: &mut dyn FnMut(&Decision),
) -> Result<GoalReport, PlanError> {
    run_goal_from(rt, library, ctx, goal, opts, progress)
}

/// [`run_goal`] with skills from `skills`, asked at every step boundary: when the skills
/// changed, the next steps use the new ones, and if the change affects the planning
/// domain (parameters, preconditions, effects, cost; see
/// `skillhost_planning::Domain::changes_from`) the monitor replans, saying why.
pub fn run_goal_from(
    rt: &Runtime,
    skills: &dyn SkillSource,
    ctx: &Context,
    goal: &str,
    opts: &MonitorOptions,
    progress: &mut dyn FnMut(&Decision),
) -> Result<GoalReport, PlanError> {
    let (mut owned, mut generation) = skills.snapshot();
    let mut report = GoalReport {
        goal: goal.trim().to_string(),
        succeeded: false,
        unconfirmed: Vec::new(),
        decisions: Vec::new(),
        skills_executed: 0,
        replans: 0,
        sim_time: 0.0,
        cost: 0.0,
    };
    // Every decision also goes to the robot's event log.
    let mut decide = |report: &mut GoalReport, d: Decision| {
        ctx.robot
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .record("monitor", &d.summary());
        progress(&d);
        report.decisions.push(d);
    };
    let mut imported = opts.initial_plan.clone();
    let mut excluded: Vec<String> = Vec::new();
    let mut post_failures: BTreeMap<String, usize> = BTreeMap::new();
    // Every call that failed: it is not retried blindly (see `avoided`).
    let mut failed: BTreeMap<String, (PlanStep, Failures)> = BTreeMap::new();
    let mut announced: Vec<String> = Vec::new();
    let mut cause = "start".to_string();
    let mut plans = 0;
    // Every item the model has had, to search for one the goal names if it goes
    // missing; and the goal's syntax, to know which ids and locations it names.
    let mut known: BTreeMap<String, Entity> = BTreeMap::new();
    let syntax = parse_condition(goal).map_err(|e| PlanError::Goal(e.to_string()))?;
    let mut searches = 0;
    let mut checks = 0;
    loop {
        let problem = {
            let world = ctx.world.read().unwrap_or_else(|p| p.into_inner());
            for e in world.entities() {
                if world.kinds().is_a(&e.kind, "item") {
                    known.insert(e.id.clone(), e.clone());
                }
            }
            Problem::from_world(&*world)?
        };
        let g = match Goal::parse(goal, &problem) {
            Ok(g) => g,
            Err(e) => {
                let mut ids = Vec::new();
                goal_ids(&syntax, &mut ids);
                let mut lost = lost_items(ctx, &known);
                let missing: Vec<String> =
                    ids.into_iter().filter(|i| lost.contains_key(i)).collect();
                if missing.is_empty() || searches >= opts.max_plans {
                    return Err(e);
                }
                searches += 1;
                let still = search(
                    rt,
                    &owned,
                    ctx,
                    &missing,
                    &mut lost,
                    &mut report,
                    &mut decide,
                );
                if !still.is_empty() {
                    decide(
                        &mut report,
                        Decision::GaveUp {
                            reason: format!(
                                "the goal names {}, which the world model lost and a search of every location did not find",
                                still
                                    .iter()
                                    .map(|i| format!("`{i}`"))
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ),
                        },
                    );
                    return Ok(report);
                }
                cause = format!("found {} again", missing.join(", "));
                continue;
            }
        };
        let library = &owned;
        let domain = Domain::from_skills(
            library
                .iter()
                .filter(|s| !excluded.iter().any(|e| e == s.name()))
                .map(|s| s.descriptor()),
        );
        if plans >= opts.max_plans {
            decide(
                &mut report,
                Decision::GaveUp {
                    reason: format!(
                        "{plans} plans made, the goal still does not hold ({cause}){}",
                        if failed.is_empty() {
                            String::new()
                        } else {
                            format!("; the calls that failed: {}", failures_text(&failed, None))
                        }
                    ),
                },
            );
            return Ok(report);
        }
        let started = Instant::now();
        let given = imported.take().map(|steps| {
            with_costs(&domain, &problem, &steps).and_then(|steps| {
                validate(&domain, &problem, &g, &steps).map(|cost| Plan {
                    steps,
                    cost,
                    optimal: false,
                    improvements: 0,
                    history: Vec::new(),
                    ground_actions: 0,
                    kept_states: (0, 0),
                    expanded: 0,
                    first_ms: 0.0,
                    total_ms: 0.0,
                })
            })
        });
        // Without the calls that failed as things stand (another binding, skill or
        // order); if that leaves no plan, or only a much dearer one, a call that failed
        // once may have one more try (a slip comes and goes), never a third.
        let planner_avoiding = |avoid: &[&str]| Options {
            avoid: avoid
                .iter()
                .map(|c| {
                    let step = &failed[*c].0;
                    (
                        step.skill.clone(),
                        step.args.iter().map(|(_, v)| v.clone()).collect(),
                    )
                })
                .collect(),
            ..opts.planner.clone()
        };
        let mut avoid = avoided(&failed, &problem, false);
        let mut p = match given {
            Some(Ok(p)) => {
                cause = "imported plan".into();
                Ok(p)
            }
            Some(Err(why)) => {
                cause = format!("the imported plan does not apply ({why})");
                plan(&domain, &problem, &g, &planner_avoiding(&avoid))
            }
            None => plan(&domain, &problem, &g, &planner_avoiding(&avoid)),
        };
        let last_tries = avoided(&failed, &problem, true);
        if last_tries.len() < avoid.len() {
            // One more try of a call that failed once, when the way around it is much
            // dearer than trying again (or there is none).
            let again = plan(&domain, &problem, &g, &planner_avoiding(&last_tries));
            let dearer = match (&p, &again) {
                (Ok(around), Ok(again)) => around.cost > again.cost * ALTERNATIVE_COST_FACTOR,
                (Err(_), _) => true,
                (Ok(_), Err(_)) => false,
            };
            if dearer {
                p = again;
                avoid = last_tries;
            }
        }
        for call in &avoid {
            if !announced.iter().any(|a| a == call) {
                announced.push(call.to_string());
                decide(
                    &mut report,
                    Decision::Avoided {
                        call: call.to_string(),
                        causes: failed[*call].1.causes.clone(),
                    },
                );
            }
        }
        let p = match p {
            Ok(p) => p,
            Err(why) => {
                let reason = if avoid.is_empty() {
                    format!("no plan ({cause}): {why}")
                } else {
                    format!(
                        "no alternative to the calls that failed: {} ({why})",
                        failures_text(&failed, Some(&avoid))
                    )
                };
                decide(&mut report, Decision::GaveUp { reason });
                return Ok(report);
            }
        };
        if p.steps.is_empty() {
            // The model says the goal holds: look before believing it.
            if checks >= opts.max_plans {
                decide(
                    &mut report,
                    Decision::GaveUp {
                        reason: format!(
                            "{checks} goal checks each corrected the world model; the goal is not verified"
                        ),
                    },
                );
                return Ok(report);
            }
            checks += 1;
            let mut lost = lost_items(ctx, &known);
            let check = check_goal(
                rt,
                library,
                ctx,
                &syntax,
                &mut lost,
                &mut report,
                &mut decide,
            );
            if !check.corrections.is_empty() {
                cause = format!("the goal check found: {}", check.corrections.join("; "));
                continue;
            }
            if !check.unconfirmed.is_empty() {
                report.unconfirmed = check.unconfirmed.clone();
                decide(
                    &mut report,
                    Decision::Unverified {
                        unconfirmed: check.unconfirmed,
                    },
                );
                return Ok(report);
            }
            report.succeeded = true;
            decide(&mut report, Decision::GoalReached);
            return Ok(report);
        }
        plans += 1;
        if plans > 1 {
            report.replans += 1;
        }
        decide(
            &mut report,
            Decision::Planned {
                cause: cause.clone(),
                steps: p.steps.iter().map(|s| s.to_string()).collect(),
                cost: p.cost,
                optimal: p.optimal,
                planning_ms: started.elapsed().as_secs_f64() * 1e3,
            },
        );
        cause = "the goal does not hold after the plan".into();
        for s in &p.steps {
            // The skills may have changed since the plan was made (a hot swap).
            if skills.generation() != generation {
                let (next, g) = skills.snapshot();
                generation = g;
                let old = domain.clone();
                let new = Domain::from_skills(
                    next.iter()
                        .filter(|s| !excluded.iter().any(|e| e == s.name()))
                        .map(|s| s.descriptor()),
                );
                owned = next;
                let changes = new.changes_from(&old);
                decide(
                    &mut report,
                    Decision::SkillsChanged {
                        changes: changes.clone(),
                        replan: !changes.is_empty(),
                    },
                );
                if !changes.is_empty() {
                    cause = format!("the skills changed: {}", changes.join("; "));
                    break;
                }
            }
            let library = &owned;
            let args: Vec<Argument> = s.args.iter().map(|(n, v)| Argument::entity(n, v)).collect();
            let n = report.skills_executed + 1;
            let before = from_world(ctx);
            let r = execute_step(rt, library, ctx, n, &s.skill, args, Vec::new());
            report.skills_executed += 1;
            report.sim_time += r.sim_time;
            let ok = r.succeeded();
            if ok {
                report.cost += s.cost;
            }
            let post_failed = matches!(
                &r.result,
                StepResult::Ran {
                    outcome: Outcome::PostconditionsFailed { .. }
                }
            );
            let mut text = failure_text(&r);
            decide(&mut report, Decision::Step(Box::new(r)));
            // A skill that says it did something must have done it: check its declared
            // effects against the world model (a lying descriptor shows here).
            let missing = match (ok, &before, from_world(ctx)) {
                (true, Some(before), Some(after)) => effects_missing(&domain, before, s, &after),
                _ => Vec::new(),
            };
            if ok && missing.is_empty() {
                continue;
            }
            if !missing.is_empty() {
                text = format!(
                    "step {n} ({s}) succeeded, but its declared effects do not show: {}",
                    missing.join(" ")
                );
                decide(
                    &mut report,
                    Decision::EffectsMissing {
                        step: format!("step {n} ({s})"),
                        missing,
                    },
                );
            }
            match reconcile(ctx) {
                Ok(corrected) => {
                    for what in corrected {
                        decide(&mut report, Decision::Corrected { what });
                    }
                }
                // Planning on from a model that is known wrong would act on it.
                Err(reason) => {
                    decide(&mut report, Decision::GaveUp { reason });
                    return Ok(report);
                }
            }
            let entry = failed
                .entry(s.to_string())
                .or_insert_with(|| (s.clone(), Failures::default()));
            entry
                .1
                .states
                .extend(before.as_ref().map(|b| state_key(b, s)));
            entry.1.causes.push(text.clone());
            if post_failed || ok {
                let count = post_failures.entry(s.skill.clone()).or_default();
                *count += 1;
                if *count >= opts.exclude_after && !excluded.contains(&s.skill) {
                    excluded.push(s.skill.clone());
                    decide(
                        &mut report,
                        Decision::Excluded {
                            skill: s.skill.clone(),
                            reason: format!(
                                "its postconditions (or declared effects) failed {count} times"
                            ),
                        },
                    );
                }
            }
            cause = text;
            break;
        }
    }
}

/// The planning problem of the world model now, if it derives.
fn from_world(ctx: &Context) -> Option<Problem> {
    let world = ctx.world.read().unwrap_or_else(|p| p.into_inner());
    Problem::from_world(&*world).ok()
}
