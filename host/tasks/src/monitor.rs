//! Goal-driven execution: plan from the current world model, run the plan skill by skill,
//! and replan when the world disagrees — a step fails, the goal does not hold after the
//! last one, or looking at the goal's locations shows the model was wrong (see
//! `goal_check`). Every decision is reported, in order, and written to the robot's
//! event log.
//!
//! A run is a [`Monitor`]: its state between decisions, and one method per decision —
//! the next problem (searching for lost items the goal names), a plan, a step, what to
//! do after a failure, the goal check. Each returns where it leaves the run ([`Flow`]).

mod decision;
mod goal_check;
mod look;
mod reconcile;
mod retries;

pub use decision::{Decision, GoalReport};
pub use look::LOOK_RADIUS;
pub use retries::{ALTERNATIVE_COST_FACTOR, MAX_TRIES};

use crate::library::{Library, SkillSource};
use crate::run::{StepResult, execute_step};
use decision::failure_text;
use goal_check::goal_ids;
use reconcile::reconcile;
use retries::Failed;
use skillhost_domain::{Condition, parse_condition};
use skillhost_planning::{
    Domain, Goal, Options, Plan, PlanError, PlanStep, Problem, effects_missing, plan, validate,
    with_costs,
};
use skillhost_runtime::{Argument, Context, Outcome, Runtime};
use skillhost_world::{Entity, View};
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
    Monitor::new(rt, skills, ctx, goal, opts, progress)?.run()
}

/// Where a decision leaves the run.
enum Flow {
    /// Plan again, for this reason.
    Replan(String),
    /// The run is over; its last decision is in the report.
    Over,
    /// The run cannot go on: the goal or the world model does not read as a planning
    /// problem (nothing was decided about it).
    Failed(PlanError),
}

/// One goal run: the monitor's state between its decisions.
struct Monitor<'a> {
    rt: &'a Runtime,
    skills: &'a dyn SkillSource,
    ctx: &'a Context,
    opts: &'a MonitorOptions,
    progress: &'a mut dyn FnMut(&Decision),
    /// The goal's text, and its syntax (which ids and locations it names).
    goal: &'a str,
    syntax: Condition,
    /// The skills now, and the generation of `skills` they are.
    library: Library,
    generation: u64,
    report: GoalReport,
    /// The plan to start with, until it is tried.
    imported: Option<Vec<PlanStep>>,
    /// Skills left out of later plans, and how often each one's postconditions failed.
    excluded: Vec<String>,
    post_failures: BTreeMap<String, usize>,
    /// Every call that failed: it is not retried blindly.
    failed: Failed,
    /// The avoided calls already reported.
    announced: Vec<String>,
    /// Why the next plan is made.
    cause: String,
    /// Plans made, searches for lost items, goal checks.
    plans: usize,
    searches: usize,
    checks: usize,
    /// Every item the model has had, to search for one the goal names if it goes
    /// missing.
    known: BTreeMap<String, Entity>,
}

impl<'a> Monitor<'a> {
    fn new(
        rt: &'a Runtime,
        skills: &'a dyn SkillSource,
        ctx: &'a Context,
        goal: &'a str,
        opts: &'a MonitorOptions,
        progress: &'a mut dyn FnMut(&Decision),
    ) -> Result<Self, PlanError> {
        let syntax = parse_condition(goal).map_err(|e| PlanError::Goal(e.to_string()))?;
        let (library, generation) = skills.snapshot();
        Ok(Monitor {
            rt,
            skills,
            ctx,
            opts,
            progress,
            goal,
            syntax,
            library,
            generation,
            report: GoalReport {
                goal: goal.trim().to_string(),
                succeeded: false,
                unconfirmed: Vec::new(),
                decisions: Vec::new(),
                skills_executed: 0,
                replans: 0,
                sim_time: 0.0,
                cost: 0.0,
            },
            imported: opts.initial_plan.clone(),
            excluded: Vec::new(),
            post_failures: BTreeMap::new(),
            failed: Failed::default(),
            announced: Vec::new(),
            cause: "start".to_string(),
            plans: 0,
            searches: 0,
            checks: 0,
            known: BTreeMap::new(),
        })
    }

