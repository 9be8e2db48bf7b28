//! Programmed tasks: the shipped rotor-caps tasks on their robots, and what the task
//! checker and executor do with bad tasks.

use skillhost_sim::events::Event;
use skillhost_tasks::{StepResult, Task, TaskError};
use skillhost_tests::{library, run_task, shipped_task, sim_cell};
use skillhost_world::View;
use std::path::Path;

/// Where CAPS-1 rests in truth, in the press table's frame from its front-left corner.
fn caps_on_press_table(robot: &skillhost_sim::SimRobot) -> (String, f64, f64) {
    let w = robot.world();
    let on = w
        .resting_on(w.item_index("CAPS-1").unwrap())
        .map(|f| f.id.clone())
        .unwrap_or_default();
    let t = w.fixture("PRESS-TABLE").unwrap();
    let p = t
        .pose
        .inverse_transform_point(&w.item("CAPS-1").unwrap().pose.translation.vector.into());
    (on, p.x + t.size.x / 2.0, p.y + t.size.y / 2.0)
}

#[test]
fn rotor_caps_runs_on_both_robots_with_their_own_task_files() {
    // The Little-Helper-like robot calibrates at the station (QR marker) before it
    // places; the PR2-like robot carries the box in its fingers and cannot touch the
    // table then, so its placement carries its localisation error.
    for (profile, task, tolerance) in [
        ("little-helper", "rotor-caps-little-helper", 0.015),
        ("pr2", "rotor-caps-pr2", 0.04),
    ] {
        for seed in [1, 2, 3] {
            let (ctx, robot) = sim_cell("rotor-caps", profile, seed);
            let report = run_task(&ctx, &shipped_task(task));
            assert!(report.succeeded, "{profile}/{seed}: {:?}", report.failure);
            let r = robot.lock();
            let (on, x, y) = caps_on_press_table(&r);
            assert_eq!(on, "PRESS-TABLE", "{profile}/{seed}");
            let off = ((x - 1.40).powi(2) + (y - 0.25).powi(2)).sqrt();
            assert!(
                off < tolerance,
                "{profile}/{seed}: ({x:.3}, {y:.3}) is {off:.3} m off"
            );
            assert_eq!(r.fixture_activated("PRESS"), Some(true), "{profile}/{seed}");
            let via_rack = r
                .events()
                .iter()
                .any(|e| matches!(e, Event::Release { on, .. } if on == "RACK"));
            assert_eq!(via_rack, profile == "little-helper", "{profile}/{seed}");
            assert_eq!(
                ctx.world
                    .read()
                    .get("PRESS")
                    .unwrap()
                    .attribute("activated"),
                Some(&true.into())
            );
        }
    }
}

#[test]
fn a_task_for_the_platform_is_refused_on_a_robot_without_one_before_anything_runs() {
    let (ctx, robot) = sim_cell("rotor-caps", "pr2", 1);
    let task = shipped_task("rotor-caps-little-helper");
    let err = task.check(library(), &*ctx.world.read()).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("rotor-caps-little-helper.toml:"), "{msg}");
    assert!(msg.contains("step 3 (`place-on`)"), "{msg}");
    assert!(msg.contains("no entity `RACK`"), "{msg}");
    assert!(robot.lock().events().len() <= 1, "nothing ran");
}

fn parse(text: &str) -> Result<Task, TaskError> {
    Task::parse(text, Path::new("bad.toml"))
}

fn check(text: &str) -> String {
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    match parse(text) {
        Err(e) => e.to_string(),
        Ok(t) => t
            .check(library(), &*ctx.world.read())
            .map(|()| "accepted".to_string())
            .unwrap_or_else(|e| e.to_string()),
    }
}

#[test]
fn malformed_tasks_are_refused_with_file_line_and_name() {
    let cases: [(&str, &[&str]); 8] = [
        (
            "name = \"t\"\n[[step]\nskill = \"drive-to\"",
            &["bad.toml", "line 2"],
        ),
        ("name = \"t\"\n", &["bad.toml", "step"]),
        (
            "name = \"t\"\n\n[[step]]\nskill = \"pik-up\"\nobject = \"BOX-1\"",
            &["bad.toml:3", "step 1", "no skill `pik-up`", "pick-up"],
        ),
        (
            "name = \"t\"\n[[step]]\nskill = \"drive-to\"\nto = \"SHELF-1\"\n[[step]]\nskill = \"drive-to\"\ndestination = \"SHELF-2\"",
            &[
                "bad.toml:5",
                "step 2",
                "no parameter `destination`",
                "parameters: to",
            ],
        ),
        (
            "name = \"t\"\n[[step]]\nskill = \"place-at\"\nobject = \"BOX-1\"",
            &["bad.toml:2", "missing `to`"],
        ),
        (
            "name = \"t\"\n[[step]]\nskill = \"drive-to\"\nto = \"SHELF-9\"",
            &["bad.toml:2", "no entity `SHELF-9`"],
        ),
        (
            "name = \"t\"\n[[step]]\nskill = \"drive-to\"\nto = 3.5",
            &["must be an entity of kind `location`, not a number"],
        ),
        (
            "name = \"t\"\n[[step]]\nskill = \"pick-up\"\nobject = { kind = \"crate\" }",
            &["unknown kind `crate`"],
        ),
    ];
    for (text, wants) in cases {
        let msg = check(text);
        for w in wants {
            assert!(msg.contains(w), "{text:?}: {msg:?} lacks {w:?}");
        }
    }
    assert_eq!(
        check(
            "name = \"t\"\n[[step]]\nskill = \"drive-to\"\nto = { kind = \"shelf\", accepts = \"empty\" }"
        ),
        "accepted"
    );
}

