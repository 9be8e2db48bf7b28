//! Goal-driven tasks, first part: the domain from the loaded skills, the problem from
//! the world model, plans for the reference goals — executed by the real
//! skills on the simulated robots, the goal checked afterwards.

use skillhost_planning::{Domain, Goal, Options, Plan, PlanError, Problem, Unsolvable, plan};
use skillhost_runtime::{Argument, Context};
use skillhost_tasks::{Decision, GoalReport, MonitorOptions, run_goal};
use skillhost_tests::{library, reach, runtime, sim_cell};
use skillhost_world::View;

const FEEDER: &str = "(and (not (empty FEEDER)) (hand-empty))";
const SORTED: &str = "(and (hand-empty)
    (forall (?b - box) (and (imply (empty ?b) (at ?b SHELF-1))
                            (imply (not (empty ?b)) (at ?b SHELF-2)))))";

fn domain() -> Domain {
    Domain::from_skills(library().iter().map(|s| s.descriptor()))
}

fn problem(ctx: &Context) -> Problem {
    Problem::from_world(&*ctx.world.read()).unwrap()
}

fn solve(ctx: &Context, goal: &str) -> Plan {
    let p = problem(ctx);
    let g = Goal::parse(goal, &p).unwrap();
    plan(&domain(), &p, &g, &Options::default()).unwrap_or_else(|e| panic!("{goal}: {e}"))
}

/// Executes every step with the real skills; the simulated time.
fn execute(ctx: &Context, plan: &Plan) -> f64 {
    let mut t = 0.0;
    for (i, s) in plan.steps.iter().enumerate() {
        let args: Vec<Argument> = s.args.iter().map(|(n, v)| Argument::entity(n, v)).collect();
        let skill = library().get(&s.skill).unwrap();
        let run = runtime().execute(skill, ctx, &args).unwrap();
        assert!(
            run.outcome.succeeded(),
            "step {} {s}: {}\nplan: {}",
            i + 1,
            run.outcome,
            plan.steps
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        );
        t += run.sim_time;
    }
    t
}

fn goal_holds(ctx: &Context, goal: &str) -> bool {
    let p = problem(ctx);
    let g = Goal::parse(goal, &p).unwrap();
    matches!(plan(&domain(), &p, &g, &Options::default()), Ok(p) if p.steps.is_empty())
}

#[test]
fn the_domain_has_one_action_per_plannable_skill() {
    let d = domain();
    let names: Vec<&str> = d.actions.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "calibrate-at",
            "drive-to",
            "pick-from",
            "pick-up",
            "place-at",
            "press-button",
            "unload-in"
        ]
    );
    assert_eq!(d.excluded.len(), 1);
    assert_eq!(d.excluded[0].skill, "place-on");
    assert!(d.excluded[0].reason.contains("`x` is a number"));
}

#[test]
fn the_problem_follows_the_world_model() {
    let (ctx, _) = sim_cell("logistics", "little-helper", 1);
    let p = problem(&ctx);
    let facts = p.describe(&p.init);
    for f in [
        "(at BOX-1 SHELF-2)",
        "(at BOX-2 WORKSTATION)",
        "(at BOX-4 SHELF-1)",
        "(robot-at WORKSTATION)",
        "(robot-at RACK)",
        "(on-robot RACK)",
        "(hand-empty)",
        "(empty BOX-1)",
        "(empty FEEDER)",
        "(accepts-empty SHELF-1)",
        "(accepts-full SHELF-2)",
        "(= (load WORKSTATION) 2)",
        "(= (load-limit RACK) 2)",
        "(= (load-limit SHELF-2) 3)",
    ] {
        assert!(facts.iter().any(|x| x == f), "{f} missing from {facts:#?}");
    }
    assert!(!facts.iter().any(|x| x == "(robot-at SHELF-1)"));
    assert!(!facts.iter().any(|x| x == "(empty BOX-2)"));
}

