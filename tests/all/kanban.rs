//! The kanban box exchange (the published kanban scenario): the shipped task file, seven
//! executions of the real skill components, the same binaries on both simulated robots.

use parking_lot::Mutex;
use skillhost_runtime::Context;
use skillhost_sim::SimRobot;
use skillhost_tasks::TaskReport;
use skillhost_tests::{run_task, shipped_task, sim_cell};
use skillhost_world::{Query, View};
use std::sync::Arc;

fn exchange(profile: &str, seed: u64) -> (Context, Arc<Mutex<SimRobot>>, TaskReport) {
    let (ctx, robot) = sim_cell("logistics", profile, seed);
    let report = run_task(&ctx, &shipped_task("kanban"));
    assert!(
        report.succeeded,
        "{profile} seed {seed}: {:?}\n{}",
        report.failure,
        skillhost_sim::events::to_json_lines(robot.lock().events())
    );
    (ctx, robot, report)
}

#[test]
fn the_shipped_kanban_task_exchanges_the_boxes_on_both_robots() {
    for profile in ["pr2", "little-helper"] {
        for seed in [1, 2, 3] {
            let (ctx, robot, report) = exchange(profile, seed);
            assert_eq!(report.steps.len(), 7);
            // pick-from chose one of the two full boxes at the workstation; place-at
            // found it held.
            let picked = match &report.steps[3].arguments[0].value {
                skillhost_runtime::ArgValue::Entity(id) => id.clone(),
                other => panic!("{other:?}"),
            };
            assert!(["BOX-2", "BOX-3"].contains(&picked.as_str()), "{picked}");
            let left = if picked == "BOX-2" { "BOX-3" } else { "BOX-2" };
            let at = |loc: &str| -> Vec<String> {
                ctx.world
                    .read()
                    .find(&Query::kind("box").at(loc))
                    .unwrap()
                    .into_iter()
                    .map(|e| e.id.clone())
                    .collect()
            };
            assert_eq!(
                at("SHELF-2"),
                std::slice::from_ref(&picked),
                "{profile}/{seed}: world model"
            );
            let mut ws = vec!["BOX-1".to_string(), left.to_string()];
            ws.sort();
            assert_eq!(at("WORKSTATION"), ws, "{profile}/{seed}: world model");
            let r = robot.lock();
            let truth = |id: &str| {
                r.world()
                    .resting_on(r.world().item_index(id).unwrap())
                    .map(|f| f.id.clone())
            };
            assert_eq!(
                truth(&picked).as_deref(),
                Some("SHELF-2"),
                "{profile}/{seed}: truth"
            );
            assert_eq!(
                truth("BOX-1").as_deref(),
                Some("WORKSTATION"),
                "{profile}/{seed}: truth"
            );
            assert!(
                report.sim_time > 20.0 && report.sim_time < 600.0,
                "{profile}/{seed}: {} s",
                report.sim_time
            );
            assert!(
                ctx.world
                    .read()
                    .relations(Some("holding"), None, None)
                    .is_empty()
            );
        }
    }
}

#[test]
fn the_robots_take_different_strategies_with_the_same_binary() {
    let (_, pr2_robot, pr2) = exchange("pr2", 1);
    let (_, lh_robot, lh) = exchange("little-helper", 1);
    let guarded = |robot: &Arc<Mutex<SimRobot>>| {
        robot
            .lock()
            .events()
            .iter()
            .filter(|e| matches!(e, skillhost_sim::events::Event::Guarded { .. }))
            .count()
    };
    assert_eq!(
        guarded(&pr2_robot),
        4,
        "guarded approach and descent, twice"
    );
    assert_eq!(guarded(&lh_robot), 0);
    assert_eq!(pr2.steps[1].version, lh.steps[1].version);
}