    /// Plans, runs and checks until the goal is reached or the monitor gives up.
    fn run(mut self) -> Result<GoalReport, PlanError> {
        loop {
            match self.round() {
                Flow::Replan(cause) => self.cause = cause,
                Flow::Over => return Ok(self.report),
                Flow::Failed(e) => return Err(e),
            }
        }
    }

    /// Records a decision: in the report, in the robot's event log, and to `progress`.
    fn decide(&mut self, d: Decision) {
        self.ctx.robot.lock().record("monitor", &d.summary());
        (self.progress)(&d);
        self.report.decisions.push(d);
    }

    /// Gives up, for `reason`.
    fn give_up(&mut self, reason: String) -> Flow {
        self.decide(Decision::GaveUp { reason });
        Flow::Over
    }

    /// One round: the problem as the model has it now, a plan for it and its steps — or,
    /// when the plan is empty because the model says the goal holds, the goal check.
    fn round(&mut self) -> Flow {
        let (problem, goal) = match self.next_problem() {
            Ok(next) => next,
            Err(flow) => return flow,
        };
        let domain = self.domain_of(&self.library);
        if self.plans >= self.opts.max_plans {
            let failed = if self.failed.is_empty() {
                String::new()
            } else {
                format!("; the calls that failed: {}", self.failed.text(None))
            };
            return self.give_up(format!(
                "{} plans made, the goal still does not hold ({}){failed}",
                self.plans, self.cause
            ));
        }
        let started = Instant::now();
        let plan = match self.plan(&domain, &problem, &goal) {
            Ok(plan) => plan,
            Err(flow) => return flow,
        };
        if plan.steps.is_empty() {
            // The model says the goal holds: look before believing it.
            return self.verify_goal();
        }
        self.plans += 1;
        if self.plans > 1 {
            self.report.replans += 1;
        }
        self.decide(Decision::Planned {
            cause: self.cause.clone(),
            steps: plan.steps.iter().map(|s| s.to_string()).collect(),
            cost: plan.cost,
            optimal: plan.optimal,
            planning_ms: started.elapsed().as_secs_f64() * 1e3,
        });
        self.run_plan(&domain, &plan)
    }