#[test]
fn the_feeder_goal_is_planned_executed_and_holds_on_both_robots() {
    // The Little-Helper-like robot puts the emptied box in its rack (cost 1); the PR2-like
    // robot has no rack and takes it to the shelf for empty boxes.
    for (profile, skills, cost) in [
        (
            "little-helper",
            &["pick-up", "drive-to", "unload-in", "place-at"][..],
            15.0,
        ),
        (
            "pr2",
            &["pick-up", "drive-to", "unload-in", "drive-to", "place-at"][..],
            26.0,
        ),
    ] {
        let (ctx, robot) = sim_cell("logistics", profile, 1);
        let plan = solve(&ctx, FEEDER);
        assert!(plan.optimal, "{profile}: {plan:?}");
        assert_eq!(
            plan.steps
                .iter()
                .map(|s| s.skill.as_str())
                .collect::<Vec<_>>(),
            skills,
            "{profile}: {plan:?}"
        );
        assert_eq!(plan.cost, cost, "{profile}");
        let t = execute(&ctx, &plan);
        assert!(t > 10.0, "{t}");
        assert!(
            goal_holds(&ctx, FEEDER),
            "{profile}: the goal holds in the world model"
        );
        assert_eq!(
            robot.lock().fixture_full("FEEDER"),
            Some(true),
            "{profile}: truth"
        );
    }
}

/// Replays `plan` in the planner's own model: every step applicable, the goal true at
/// the end.
fn replays(ctx: &Context, plan: &Plan, goal: &str) -> bool {
    let p = problem(ctx);
    let g = Goal::parse(goal, &p).unwrap();
    skillhost_planning::validate(&domain(), &p, &g, &plan.steps).is_ok()
}

#[test]
fn the_sorting_goal_uses_the_rack_where_there_is_one() {
    // The PR2-like robot: planned, executed, the goal holds in the model and the truth.
    let (ctx, robot) = sim_cell("logistics", "pr2", 1);
    let pr2 = solve(&ctx, SORTED);
    assert!(
        !pr2.steps
            .iter()
            .any(|s| s.args.iter().any(|(_, v)| v == "RACK"))
    );
    execute(&ctx, &pr2);
    assert!(goal_holds(&ctx, SORTED));
    let r = robot.lock();
    for (b, shelf) in [
        ("BOX-1", "SHELF-1"),
        ("BOX-2", "SHELF-2"),
        ("BOX-3", "SHELF-2"),
        ("BOX-4", "SHELF-2"),
    ] {
        let on = r
            .world()
            .resting_on(r.world().item_index(b).unwrap())
            .map(|f| f.id.clone());
        assert_eq!(on.as_deref(), Some(shelf), "{b} in truth");
    }
    // The Little-Helper-like robot carries two boxes at once in its rack: a cheaper plan,
    // valid in the planning model. (Executing it needs the execution monitor: the blind
    // arm's swing from the rack to SHELF-2 arcs into the shelf's upper board.)
    let (ctx, _) = sim_cell("logistics", "little-helper", 1);
    let lh = solve(&ctx, SORTED);
    assert!(
        lh.steps
            .iter()
            .any(|s| s.args.iter().any(|(_, v)| v == "RACK")),
        "{lh:?}"
    );
    assert!(replays(&ctx, &lh, SORTED));
    assert!(
        pr2.cost > lh.cost,
        "the rack saves drives: {} vs {}",
        pr2.cost,
        lh.cost
    );
    // A plan that skips a step does not replay.
    let mut broken = lh.clone();
    broken.steps.remove(0);
    assert!(!replays(&ctx, &broken, SORTED));
}