#[test]
fn a_query_is_resolved_when_its_step_starts_and_reported() {
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    let task = parse(
        "name = \"t\"\n[[step]]\nskill = \"drive-to\"\nto = { kind = \"shelf\", accepts = \"empty\" }\n\
         [[step]]\nskill = \"pick-up\"\nobject = { kind = \"box\", at = \"FEEDER\" }",
    )
    .unwrap();
    let report = run_task(&ctx, &task);
    assert_eq!(
        report.steps[0].bindings,
        ["to = SHELF-1 (the accepts=\"empty\" shelf)"]
    );
    assert!(report.steps[0].succeeded());
    // Nothing is at the feeder: the second step does not start, and says why.
    assert!(!report.succeeded);
    match &report.steps[1].result {
        StepResult::NotStarted { reason } => {
            assert!(
                reason.contains("nothing in the world model is the box at FEEDER"),
                "{reason}"
            )
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        report
            .failure
            .as_deref()
            .map(|f| f.starts_with("step 2 (`pick-up`)")),
        Some(true)
    );
}

#[test]
fn the_first_failing_step_ends_the_task_and_names_the_reason() {
    let (ctx, robot) = sim_cell("logistics", "little-helper", 1);
    let task = parse(
        "name = \"t\"\n[[step]]\nskill = \"place-at\"\nobject = \"BOX-2\"\nto = \"SHELF-2\"\n\
         [[step]]\nskill = \"drive-to\"\nto = \"SHELF-2\"",
    )
    .unwrap();
    let before = robot.lock().true_base();
    let report = run_task(&ctx, &task);
    assert!(!report.succeeded);
    assert_eq!(report.steps.len(), 1, "step 2 never ran");
    let f = report.failure.unwrap();
    assert!(
        f.contains("step 1 (`place-at`)") && f.contains("object in gripper"),
        "{f}"
    );
    assert_eq!(robot.lock().true_base(), before, "the robot did not move");
}

#[test]
fn an_open_parameter_is_bound_to_what_lets_the_rest_of_the_task_go_through() {
    let (ctx, robot) = sim_cell("logistics", "pr2", 1);
    // Both full boxes at the workstation satisfy pick-up's preconditions; only BOX-3 lets
    // the later `place-at BOX-3 SHELF-2` replay, so BOX-3 it is (BOX-2 comes first by id).
    let task = parse(
        "name = \"t\"\n[[step]]\nskill = \"pick-up\"\nobject = \"?\"\n\
         [[step]]\nskill = \"drive-to\"\nto = \"SHELF-2\"\n\
         [[step]]\nskill = \"place-at\"\nobject = \"BOX-3\"\nto = \"SHELF-2\"",
    )
    .unwrap();
    let report = run_task(&ctx, &task);
    assert!(report.succeeded, "{:?}", report.failure);
    let why = &report.steps[0].bindings[0];
    assert!(
        why.starts_with("object = BOX-3 (open; 2 binding(s)"),
        "{why}"
    );
    assert!(why.contains("2 of the next 2 step(s) replay"), "{why}");
    let r = robot.lock();
    let on = r
        .world()
        .resting_on(r.world().item_index("BOX-3").unwrap())
        .map(|f| f.id.clone());
    assert_eq!(on.as_deref(), Some("SHELF-2"));
    drop(r);
    // Alone, the first in id order.
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    let alone = parse("name = \"t\"\n[[step]]\nskill = \"pick-up\"\nobject = \"?\"").unwrap();
    let report = run_task(&ctx, &alone);
    assert!(
        report.steps[0].bindings[0].starts_with("object = BOX-2"),
        "{:?}",
        report.steps[0].bindings
    );
}

#[test]
fn an_open_parameter_without_a_fitting_entity_stops_the_task_with_the_reason() {
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    let task =
        parse("name = \"t\"\n[[step]]\nskill = \"unload-in\"\nobject = \"?\"\nfeeder = \"FEEDER\"")
            .unwrap();
    let report = run_task(&ctx, &task);
    assert!(!report.succeeded);
    match &report.steps[0].result {
        StepResult::NotStarted { reason } => assert!(
            reason.contains("no binding of `object` satisfies `unload-in`'s preconditions"),
            "{reason}"
        ),
        other => panic!("{other:?}"),
    }
    assert!(check("name = \"t\"\n[[step]]\nskill = \"place-on\"\nobject = \"BOX-1\"\nsurface = \"SHELF-1\"\nx = \"?\"\ny = 0.1").contains("cannot be left open"));
}

#[test]
fn parsing_and_checking_a_task_takes_time_linear_in_its_steps() {
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    let step = "[[step]]\nskill = \"drive-to\"\nto = \"SHELF-1\"\n";
    // The best of three, so that a busy machine's pause does not count.
    let time = |steps: usize| {
        let text = format!("name = \"long\"\n{}", step.repeat(steps));
        (0..3)
            .map(|_| {
                let started = std::time::Instant::now();
                let task = Task::parse(&text, Path::new("long.toml")).unwrap();
                task.check(library(), &*ctx.world.read()).unwrap();
                started.elapsed()
            })
            .min()
            .unwrap()
    };
    let (small, large) = (time(1_000), time(16_000));
    // 16 times the steps: about 16 times the time when linear, 256 when quadratic.
    assert!(
        large < small * 64 + std::time::Duration::from_millis(100),
        "{small:?} for 1 000 steps, {large:?} for 16 000"
    );
    eprintln!("{small:?} for 1 000 steps, {large:?} for 16 000");
}