    /// The planning problem of the world model now, and the goal in its terms. When the
    /// goal names items the model lost, they are searched for first: `Err` plans again
    /// once they are found, or gives up.
    fn next_problem(&mut self) -> Result<(Problem, Goal), Flow> {
        let problem = {
            let world = self.ctx.world.read();
            for e in world.entities() {
                if world.kinds().is_a(&e.kind, "item") {
                    self.known.insert(e.id.clone(), e.clone());
                }
            }
            Problem::from_world(&*world).map_err(Flow::Failed)?
        };
        let unknown = match Goal::parse(self.goal, &problem) {
            Ok(goal) => return Ok((problem, goal)),
            Err(e) => e,
        };
        let mut ids = Vec::new();
        goal_ids(&self.syntax, &mut ids);
        let mut lost = self.lost_items();
        let missing: Vec<String> = ids.into_iter().filter(|i| lost.contains_key(i)).collect();
        if missing.is_empty() || self.searches >= self.opts.max_plans {
            return Err(Flow::Failed(unknown));
        }
        self.searches += 1;
        let still = self.search(&missing, &mut lost);
        if !still.is_empty() {
            return Err(self.give_up(format!(
                "the goal names {}, which the world model lost and a search of every location did not find",
                still
                    .iter()
                    .map(|i| format!("`{i}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        Err(Flow::Replan(format!("found {} again", missing.join(", "))))
    }

    /// The planning domain of `library` without the excluded skills.
    fn domain_of(&self, library: &Library) -> Domain {
        Domain::from_skills(
            library
                .iter()
                .filter(|s| !self.excluded.iter().any(|e| e == s.name()))
                .map(|s| s.descriptor()),
        )
    }

    /// A plan for `goal` from `problem`: the imported one if it applies, else the
    /// planner's, around the calls that failed as things stand (another binding, skill
    /// or order). If that leaves no plan, or only a much dearer one, a call that failed
    /// once may have one more try (a slip comes and goes), never a third. `Err` gives
    /// up: there is no plan.
    fn plan(&mut self, domain: &Domain, problem: &Problem, goal: &Goal) -> Result<Plan, Flow> {
        let given = self.imported.take().map(|steps| {
            with_costs(domain, problem, &steps).and_then(|steps| {
                validate(domain, problem, goal, &steps).map(|cost| Plan {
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
        let mut avoid = self.failed.avoided(problem, false);
        let mut found = match given {
            Some(Ok(p)) => {
                self.cause = "imported plan".into();
                Ok(p)
            }
            Some(Err(why)) => {
                self.cause = format!("the imported plan does not apply ({why})");
                plan(domain, problem, goal, &self.avoiding(&avoid))
            }
            None => plan(domain, problem, goal, &self.avoiding(&avoid)),
        };
        let last_tries = self.failed.avoided(problem, true);
        if last_tries.len() < avoid.len() {
            // One more try of a call that failed once, when the way around it is much
            // dearer than trying again (or there is none).
            let again = plan(domain, problem, goal, &self.avoiding(&last_tries));
            let dearer = match (&found, &again) {
                (Ok(around), Ok(again)) => around.cost > again.cost * ALTERNATIVE_COST_FACTOR,
                (Err(_), _) => true,
                (Ok(_), Err(_)) => false,
            };
            if dearer {
                found = again;
                avoid = last_tries;
            }
        }
        for call in &avoid {
            if !self.announced.contains(call) {
                self.announced.push(call.clone());
                let causes = self.failed.causes(call);
                self.decide(Decision::Avoided {
                    call: call.clone(),
                    causes,
                });
            }
        }
        found.map_err(|why| {
            let reason = if avoid.is_empty() {
                format!("no plan ({}): {why}", self.cause)
            } else {
                format!(
                    "no alternative to the calls that failed: {} ({why})",
                    self.failed.text(Some(&avoid))
                )
            };
            self.give_up(reason)
        })
    }

    /// The planner's options, leaving out the calls `avoid`.
    fn avoiding(&self, avoid: &[String]) -> Options {
        Options {
            avoid: avoid
                .iter()
                .filter_map(|c| self.failed.avoid_entry(c))
                .collect(),
            ..self.opts.planner.clone()
        }
    }

    /// Runs the plan's steps in order. Where one fails, or the skills changed in a way
    /// that matters for planning, the rest is planned again; after the last step the
    /// goal is planned for again (an empty plan then leads to the goal check).
    fn run_plan(&mut self, domain: &Domain, plan: &Plan) -> Flow {
        for step in &plan.steps {
            if let Some(flow) = self.skills_changed(domain) {
                return flow;
            }
            if let Some(flow) = self.run_step(domain, step) {
                return flow;
            }
        }
        Flow::Replan("the goal does not hold after the plan".into())
    }

    /// Takes the skills as they are now if they changed since the last look (a hot
    /// swap) and says what changed for planning; plans again if anything did.
    fn skills_changed(&mut self, planned_with: &Domain) -> Option<Flow> {
        if self.skills.generation() == self.generation {
            return None;
        }
        let (next, generation) = self.skills.snapshot();
        self.generation = generation;
        let new = self.domain_of(&next);
        self.library = next;
        let changes = new.changes_from(planned_with);
        let replan = !changes.is_empty();
        let cause = format!("the skills changed: {}", changes.join("; "));
        self.decide(Decision::SkillsChanged { changes, replan });
        replan.then_some(Flow::Replan(cause))
    }

    /// Runs one step of the plan and checks that its declared effects show in the
    /// world model; `None` when it did and the plan goes on.
    fn run_step(&mut self, domain: &Domain, s: &PlanStep) -> Option<Flow> {
        let args: Vec<Argument> = s.args.iter().map(|(n, v)| Argument::entity(n, v)).collect();
        let n = self.report.skills_executed + 1;
        let before = from_world(self.ctx);
        let r = execute_step(
            self.rt,
            &self.library,
            self.ctx,
            n,
            &s.skill,
            args,
            Vec::new(),
        );
        self.report.skills_executed += 1;
        self.report.sim_time += r.sim_time;
        let ok = r.succeeded();
        if ok {
            self.report.cost += s.cost;
        }
        let post_failed = matches!(
            &r.result,
            StepResult::Ran {
                outcome: Outcome::PostconditionsFailed { .. }
            }
        );
        let mut cause = failure_text(&r);
        self.decide(Decision::Step(Box::new(r)));
        // A skill that says it did something must have done it: check its declared
        // effects against the world model (a lying descriptor shows here).
        let missing = match (ok, &before, from_world(self.ctx)) {
            (true, Some(before), Some(after)) => effects_missing(domain, before, s, &after),
            _ => Vec::new(),
        };
        if ok && missing.is_empty() {
            return None;
        }
        if !missing.is_empty() {
            cause = format!(
                "step {n} ({s}) succeeded, but its declared effects do not show: {}",
                missing.join(" ")
            );
            self.decide(Decision::EffectsMissing {
                step: format!("step {n} ({s})"),
                missing,
            });
        }
        // A succeeding step whose effects do not show counts like failed postconditions.
        Some(self.after_failure(s, before.as_ref(), cause, post_failed || ok))
    }

    /// After a step failed for `cause`: the model is reconciled with the robot's own
    /// state, the failure remembered, and a skill whose postconditions (`post_failed`)
    /// failed too often left out; then the rest is planned again.
    fn after_failure(
        &mut self,
        s: &PlanStep,
        before: Option<&Problem>,
        cause: String,
        post_failed: bool,
    ) -> Flow {
        match reconcile(self.ctx) {
            Ok(corrected) => {
                for what in corrected {
                    self.decide(Decision::Corrected { what });
                }
            }
            // Planning on from a model that is known wrong would act on it.
            Err(reason) => return self.give_up(reason),
        }
        self.failed.record(s, before, cause.clone());
        if post_failed {
            let count = self.post_failures.entry(s.skill.clone()).or_default();
            *count += 1;
            let count = *count;
            if count >= self.opts.exclude_after && !self.excluded.contains(&s.skill) {
                self.excluded.push(s.skill.clone());
                self.decide(Decision::Excluded {
                    skill: s.skill.clone(),
                    reason: format!(
                        "its postconditions (or declared effects) failed {count} times"
                    ),
                });
            }
        }
        Flow::Replan(cause)
    }

    /// The model says the goal holds: the check against what the robot senses decides
    /// between reached, unverified, and planning again after corrections.
    fn verify_goal(&mut self) -> Flow {
        if self.checks >= self.opts.max_plans {
            return self.give_up(format!(
                "{} goal checks each corrected the world model; the goal is not verified",
                self.checks
            ));
        }
        self.checks += 1;
        let mut lost = self.lost_items();
        let check = self.check_goal(&mut lost);
        if !check.corrections.is_empty() {
            return Flow::Replan(format!(
                "the goal check found: {}",
                check.corrections.join("; ")
            ));
        }
        if !check.unconfirmed.is_empty() {
            self.report.unconfirmed = check.unconfirmed.clone();
            self.decide(Decision::Unverified {
                unconfirmed: check.unconfirmed,
            });
            return Flow::Over;
        }
        self.report.succeeded = true;
        self.decide(Decision::GoalReached);
        Flow::Over
    }

    /// The items the model has had that it no longer has.
    fn lost_items(&self) -> BTreeMap<String, Entity> {
        let world = self.ctx.world.read();
        self.known
            .iter()
            .filter(|(id, _)| world.get(id).is_none())
            .map(|(id, e)| (id.clone(), e.clone()))
            .collect()
    }
}

/// The planning problem of the world model now, if it derives.
fn from_world(ctx: &Context) -> Option<Problem> {
    let world = ctx.world.read();
    Problem::from_world(&*world).ok()
}