#[test]
fn bad_goals_and_unreachable_goals_say_why() {
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    let p = problem(&ctx);
    let err = |g: &str| Goal::parse(g, &p).unwrap_err();
    assert!(
        matches!(err("(at BOX-9 SHELF-1)"), PlanError::Goal(m) if m.contains("no entity `BOX-9`"))
    );
    assert!(
        matches!(err("(at SHELF-1 BOX-1)"), PlanError::Goal(m) if m.contains("expects a `item`"))
    );
    assert!(matches!(err("(at ?b SHELF-1)"), PlanError::Goal(m) if m.contains("not bound")));
    assert!(
        matches!(err("(floating BOX-1)"), PlanError::Goal(m) if m.contains("unknown predicate"))
    );
    assert!(matches!(err("(and (at BOX-1"), PlanError::Goal(_)));
    // Nothing makes a location calibrated without calibrate-at.
    let without = Domain::from_skills(
        library()
            .iter()
            .filter(|s| s.name() != "calibrate-at")
            .map(|s| s.descriptor()),
    );
    let g = Goal::parse("(calibrated SHELF-1)", &p).unwrap();
    assert_eq!(
        plan(&without, &p, &g, &Options::default()).unwrap_err(),
        Unsolvable::NoSkillAchieves {
            what: "(calibrated SHELF-1)".into()
        }
    );
    // Without a base, BOX-1 on SHELF-2 stays out of reach: the search runs out of states.
    let arm_only = Domain::from_skills(
        library()
            .iter()
            .filter(|s| ["pick-up", "place-at"].contains(&s.name()))
            .map(|s| s.descriptor()),
    );
    let g = Goal::parse("(at BOX-1 WORKSTATION)", &p).unwrap();
    assert!(
        matches!(
            plan(&arm_only, &p, &g, &Options::default()),
            Err(Unsolvable::Exhausted { .. })
        ),
        "{:?}",
        plan(&arm_only, &p, &g, &Options::default())
    );
}

fn disturbed(
    profile: &str,
    disturbances: &str,
) -> (
    Context,
    std::sync::Arc<parking_lot::Mutex<skillhost_sim::SimRobot>>,
) {
    skillhost_tests::disturbed_cell("logistics", profile, disturbances)
}

#[test]
fn the_monitor_replans_when_the_box_is_taken_from_the_gripper_while_driving() {
    for profile in ["pr2", "little-helper"] {
        let (ctx, robot) = disturbed(
            profile,
            "[[disturbance]]\nwhen = { while-driving = 1 }\naction = \"remove-held\"\n",
        );
        let r = reach(&ctx, FEEDER);
        assert!(r.succeeded, "{profile}: {:#?}", r.decisions);
        assert_eq!(r.replans, 1, "{profile}");
        assert!(
            r.decisions
                .iter()
                .any(|d| matches!(d, Decision::Corrected { what } if what.contains("not held"))),
            "{profile}"
        );
        // The drive's hold condition ("what it carries stays in the gripper") catches
        // the loss where it happens, during the drive, not at the feeder afterwards.
        let failed = r.decisions.iter().find_map(|d| match d {
            Decision::Step(s) if !s.succeeded() => Some(s.summary()),
            _ => None,
        });
        let failed = failed.unwrap_or_default();
        assert!(
            failed.contains("hold condition failed")
                && failed.contains("(grasping) is false")
                && failed.contains("after base.navigate-to"),
            "{profile}: {failed}"
        );
        // Published (PR2-like domain): 9 skills, one of them the unload that found the
        // gripper empty; here the drive stops instead and that unload never starts.
        assert_eq!(
            r.skills_executed,
            if profile == "pr2" { 8 } else { 7 },
            "{profile}"
        );
        assert_eq!(
            robot.lock().fixture_full("FEEDER"),
            Some(true),
            "{profile}: truth"
        );
    }
}

#[test]
fn the_monitor_forgets_a_box_that_is_not_really_there_and_takes_another() {
    let (ctx, robot) = disturbed(
        "little-helper",
        "[[disturbance]]\nwhen = { at = 0.0 }\naction = \"remove-item\"\nitem = \"BOX-2\"\n",
    );
    let r = reach(&ctx, FEEDER);
    assert!(r.succeeded, "{:#?}", r.decisions);
    assert!(r.replans >= 1);
    assert!(ctx.world.read().get("BOX-2").is_none(), "forgotten");
    let failed = r.decisions.iter().find_map(|d| match d {
        Decision::Step(s) if !s.succeeded() => Some(s.summary()),
        _ => None,
    });
    assert!(
        failed.unwrap().contains("not seen"),
        "the re-detection failed"
    );
    assert_eq!(robot.lock().fixture_full("FEEDER"), Some(true));
}

