//! The published kanban experiment by gestures: the seven steps sequenced with their
//! places and the empty box left open, every one taught by the simulated instructor's
//! pointing (one mistaken pointing taken back with a stop, follow-me to the warehouse
//! and back), the task saved with an abort, then run on the robot.

use skillhost_robot::Base;
use skillhost_sim::SimRig;
use skillhost_sim::instructor::{Instructor, parse_script};
use skillhost_tasks::{Task, fill_open, open_parameters};
use skillhost_teach::fsm::{Outcome, State};
use skillhost_teach::pointing::in_model;
use skillhost_teach::{Candidate, Driver, Slot};
use skillhost_tests::{library, run_task, shipped_task, sim_cell};
use skillhost_world::{Change, ChangeSet};

/// Where the instructor steps up to the robot.
const INSTRUCTOR_AT: [f64; 2] = [2.5, 2.9];

/// The instructor's script (examples/teach/kanban.toml).
fn kanban_script() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/teach/kanban.toml");
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn the_kanban_task_is_taught_by_gestures_and_then_runs_on_the_little_helper() {
    let task = shipped_task("kanban-teach");
    let open = open_parameters(&task.steps, library());
    let kinds: Vec<(&str, &str)> = open
        .iter()
        .map(|o| (o.skill.as_str(), o.kind.as_str()))
        .collect();
    assert_eq!(
        kinds,
        [
            ("drive-to", "location"),
            ("pick-from", "location"),
            ("drive-to", "location"),
            ("place-at", "location"),
            ("pick-up", "item"),
            ("drive-to", "location"),
            ("place-at", "location"),
        ]
    );
    let slots: Vec<Slot> = open
        .iter()
        .map(|o| Slot {
            step: o.step.clone(),
            skill: o.skill.clone(),
            parameter: o.parameter.clone(),
            kind: o.kind.clone(),
        })
        .collect();
    let seed = 4;
    let (ctx, robot) = sim_cell("logistics", "little-helper", seed);
    // The robot where the scenario starts it, facing the workstation: it backs away
    // to turn to the instructor.
    let steps = parse_script(&kanban_script(), robot.lock().world()).unwrap();
    let person = Instructor::new(1, INSTRUCTOR_AT, 0.0, steps);
    let mut rig = SimRig::new(robot.clone(), person, seed);
    let mut teaching = Driver::new(slots);
    // What the robot may take a pointing to mean: its world model's entities of the
    // parameter's kind, where the model has them.
    let model = ctx.world.clone();
    let candidates = move |slot: &Slot| -> Vec<Candidate> { in_model(&*model.read(), &slot.kind) };
    let log = teaching.run(&mut rig, &candidates, 600.0).unwrap();
    let outcomes: Vec<&Outcome> = log.iter().flat_map(|s| &s.outcomes).collect();
    let session = &teaching.session;
    assert_eq!(session.teaching().state(), State::Saved, "{outcomes:#?}");
    assert!(
        outcomes.contains(&&Outcome::Redo {
            slot: 2,
            was: "SHELF-1".into()
        }),
        "{outcomes:#?}"
    );
    assert_eq!(
        outcomes
            .iter()
            .filter(|o| matches!(o, Outcome::FollowStarted))
            .count(),
        2
    );
    let values: Vec<String> = session
        .teaching()
        .values()
        .iter()
        .flatten()
        .cloned()
        .collect();
    assert_eq!(
        values,
        [
            "WORKSTATION",
            "WORKSTATION",
            "SHELF-2",
            "SHELF-2",
            "BOX-1",
            "WORKSTATION",
            "WORKSTATION"
        ]
    );
    let taught_in = teaching.t;
    // The robot's model learns where following took it.
    let pose = robot.lock().base_pose();
    {
        let mut w = ctx.world.write();
        let mut tx = ChangeSet::new();
        tx.record(
            &w,
            Change::SetPose {
                id: "robot".into(),
                pose,
            },
        )
        .unwrap();
        w.commit(&tx).unwrap();
    }
    // The taught values go into the file's text, as the service saves it; the filled
    // file leaves nothing open.
    let text = std::fs::read_to_string(&task.path).unwrap();
    let taught: Vec<Option<String>> = values.into_iter().map(Some).collect();
    let filled = fill_open(&text, &open, &taught);
    let task = Task::parse(&filled, &task.path).unwrap();
    assert!(open_parameters(&task.steps, library()).is_empty());
    let report = run_task(&ctx, &task);
    assert!(report.succeeded, "{:?}", report.failure);
    assert_eq!(report.steps.len(), 7);
    // In the simulator's truth BOX-1 stands on the workstation now.
    let r = robot.lock();
    let w = r.world();
    let on = w
        .resting_on(w.item_index("BOX-1").unwrap())
        .map(|f| f.id.as_str());
    assert_eq!(on, Some("WORKSTATION"));
    // The published operators took 2 to 7.5 minutes; the simulated instructor is
    // quicker than people new to the robot, but not instant.
    assert!(
        (30.0..450.0).contains(&taught_in),
        "taught in {taught_in:.1} s"
    );
}
