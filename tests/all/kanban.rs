//! The kanban box exchange (DESIGN.md §4, scenario 2) as seven executions of the real
//! skill components, the same binaries on both simulated robots.

use skillhost_runtime::{Argument, Context, Execution};
use skillhost_sim::{Profile, Scenario, SimRobot};
use skillhost_tests::{runtime, skill};
use skillhost_world::{Query, View};
use std::sync::{Arc, Mutex, RwLock};

fn exchange(profile: &str, seed: u64) -> (Context, Arc<Mutex<SimRobot>>, Vec<Execution>) {
    let scenario = Scenario::shipped("logistics").unwrap();
    let profile = Arc::new(Profile::shipped(profile).unwrap());
    let world = scenario.world_model(&profile);
    let robot = Arc::new(Mutex::new(SimRobot::new(profile.clone(), &scenario, seed)));
    let ctx = Context {
        world: Arc::new(RwLock::new(world)),
        robot: robot.clone(),
    };
    let steps: [(&str, &[(&str, &str)]); 7] = [
        ("drive_to", &[("to", "WORKSTATION")]),
        ("pick_up", &[("object", "BOX-3")]),
        ("drive_to", &[("to", "SHELF-2")]),
        ("place_at", &[("object", "BOX-3"), ("to", "SHELF-2")]),
        ("pick_up", &[("object", "BOX-1")]),
        ("drive_to", &[("to", "WORKSTATION")]),
        ("place_at", &[("object", "BOX-1"), ("to", "WORKSTATION")]),
    ];
    let mut runs = Vec::new();
    for (i, (name, args)) in steps.iter().enumerate() {
        let args: Vec<Argument> = args.iter().map(|(n, v)| Argument::entity(n, v)).collect();
        let run = runtime().execute(&skill(name), &ctx, &args).unwrap();
        assert!(
            run.outcome.succeeded(),
            "{} seed {seed} step {} ({name} {args:?}): {}\n{}",
            profile.name,
            i + 1,
            run.outcome,
            skillhost_sim::events::to_json_lines(robot.lock().unwrap().events())
        );
        runs.push(run);
    }
    (ctx, robot, runs)
}

#[test]
fn the_same_skills_exchange_the_boxes_on_both_robots() {
    for profile in ["pr2", "little-helper"] {
        for seed in [1, 2, 3] {
            let (ctx, robot, runs) = exchange(profile, seed);
            let at = |loc: &str| -> Vec<String> {
                ctx.world
                    .read()
                    .unwrap()
                    .find(&Query::kind("box").at(loc))
                    .unwrap()
                    .into_iter()
                    .map(|e| e.id.clone())
                    .collect()
            };
            assert_eq!(at("SHELF-2"), ["BOX-3"], "{profile}/{seed}: world model");
            assert_eq!(
                at("WORKSTATION"),
                ["BOX-1", "BOX-2"],
                "{profile}/{seed}: world model"
            );
            let r = robot.lock().unwrap();
            let truth = |id: &str| {
                r.world()
                    .resting_on(r.world().item_index(id).unwrap())
                    .map(|f| f.id.clone())
            };
            assert_eq!(
                truth("BOX-3").as_deref(),
                Some("SHELF-2"),
                "{profile}/{seed}: ground truth"
            );
            assert_eq!(
                truth("BOX-1").as_deref(),
                Some("WORKSTATION"),
                "{profile}/{seed}: ground truth"
            );
            let total: f64 = runs.iter().map(|r| r.sim_time).sum();
            assert!(total > 20.0 && total < 600.0, "{profile}/{seed}: {total} s");
            assert!(
                ctx.world
                    .read()
                    .unwrap()
                    .relations(Some("holding"), None, None)
                    .is_empty()
            );
        }
    }
}

#[test]
fn the_robots_take_different_strategies_with_the_same_binary() {
    let (_, _, pr2) = exchange("pr2", 1);
    let (_, _, lh) = exchange("little-helper", 1);
    let calls = |runs: &[Execution], call: &str| {
        runs.iter()
            .flat_map(|r| &r.calls)
            .filter(|c| c.call == call)
            .count()
    };
    assert_eq!(
        calls(&pr2, "arm.move-guarded"),
        4,
        "guarded approach and descent, twice"
    );
    assert_eq!(calls(&lh, "arm.move-guarded"), 0);
    assert_eq!(pr2[1].version, lh[1].version);
}