#[test]
fn the_monitor_gives_up_with_the_reason_when_no_skill_can_do_it() {
    let (ctx, _) = sim_cell("rotor-caps", "pr2", 1);
    let lib = {
        let mut l = skillhost_tasks::Library::new();
        for s in library().iter().filter(|s| s.name() != "press-button") {
            l.insert(s.clone());
        }
        l
    };
    let r = run_goal(
        runtime(),
        &lib,
        &ctx,
        "(activated PRESS)",
        &MonitorOptions::default(),
        &mut |_| {},
    )
    .unwrap();
    assert!(!r.succeeded);
    assert_eq!(r.skills_executed, 0);
    assert!(
        matches!(r.decisions.last(), Some(Decision::GaveUp { reason }) if reason.contains("no loaded skill can achieve (activated PRESS)")),
        "{:?}",
        r.decisions
    );
    // With press-button, from where the button is in reach (the vocabulary has no
    // "at the machine" predicate yet, so the plan cannot drive there first).
    let go = skillhost_tests::execute(&ctx, "drive_to", &[Argument::entity("to", "PRESS-TABLE")]);
    assert!(go.outcome.succeeded());
    let r = reach(&ctx, "(activated PRESS)");
    assert!(r.succeeded, "{:#?}", r.decisions);
    assert_eq!(r.skills_executed, 1);
}

#[test]
fn a_box_taken_off_the_rack_is_forgotten_and_the_monitor_replans_with_another() {
    // An operator's plan (imported, as from an external planner) carries BOX-2 on the
    // rack to the feeder; someone takes it off the rack after it was put there.
    let (ctx, robot) = disturbed(
        "little-helper",
        "[[disturbance]]\nwhen = { after-skill = 2 }\naction = \"remove-item\"\nitem = \"BOX-2\"\n",
    );
    let text = "(pick-up BOX-2)\n(place-at BOX-2 RACK)\n(drive-to FEEDER)\n(pick-up BOX-2)\n\
                (unload-in BOX-2 FEEDER)\n(place-at BOX-2 RACK)\n";
    let steps = skillhost_planning::read_plan(text, &domain(), &problem(&ctx)).unwrap();
    let opts = MonitorOptions {
        initial_plan: Some(steps),
        ..MonitorOptions::default()
    };
    let r = run_goal(runtime(), library(), &ctx, FEEDER, &opts, &mut |_| {}).unwrap();
    assert!(r.succeeded, "{:#?}", r.decisions);
    assert!(matches!(&r.decisions[0], Decision::Planned { cause, .. } if cause == "imported plan"));
    // Step 4 (the pick from the rack) fails: not seen, forgotten; one replan.
    let failed: Vec<String> = r
        .decisions
        .iter()
        .filter_map(|d| match d {
            Decision::Step(s) if !s.succeeded() => Some(format!("{} {}", s.step, s.summary())),
            _ => None,
        })
        .collect();
    assert_eq!(failed.len(), 1, "{failed:?}");
    assert!(
        failed[0].starts_with("4 ") && failed[0].contains("not seen"),
        "{failed:?}"
    );
    assert_eq!(r.replans, 1);
    assert!(ctx.world.read().get("BOX-2").is_none(), "forgotten");
    // The replan takes another full box (BOX-4 from SHELF-1 is as cheap as BOX-3 from
    // the workstation); the feeder is full in truth.
    let Some(Decision::Planned { steps, .. }) = r
        .decisions
        .iter()
        .filter(|d| matches!(d, Decision::Planned { .. }))
        .nth(1)
    else {
        panic!("a second plan")
    };
    assert!(
        steps
            .iter()
            .any(|s| s == "(pick-up BOX-3)" || s == "(pick-up BOX-4)"),
        "{steps:?}"
    );
    assert_eq!(robot.lock().fixture_full("FEEDER"), Some(true));
}

