//! Control flow in tasks: `foreach` over a query, `if`/`else` on a condition and a
//! bounded `repeat-until`, run on the simulated robots and judged against the
//! simulator's truth; and the control-flow errors the checker reports before anything
//! moves.

use skillhost_runtime::Outcome;
use skillhost_tasks::{StepResult, Task, TaskError};
use skillhost_tests::{library, run_task, shipped_task, sim_cell};
use std::path::{Path, PathBuf};

/// A file under tests/ (scenarios/…, tasks/…).
fn test_file(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(rel)
        .display()
        .to_string()
}

fn test_task(name: &str) -> Task {
    Task::load(Path::new(&test_file(&format!("tasks/{name}.toml"))))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// What `item` rests on in the simulator's truth.
fn resting_on(robot: &skillhost_sim::SimRobot, item: &str) -> String {
    let w = robot.world();
    w.resting_on(w.item_index(item).unwrap())
        .map(|f| f.id.clone())
        .unwrap_or_else(|| "nothing".into())
}

#[test]
fn foreach_with_if_sorts_four_boxes_both_ways_on_the_pr2() {
    let (ctx, robot) = sim_cell(&test_file("scenarios/four-boxes.toml"), "pr2", 1);
    let report = run_task(&ctx, &test_task("sort-shelf"));
    assert!(report.succeeded, "{:?}", report.failure);
    let r = robot.lock();
    for (b, want) in [
        ("BOX-1", "SHELF-1"),
        ("BOX-2", "WORKSTATION"),
        ("BOX-3", "SHELF-1"),
        ("BOX-4", "WORKSTATION"),
    ] {
        assert_eq!(resting_on(&r, b), want, "{b} in truth");
    }
    // Four passes of four calls; no step count is promised up front.
    assert_eq!(report.steps.len(), 16);
    assert_eq!(report.total_steps, None);
    let numbers: Vec<&str> = report.steps[..8]
        .iter()
        .map(|s| s.number.as_str())
        .collect();
    assert_eq!(
        numbers,
        [
            "1.1",
            "1.2",
            "1.3.then.1",
            "1.3.then.2",
            "1.1",
            "1.2",
            "1.3.else.1",
            "1.3.else.2"
        ]
    );
    assert_eq!(report.steps[5].within, ["?box = BOX-2 (2 of 4)"]);
    assert_eq!(
        report.steps[5].arguments_text(),
        "object=BOX-2",
        "the loop variable is substituted"
    );
    assert!(
        report.flow[0].contains("4 match (BOX-1, BOX-2, BOX-3, BOX-4)"),
        "{:?}",
        report.flow
    );
    let branches: Vec<bool> = report
        .flow
        .iter()
        .filter(|f| f.contains("if (empty ?box)"))
        .map(|f| f.ends_with("then"))
        .collect();
    assert_eq!(branches, [true, false, true, false], "{:?}", report.flow);
}

#[test]
fn the_shipped_clear_workstation_task_runs_on_both_robots() {
    for profile in ["pr2", "little-helper"] {
        let (ctx, robot) = sim_cell("logistics", profile, 1);
        let report = run_task(&ctx, &shipped_task("clear-workstation"));
        assert!(report.succeeded, "{profile}: {:?}", report.failure);
        assert_eq!(report.steps.len(), 8, "{profile}");
        let r = robot.lock();
        for b in ["BOX-2", "BOX-3"] {
            assert_eq!(resting_on(&r, b), "SHELF-2", "{profile}: {b}");
        }
    }
}

#[test]
fn repeat_until_stops_when_its_condition_holds_and_fails_at_its_bound() {
    let (ctx, robot) = sim_cell("logistics", "pr2", 1);
    let report = run_task(&ctx, &test_task("until-workstation-empty"));
    assert!(report.succeeded, "{:?}", report.failure);
    assert_eq!(report.steps.len(), 8, "two passes of four calls");
    assert_eq!(report.steps[4].within, ["pass 2 of at most 4"]);
    assert!(
        report.flow.last().unwrap().contains("holds"),
        "{:?}",
        report.flow
    );
    {
        let r = robot.lock();
        assert_eq!(resting_on(&r, "BOX-2"), "SHELF-2");
        assert_eq!(resting_on(&r, "BOX-3"), "SHELF-2");
    }

    // The same loop allowed one pass: it moves one box and then fails, naming the box
    // that is still there.
    let text = std::fs::read_to_string(test_file("tasks/until-workstation-empty.toml"))
        .unwrap()
        .replace("max = 4", "max = 1");
    let task = Task::parse(&text, Path::new("once.toml")).unwrap();
    let (ctx, robot) = sim_cell("logistics", "pr2", 1);
    let report = run_task(&ctx, &task);
    assert!(!report.succeeded);
    assert_eq!(report.steps.len(), 4);
    let f = report.failure.unwrap();
    assert!(f.starts_with("step 1 (`repeat-until`)"), "{f}");
    assert!(f.contains("after 1 pass"), "{f}");
    assert!(f.contains("(at BOX-3 WORKSTATION) is true"), "{f}");
    let r = robot.lock();
    assert_eq!(resting_on(&r, "BOX-2"), "SHELF-2");
    assert_eq!(resting_on(&r, "BOX-3"), "WORKSTATION");
}

fn check(text: &str) -> String {
    let (ctx, robot) = sim_cell("logistics", "pr2", 1);
    let out = match Task::parse(text, Path::new("bad.toml")) {
        Err(e) => e.to_string(),
        Ok(t) => t
            .check(library(), &*ctx.world.read())
            .map(|()| "accepted".to_string())
            .unwrap_or_else(|e: TaskError| e.to_string()),
    };
    assert!(robot.lock().events().len() <= 1, "nothing ran");
    out
}

#[test]
fn control_flow_errors_are_refused_before_anything_moves() {
    let foreach = |body: &str| {
        format!(
            "name = \"t\"\n[[step]]\nforeach = {{ kind = \"box\", at = \"SHELF-2\" }}\nas = \"box\"\n{body}"
        )
    };
    let cases: Vec<(String, &[&str])> = vec![
        (
            foreach("[[step.do]]\nskill = \"pick-up\"\nobject = \"?crate\""),
            &["bad.toml:", "`?crate`", "not bound"],
        ),
        (
            foreach("[[step.do]]\nskill = \"drive-to\"\nto = \"?box\""),
            &["`?box`", "box", "location"],
        ),
        (
            "name = \"t\"\n[[step]]\nforeach = { kind = \"crate\" }\nas = \"c\"\n[[step.do]]\nskill = \"drive-to\"\nto = \"SHELF-1\"".into(),
            &["bad.toml:2", "unknown kind `crate`"],
        ),
        (
            "name = \"t\"\n[[step]]\nforeach = { kind = \"box\" }\n[[step.do]]\nskill = \"drive-to\"\nto = \"SHELF-1\"".into(),
            &["bad.toml:2", "missing `as"],
        ),
        (
            foreach("[[step.do]]\nforeach = { kind = \"box\" }\nas = \"box\"\n[[step.do.do]]\nskill = \"pick-up\"\nobject = \"?box\""),
            &["`?box`", "already"],
        ),
        (
            "name = \"t\"\n[[step]]\nrepeat-until = \"(empty BOX-2)\"\n[[step.do]]\nskill = \"drive-to\"\nto = \"SHELF-1\"".into(),
            &["bad.toml:2", "missing `max"],
        ),
        (
            "name = \"t\"\n[[step]]\nrepeat-until = \"(empty BOX-2)\"\nmax = 0\n[[step.do]]\nskill = \"drive-to\"\nto = \"SHELF-1\"".into(),
            &["bad.toml:", "max"],
        ),
        (
            // Driving never changes whether a box is empty: the loop could only spin.
            "name = \"t\"\n[[step]]\nrepeat-until = \"(empty BOX-2)\"\nmax = 5\n[[step.do]]\nskill = \"drive-to\"\nto = \"SHELF-1\"".into(),
            &["bad.toml:2", "cannot end", "empty"],
        ),
        (
            "name = \"t\"\n[[step]]\nif = \"(emptyy BOX-2)\"\n[[step.then]]\nskill = \"drive-to\"\nto = \"SHELF-1\"".into(),
            &["bad.toml:2", "emptyy"],
        ),
        (
            "name = \"t\"\n[[step]]\nif = \"(empty BOX-9)\"\n[[step.then]]\nskill = \"drive-to\"\nto = \"SHELF-1\"".into(),
            &["bad.toml:2", "BOX-9"],
        ),
        (
            "name = \"t\"\n[[step]]\nif = \"(empty BOX-2)\"\n[[step.else]]\nskill = \"drive-to\"\nto = \"SHELF-1\"".into(),
            &["bad.toml:2", "[[step.then]]"],
        ),
        (
            "name = \"t\"\n[[step]]\nskill = \"drive-to\"\nto = \"SHELF-1\"\nforeach = { kind = \"box\" }\nas = \"b\"".into(),
            &["bad.toml:2", "has `foreach` and `skill`"],
        ),
        (
            foreach("[[step.do]]\nskill = \"pik-up\"\nobject = \"?box\""),
            &["bad.toml:", "step 1.1", "no skill `pik-up`"],
        ),
    ];
    for (text, wants) in &cases {
        let msg = check(text);
        for w in *wants {
            assert!(msg.contains(w), "{text:?}: {msg:?} lacks {w:?}");
        }
    }
    // And the well-formed ones are accepted.
    assert_eq!(
        check(&foreach(
            "[[step.do]]\nskill = \"pick-up\"\nobject = \"?box\"\n[[step.do]]\nif = \"(empty ?box)\"\n[[step.do.then]]\nskill = \"place-at\"\nobject = \"?box\"\nto = \"SHELF-1\""
        )),
        "accepted"
    );
}

#[test]
fn a_failing_call_inside_a_loop_ends_the_task_with_its_place() {
    // The workstation boxes are driven to but never picked: `place-at` has nothing to
    // place on its first pass.
    let task = Task::parse(
        "name = \"t\"\n[[step]]\nforeach = { kind = \"box\", at = \"WORKSTATION\" }\nas = \"box\"\n\
         [[step.do]]\nskill = \"place-at\"\nobject = \"?box\"\nto = \"SHELF-2\"",
        Path::new("t.toml"),
    )
    .unwrap();
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    let report = run_task(&ctx, &task);
    assert!(!report.succeeded);
    assert_eq!(report.steps.len(), 1, "the second pass never ran");
    assert!(
        matches!(
            &report.steps[0].result,
            StepResult::Ran {
                outcome: Outcome::PreconditionsFailed { .. }
            }
        ),
        "nothing was held: {:?}",
        report.steps[0].result
    );
    let f = report.failure.unwrap();
    assert!(
        f.starts_with("step 1.1 (`place-at`, ?box = BOX-2 (1 of 2))"),
        "{f}"
    );
}

/// Six `foreach` nested over every entity, an `if` inside that never holds.
fn nested_foreach_task(depth: usize) -> String {
    let mut text = String::from("name = \"nest\"\n");
    let mut table = String::from("step");
    for k in 0..depth {
        text.push_str(&format!(
            "[[{table}]]\nforeach = {{ kind = \"entity\" }}\nas = \"e{k}\"\n"
        ));
        table.push_str(".do");
    }
    text.push_str(&format!(
        "[[{table}]]\nif = \"(not (hand-empty))\"\n[[{table}.then]]\nskill = \"drive-to\"\nto = \"SHELF-1\"\n"
    ));
    text
}

#[test]
fn nested_foreach_over_every_entity_stops_at_the_task_action_limit() {
    let task = Task::parse(&nested_foreach_task(6), Path::new("nest.toml")).unwrap();
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    let started = std::time::Instant::now();
    let report = run_task(&ctx, &task);
    assert!(!report.succeeded);
    let failure = report.failure.clone().unwrap();
    assert!(
        failure.contains(&format!(
            "more than {} control-flow decisions and skill calls",
            skillhost_tasks::MAX_TASK_ACTIONS
        )),
        "{failure}"
    );
    // The report grew no further than the limit, each line short.
    assert!(report.flow.len() <= skillhost_tasks::MAX_TASK_ACTIONS);
    assert!(report.flow.iter().all(|l| l.len() < 1000));
    assert!(report.steps.is_empty());
    assert!(started.elapsed() < std::time::Duration::from_secs(120));
}