#[test]
fn a_box_elsewhere_than_the_model_says_is_caught_by_the_goal_check_found_and_moved() {
    // The model has BOX-3 at the workstation, where the goal wants it; someone has
    // moved it to SHELF-2. Nothing in the feeder plan touches it (it uses BOX-2): only
    // looking at the workstation before calling the goal reached shows it is not there;
    // a search finds it on SHELF-2, and the next plan brings it back.
    let goal = "(and (not (empty FEEDER)) (at BOX-3 WORKSTATION) (hand-empty))";
    for profile in ["pr2", "little-helper"] {
        let (ctx, robot) = disturbed(
            profile,
            "[[disturbance]]\nwhen = { at = 0.0 }\naction = \"move-item\"\nitem = \"BOX-3\"\nto = \"SHELF-2\"\nat = [0.2, -0.08]\n",
        );
        let r = reach(&ctx, goal);
        if profile == "little-helper" && !r.succeeded {
            // Known: the Little-Helper-like arm collides with SHELF-2 picking a box 0.2 m
            // off its centre under some localisation errors (open work on the blind
            // arm's motions). What this test is about must still hold: the check saw
            // the box missing and the search found it, and nothing is claimed.
            let log: Vec<String> = r.decisions.iter().map(Decision::summary).collect();
            assert!(
                log.iter()
                    .any(|l| l.contains("`BOX-3` is not on WORKSTATION"))
                    && log.iter().any(|l| l.contains("found `BOX-3` on SHELF-2")),
                "{log:#?}"
            );
            assert!(
                !r.decisions
                    .iter()
                    .any(|d| matches!(d, Decision::GoalReached)),
                "{log:#?}"
            );
            continue;
        }
        assert!(r.succeeded, "{profile}: {:#?}", r.decisions);
        assert!(r.unconfirmed.is_empty(), "{profile}");
        let corrected: Vec<&str> = r
            .decisions
            .iter()
            .filter_map(|d| match d {
                Decision::Corrected { what } => Some(what.as_str()),
                _ => None,
            })
            .collect();
        assert!(
            corrected
                .iter()
                .any(|w| w.starts_with("`BOX-3` is not on WORKSTATION")),
            "{profile}: {corrected:?}"
        );
        assert!(
            corrected.contains(&"found `BOX-3` on SHELF-2"),
            "{profile}: {corrected:?}"
        );
        let causes: Vec<&str> = r
            .decisions
            .iter()
            .filter_map(|d| match d {
                Decision::Planned { cause, .. } => Some(cause.as_str()),
                _ => None,
            })
            .collect();
        // One goal check both sees it missing and finds it: one replan.
        assert_eq!(causes.len(), 2, "{profile}: {causes:?}");
        assert!(
            causes[1].starts_with("the goal check found: `BOX-3` is not on WORKSTATION")
                && causes[1].ends_with("found `BOX-3` again"),
            "{profile}: {causes:?}"
        );
        // In truth: BOX-3 stands on the workstation, the feeder is full.
        let robot = robot.lock();
        let i = robot.world().item_index("BOX-3").unwrap();
        assert_eq!(
            robot.world().resting_on(i).map(|f| f.id.as_str()),
            Some("WORKSTATION"),
            "{profile}"
        );
        assert_eq!(robot.fixture_full("FEEDER"), Some(true), "{profile}");
        // The decisions are in the simulator's event log too.
        let log = skillhost_sim::events::to_json_lines(robot.events());
        assert!(log.contains("found `BOX-3` on SHELF-2"), "{profile}");
    }
}

/// Skills that change after the monitor's second step boundary: `versioned` 1.0.0
/// becomes 2.0.0 (a precondition more), as a hot swap on a running host would.
struct Swapping {
    before: skillhost_tasks::Library,
    after: skillhost_tasks::Library,
    asked: std::sync::atomic::AtomicUsize,
}

impl skillhost_tasks::SkillSource for Swapping {
    fn generation(&self) -> u64 {
        let n = self.asked.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        u64::from(n >= 2)
    }

    fn snapshot(&self) -> (skillhost_tasks::Library, u64) {
        if self.asked.load(std::sync::atomic::Ordering::SeqCst) > 2 {
            (self.after.clone(), 1)
        } else {
            (self.before.clone(), 0)
        }
    }
}

#[test]
fn a_goal_run_replans_when_a_hot_swap_changes_the_planning_domain() {
    let with = |v: &str| {
        let mut lib = library().clone();
        lib.insert(skillhost_tests::skill(v));
        lib
    };
    let source = Swapping {
        before: with("versioned_v1"),
        after: with("versioned_v2"),
        asked: Default::default(),
    };
    let (ctx, robot) = sim_cell("logistics", "pr2", 1);
    let r = skillhost_tasks::run_goal_from(
        runtime(),
        &source,
        &ctx,
        FEEDER,
        &MonitorOptions::default(),
        &mut |_| {},
    )
    .unwrap();
    assert!(r.succeeded, "{:#?}", r.decisions);
    let changed = r.decisions.iter().find_map(|d| match d {
        Decision::SkillsChanged { changes, replan } => Some((changes.clone(), *replan)),
        _ => None,
    });
    assert_eq!(
        changed,
        Some((
            vec!["versioned 1.0.0 → 2.0.0: preconditions".to_string()],
            true
        ))
    );
    let causes: Vec<&str> = r
        .decisions
        .iter()
        .filter_map(|d| match d {
            Decision::Planned { cause, .. } => Some(cause.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(
        causes,
        [
            "start",
            "the skills changed: versioned 1.0.0 → 2.0.0: preconditions"
        ]
    );
    assert_eq!(r.replans, 1);
    assert_eq!(robot.lock().fixture_full("FEEDER"), Some(true));
    // The change is in the robot's event log too.
    let log = skillhost_sim::events::to_json_lines(robot.lock().events());
    assert!(
        log.contains("the skills changed (versioned 1.0.0 → 2.0.0: preconditions): replanning")
    );
}

#[test]
fn a_skill_whose_declared_effects_do_not_show_is_caught_and_not_called_again() {
    // `versioned` 1.0.0 declares (calibrated ?at) but does nothing of the kind.
    let liar: skillhost_tasks::Library = [skillhost_tests::skill("versioned_v1")]
        .into_iter()
        .collect();
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    let r = run_goal(
        runtime(),
        &liar,
        &ctx,
        "(calibrated WORKSTATION)",
        &MonitorOptions::default(),
        &mut |_| {},
    )
    .unwrap();
    assert!(!r.succeeded);
    let missing: Vec<&Vec<String>> = r
        .decisions
        .iter()
        .filter_map(|d| match d {
            Decision::EffectsMissing { missing, .. } => Some(missing),
            _ => None,
        })
        .collect();
    assert!(!missing.is_empty(), "{:?}", r.decisions);
    assert_eq!(missing[0], &vec!["(calibrated WORKSTATION)".to_string()]);
    // Left out: the call is not tried again (the only one there is), so the monitor
    // stops with it named.
    assert!(
        r.decisions.iter().any(|d| matches!(d, Decision::Avoided { call, causes } if call == "(versioned WORKSTATION)" && causes[0].contains("declared effects do not show"))),
        "{:?}",
        r.decisions
            .iter()
            .map(Decision::summary)
            .collect::<Vec<_>>()
    );
    assert!(matches!(r.decisions.last(), Some(Decision::GaveUp { .. })));
}

#[test]
fn a_big_problem_gets_a_valid_first_plan_from_the_goal_agenda() {
    use skillhost_planning::{Logistics, LogisticsGoal, validate};
    use std::time::Duration;
    // 200 boxes: more items than the whole-problem search takes on
    // (skillhost_planning::AGENDA_ITEMS), with both goal kinds.
    for goal in [LogisticsGoal::Targets, LogisticsGoal::Sort] {
        let (world, text) = Logistics::scaled(200, 3, goal).generate();
        let p = Problem::from_world(&world).unwrap();
        let g = Goal::parse(&text, &p).unwrap();
        // The first plan only: the agenda's (the anytime search after it is the
        // bench's business).
        let opts = Options {
            time_budget: Duration::from_secs(60),
            first_only: true,
            ..Options::default()
        };
        let d = domain();
        let plan = plan(&d, &p, &g, &opts).unwrap_or_else(|e| panic!("{goal:?}: {e}"));
        assert!(
            !plan.optimal && plan.steps.len() > 200,
            "{goal:?}: {} steps",
            plan.steps.len()
        );
        // The validator replays the descriptors themselves: every step applies and the
        // goal holds at the end, at the reported cost.
        let cost = validate(&d, &p, &g, &plan.steps).unwrap_or_else(|e| panic!("{goal:?}: {e}"));
        assert!(
            (cost - plan.cost).abs() < 1e-6,
            "{goal:?}: {cost} vs {}",
            plan.cost
        );
    }
}

/// The logistics cell with these items impossible to lift (every grasp slips).
fn unliftable(
    profile: &str,
    items: &[&str],
) -> (
    Context,
    std::sync::Arc<parking_lot::Mutex<skillhost_sim::SimRobot>>,
) {
    let faults = skillhost_sim::Faults {
        unliftable: items.iter().map(|s| s.to_string()).collect(),
        ..skillhost_sim::Faults::none(1)
    };
    skillhost_tests::sim_cell_with("logistics", profile, 1, |r| r.with_faults(faults))
}

/// The skill calls of a report, in order, as `(skill arg ...)`.
fn calls(r: &GoalReport) -> Vec<String> {
    r.decisions
        .iter()
        .filter_map(|d| match d {
            Decision::Step(s) => Some(format!("({} {})", s.skill, s.arguments_text())),
            _ => None,
        })
        .collect()
}

#[test]
fn a_call_that_fails_persistently_is_not_retried_and_another_binding_is_chosen() {
    for profile in ["pr2", "little-helper"] {
        let (ctx, robot) = unliftable(profile, &["BOX-2"]);
        let r = reach(&ctx, FEEDER);
        assert!(r.succeeded, "{profile}: {:#?}", r.decisions);
        let calls = calls(&r);
        let tries = calls
            .iter()
            .filter(|c| c.contains("pick-up") && c.contains("BOX-2"))
            .count();
        assert_eq!(tries, 1, "{profile}: {calls:?}");
        assert!(
            r.decisions.iter().any(|d| matches!(d, Decision::Avoided { call, causes } if call == "(pick-up BOX-2)" && causes[0].contains("closed on nothing"))),
            "{profile}: {:#?}",
            r.decisions
        );
        assert!(
            calls
                .iter()
                .any(|c| c.contains("pick-up") && (c.contains("BOX-3") || c.contains("BOX-4"))),
            "{profile}: {calls:?}"
        );
        assert_eq!(
            robot.lock().fixture_full("FEEDER"),
            Some(true),
            "{profile}: truth"
        );
    }
}

#[test]
fn with_no_alternative_the_monitor_stops_after_at_most_two_tries_of_a_call_and_says_why() {
    let (ctx, robot) = unliftable("little-helper", &["BOX-2", "BOX-3", "BOX-4"]);
    let r = reach(&ctx, FEEDER);
    assert!(!r.succeeded, "{:#?}", r.decisions);
    let calls = calls(&r);
    for c in &calls {
        let n = calls.iter().filter(|d| *d == c).count();
        assert!(
            n <= skillhost_tasks::MAX_TRIES,
            "{c} tried {n} times: {calls:?}"
        );
    }
    let Some(Decision::GaveUp { reason }) = r.decisions.last() else {
        panic!("{:#?}", r.decisions)
    };
    // Either no plan is left without them, or the plans ran out: each failed call is
    // named with why.
    assert!(
        reason.starts_with("no alternative to the calls that failed: ")
            || reason.contains("; the calls that failed: "),
        "{reason}"
    );
    for id in ["BOX-2", "BOX-3", "BOX-4"] {
        assert!(
            reason.contains(&format!("(pick-up {id}) failed")),
            "{reason}"
        );
    }
    assert_eq!(robot.lock().fixture_full("FEEDER"), Some(false), "truth");
}

#[test]
fn the_sorting_goal_under_disturbances_is_reached_or_honestly_unverified() {
    // Both robots, the sorting scenario, seed 1, judged against the simulator's truth:
    // the published disturbances (a) a box in the model is not really there, (b) a box
    // taken out of the rack (the robot with one), (c) a box elsewhere than the model
    // says, and a box taken from the gripper while driving.
    let truth_sorted = |r: &skillhost_sim::SimRobot, boxes: &[&str]| {
        let w = r.world();
        boxes.iter().all(|b| {
            let i = w.item_index(b).unwrap();
            let want = if w.items[i].full {
                "SHELF-2"
            } else {
                "SHELF-1"
            };
            w.items[i].present && w.resting_on(i).map(|f| f.id.as_str()) == Some(want)
        })
    };
    let sorted = "(and (hand-empty)
        (forall (?b - box) (and (imply (empty ?b) (at ?b SHELF-1))
                                (imply (not (empty ?b)) (at ?b SHELF-2)))))";
    let all = ["BOX-1", "BOX-2", "BOX-3", "BOX-4"];
    // A box gone from the cell: never reached; the run ends unverified naming that box
    // alone, and the other three are sorted in the truth.
    let gone = |profile: &str, what: &str, disturbance: &str, check_hold: bool| {
        let (ctx, robot) = disturbed(profile, disturbance);
        let r = reach(&ctx, sorted);
        assert!(
            !r.succeeded,
            "{profile}, {what}: never reached with a box missing"
        );
        if check_hold {
            assert!(
                r.decisions.iter().any(|d| matches!(d, Decision::Step(s)
                    if s.summary().contains("hold condition failed"))),
                "{profile}, {what}: {:#?}",
                r.decisions
            );
        }
        assert_eq!(
            r.unconfirmed.len(),
            1,
            "{profile}, {what}: {:?}",
            r.unconfirmed
        );
        assert!(
            r.unconfirmed[0].contains("not found"),
            "{profile}, {what}: {:?}",
            r.unconfirmed
        );
        let left: Vec<&str> = all
            .into_iter()
            .filter(|b| !r.unconfirmed[0].contains(b))
            .collect();
        assert_eq!(left.len(), 3, "{profile}, {what}: {:?}", r.unconfirmed);
        assert!(
            truth_sorted(&robot.lock(), &left),
            "{profile}, {what}: the others are sorted in the truth"
        );
    };
    for profile in ["pr2", "little-helper"] {
        gone(
            profile,
            "(a) a box not really there",
            "[[disturbance]]\nwhen = { at = 0.0 }\naction = \"remove-item\"\nitem = \"BOX-2\"\n",
            false,
        );
        gone(
            profile,
            "a box taken from the gripper while driving",
            "[[disturbance]]\nwhen = { while-driving = 1 }\naction = \"remove-held\"\n",
            true,
        );
        // (c) a box is elsewhere than the model says (BOX-3 stood in the middle of
        // SHELF-1, 2 mm from BOX-4). The PR2-like robot finds it and sorts it, verified
        // in the truth. The Little-Helper-like robot's rim grasp of BOX-4 closes on
        // BOX-3 beside it (the model had no box there); its postcondition catches that,
        // and BOX-3, put down on SHELF-2 turned, is not seen again: the run must end
        // unverified naming it, never reached.
        let (ctx, robot) = disturbed(
            profile,
            "[[disturbance]]\nwhen = { at = 0.0 }\naction = \"move-item\"\nitem = \"BOX-3\"\nto = \"SHELF-1\"\n",
        );
        let r = reach(&ctx, sorted);
        let truth = truth_sorted(&robot.lock(), &all);
        if profile == "pr2" {
            assert!(r.succeeded, "{profile}, (c): {:#?}", r.decisions);
        }
        if r.succeeded {
            assert!(truth, "{profile}, (c): reached, so sorted in the truth");
        } else {
            assert!(
                r.unconfirmed.iter().any(|u| u.contains("BOX-3")),
                "{profile}, (c): {:?} {:#?}",
                r.unconfirmed,
                r.decisions.last()
            );
        }
    }
    // (b) a box taken out of the rack after the robot put it there (the second skill of
    // the Little-Helper's plan puts BOX-3 in its rack).
    gone(
        "little-helper",
        "(b) a box taken out of the rack",
        "[[disturbance]]\nwhen = { after-skill = 2 }\naction = \"remove-item\"\nitem = \"BOX-3\"\n",
        false,
    );
}
