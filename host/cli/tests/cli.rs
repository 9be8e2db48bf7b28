//! The `skillhost` binary as a user runs it.

use skillhost_tests::plugin;
use std::process::{Command, Output};

fn skillhost(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(args)
        .output()
        .expect("runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn inspect_prints_descriptor_capabilities_imports_and_size() {
    let wasm = plugin("pick_up");
    let out = skillhost(&["inspect", wasm.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.starts_with("pick-up 0.1.0 — Pick up an object"),
        "{stdout}"
    );
    assert!(stdout.contains("requires:      arm, gripper"), "{stdout}");
    assert!(
        stdout.contains("skillhost:skill/perception@0.1.2"),
        "{stdout}"
    );
    assert!(stdout.contains("KiB"), "{stdout}");
    assert!(
        stdout.contains("built against: skillhost:skill@0.1.2"),
        "{stdout}"
    );
    // A skill built against the frozen 0.1.0 says so, and its imports carry 0.1.0.
    let frozen = plugin("wit_0_1_0");
    let out = skillhost(&["inspect", frozen.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("built against: skillhost:skill@0.1.0")
            && stdout.contains("skillhost:skill/perception@0.1.0"),
        "{stdout}"
    );
}

#[test]
fn inspect_json_is_machine_readable() {
    let wasm = plugin("pick_up");
    let out = skillhost(&["inspect", "--json", wasm.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["descriptor"]["name"], "pick-up");
    assert_eq!(v["capabilities"], serde_json::json!(["arm", "gripper"]));
    assert_eq!(
        v["size"].as_u64().unwrap(),
        std::fs::metadata(&wasm).unwrap().len()
    );
    assert!(
        v["imports"]
            .as_array()
            .unwrap()
            .iter()
            .any(|i| i["interface"] == "arm")
    );
}

#[test]
fn inspect_rejects_a_component_of_another_world_with_status_2() {
    let wasm = plugin("not-a-skill");
    let out = skillhost(&["inspect", wasm.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("not a skill"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn inspect_with_a_restricted_policy_names_the_forbidden_import() {
    let wasm = plugin("pick_up");
    let out = skillhost(&[
        "inspect",
        "--allow",
        "world-model,arm,gripper,base,robot,log",
        wasm.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("imports `perception`"),
        "{}",
        text(&out.stderr)
    );
    let out = skillhost(&["inspect", "--allow", "teleport", wasm.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("unknown interface `teleport`"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn exec_runs_pick_up_and_reports_the_changes() {
    let wasm = plugin("pick_up");
    let out = skillhost(&["exec", wasm.to_str().unwrap(), "--arg", "object=BOX-1"]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("+holding(robot, BOX-1)"), "{stdout}");
    assert!(
        stdout.contains("result: succeeded: picked up BOX-1"),
        "{stdout}"
    );
}

#[test]
fn exec_prints_the_values_a_skill_reports() {
    let out = skillhost(&["exec", plugin("wit_0_1_0").to_str().unwrap()]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    let values = stdout.split("values:\n").nth(1).unwrap_or_default();
    assert!(values.trim_start().starts_with("detected = "), "{stdout}");
}

#[test]
fn exec_failures_have_distinct_exit_codes() {
    let wasm = plugin("pick_up");
    // A bad argument: nothing ran, usage-level error.
    let out = skillhost(&["exec", wasm.to_str().unwrap(), "--arg", "object=TABLE"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("`TABLE` is of kind `table`, not `item` or below"),
        "{}",
        text(&out.stderr)
    );
    // A skill that ran and failed.
    let out = skillhost(&[
        "exec",
        plugin("hostile_panic").to_str().unwrap(),
        "--arg",
        "target=BOX-1",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["outcome"]["result"], "aborted");
    assert_eq!(v["outcome"]["reason"]["kind"], "trap");
}

#[test]
fn every_subcommand_has_help() {
    for sub in [
        &["--help"][..],
        &["inspect", "--help"],
        &["exec", "--help"],
        &["sim", "render", "--help"],
        &["pddl", "solve", "--help"],
        &["pddl", "validate", "--help"],
        &["serve", "--help"],
        &["skill", "load", "--help"],
        &["task", "submit", "--help"],
        &["runs", "--help"],
        &["events", "--help"],
    ] {
        let out = skillhost(sub);
        assert!(out.status.success());
        assert!(text(&out.stdout).contains("Usage: skillhost"), "{sub:?}");
        assert!(
            text(&out.stdout).contains("Exit status: 0 done; 1 it ran"),
            "{sub:?}: every help says what the exit status means"
        );
    }
    // A usage error is status 2, as the help says.
    assert_eq!(skillhost(&["exec"]).status.code(), Some(2));
}

#[test]
fn cli_values_are_checked_before_anything_connects() {
    // Parsed by clap's value parsers: no NATS server is needed to refuse them.
    for (args, says) in [
        (
            &["fleet", "rollout", "pick-up"][..],
            "expected SKILL@VERSION",
        ),
        (&["fleet", "rollout", "@1.0.0"], "expected SKILL@VERSION"),
        (
            &["fleet", "rollout", "pick-up@one"],
            "`one` is not a version",
        ),
        (
            &["fleet", "rollout", "pick-up@1.0.0", "--on-lost", "wait"],
            "[possible values: continue, stop]",
        ),
        (
            &["inspect", "x.wasm", "--allow", "arm,wheels"],
            "unknown interface `wheels`",
        ),
    ] {
        let out = skillhost(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            text(&out.stderr).contains(says),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
    let help = text(&skillhost(&["fleet", "rollout", "--help"]).stdout);
    assert!(
        help.contains("<SKILL@VERSION>") && help.contains("[possible values: continue, stop]"),
        "{help}"
    );
}

#[test]
fn exec_on_a_simulated_robot_writes_an_event_log_that_renders() {
    let dir = std::env::temp_dir().join(format!("skillhost-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let events = dir.join("run.jsonl");
    let wasm = plugin("find_box");
    let out = skillhost(&[
        "exec",
        wasm.to_str().unwrap(),
        "--world",
        "logistics",
        "--robot",
        "little-helper",
        "--arg",
        "object=BOX-2",
        "--events",
        events.to_str().unwrap(),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.starts_with("find-box 0.1.0 on the simulated little-helper in `logistics` (seed 1)"),
        "{stdout}"
    );
    assert!(std::fs::read_to_string(&events).unwrap().lines().count() >= 2);
    let svg = dir.join("run.svg");
    let out = skillhost(&[
        "sim",
        "render",
        "logistics",
        "--run",
        events.to_str().unwrap(),
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(text(&out.stdout).trim(), svg.to_str().unwrap());
    assert!(
        std::fs::read_to_string(&svg)
            .unwrap()
            .contains(">BOX-2</text>")
    );
    // A file that is not an event log, and a scenario that does not exist.
    let out = skillhost(&[
        "sim",
        "render",
        "logistics",
        "--run",
        wasm.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let out = skillhost(&["sim", "render", "nowhere"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("`nowhere` is neither a scenario file nor a shipped scenario"),
        "{}",
        text(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("skillhost-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn run_executes_the_shipped_kanban_task_and_writes_a_log_that_renders() {
    let dir = temp_dir("run");
    let events = dir.join("kanban.jsonl");
    let svg = dir.join("kanban.svg");
    let out = skillhost(&[
        "run",
        "kanban",
        "--robot",
        "little-helper",
        "--seed",
        "2",
        "--events",
        events.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}\n{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    let progress = text(&out.stderr);
    for n in 1..=7 {
        assert!(progress.contains(&format!("[{n}/7]")), "{progress}");
    }
    let stdout = text(&out.stdout);
    assert!(stdout.contains("succeeded: 7/7 steps"), "{stdout}");
    assert!(stdout.contains("chose object = BOX-1"), "{stdout}");
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let render = skillhost(&[
        "sim",
        "render",
        "logistics",
        "--run",
        events.to_str().unwrap(),
        "-o",
        dir.join("again.svg").to_str().unwrap(),
    ]);
    assert!(render.status.success(), "{}", text(&render.stderr));
}

#[test]
fn run_json_reports_each_step_and_a_failed_step_exits_1() {
    let dir = temp_dir("fail");
    let task = dir.join("t.toml");
    std::fs::write(
        &task,
        "name = \"t\"\nworld = \"logistics\"\n[[step]]\nskill = \"drive-to\"\nto = \"FEEDER\"\n\
         [[step]]\nskill = \"unload-in\"\nobject = \"BOX-2\"\nfeeder = \"FEEDER\"\n",
    )
    .unwrap();
    let events = dir.join("e.jsonl");
    let out = skillhost(&[
        "run",
        task.to_str().unwrap(),
        "--json",
        "--events",
        events.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["succeeded"], false);
    assert_eq!(v["steps"][0]["result"]["outcome"]["result"], "succeeded");
    assert_eq!(v["steps"][1]["skill"], "unload-in");
    assert!(
        v["failure"].as_str().unwrap().contains("box in gripper"),
        "{}",
        v["failure"]
    );
}

#[test]
fn run_refuses_a_malformed_task_with_file_and_line_and_exit_2() {
    let dir = temp_dir("bad");
    let task = dir.join("bad.toml");
    std::fs::write(
        &task,
        "name = \"bad\"\nworld = \"logistics\"\n\n[[step]]\nskill = \"fly-to\"\nto = \"SHELF-1\"\n",
    )
    .unwrap();
    let out = skillhost(&["run", task.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("bad.toml:4") && err.contains("no skill `fly-to`"),
        "{err}"
    );
    let out = skillhost(&["run", "no-such-task"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("kanban"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn conformance_prints_a_table_and_fails_when_a_case_fails() {
    let out = skillhost(&["conformance", "--robots", "pr2"]);
    assert!(
        out.status.success(),
        "{}\n{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    let stdout = text(&out.stdout);
    for skill in [
        "pick-up",
        "pick-from",
        "place-at",
        "place-on",
        "drive-to",
        "unload-in",
        "calibrate-at",
        "press-button",
    ] {
        assert!(
            stdout.contains(&format!("\n{skill} ")),
            "{skill} missing:\n{stdout}"
        );
    }
    assert!(stdout.contains("(8 plugins × 1 profiles)"), "{stdout}");
    // A third-party style check: a component with a cases file beside it.
    let dir = temp_dir("conf");
    let wasm = dir.join("pick_up.wasm");
    std::fs::copy(plugin("pick_up"), &wasm).unwrap();
    std::fs::write(
        dir.join("pick_up.conformance.toml"),
        "skill = \"pick-up\"\n[[case]]\nname = \"wrong claim\"\nscenario = \"logistics\"\n\
         call = { object = \"BOX-1\" }\nexpect = \"success\"\n",
    )
    .unwrap();
    let out = skillhost(&["conformance", wasm.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["total"], 2);
    assert_eq!(v["passed"], 0);
    assert_eq!(v["results"][0]["verdict"]["verdict"], "fail");
}

#[test]
fn plan_execute_exits_3_with_the_facts_when_the_goal_cannot_be_verified() {
    let cabinet =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/scenarios/cabinet.toml");
    let out = skillhost(&[
        "plan",
        "--world",
        cabinet.to_str().unwrap(),
        "--robot",
        "little-helper",
        "--goal",
        "(at BOX-1 CABINET)",
        "--execute",
    ]);
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(3),
        "{stdout}\n{}",
        text(&out.stderr)
    );
    assert!(
        stdout.contains(
            "goal unverified: the world model says it holds, but these were not confirmed:"
        ) && stdout.contains("- `BOX-1` on CABINET: not in view from any pose tried"),
        "{stdout}"
    );
    assert!(stdout.contains("looking at CABINET again from"), "{stdout}");
    assert!(stdout.contains("UNVERIFIED: "), "{stdout}");
    assert!(!stdout.contains("goal reached"), "{stdout}");
}

#[test]
fn plan_prints_an_ipc_plan_and_executes_it_with_replanning() {
    let goal = "(and (not (empty FEEDER)) (hand-empty))";
    let out = skillhost(&[
        "plan",
        "--world",
        "logistics",
        "--robot",
        "pr2",
        "--goal",
        goal,
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines[0], "(pick-up BOX-2)", "{stdout}");
    assert!(
        lines[..lines.len() - 1]
            .iter()
            .all(|l| l.starts_with('(') && l.ends_with(')'))
    );
    assert!(lines.last().unwrap().starts_with("; cost = 26"), "{stdout}");
    let dir = temp_dir("plan");
    let disturb = dir.join("d.toml");
    std::fs::write(
        &disturb,
        "[[disturbance]]\nwhen = { while-driving = 1 }\naction = \"remove-held\"\n",
    )
    .unwrap();
    let out = skillhost(&[
        "plan",
        "--world",
        "logistics",
        "--robot",
        "pr2",
        "--goal",
        goal,
        "--execute",
        "--disturb",
        disturb.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}\n{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["succeeded"], true);
    assert_eq!(v["replans"], 1);
    // The drive's hold condition stops it when the box is taken (docs/skills.md).
    assert_eq!(v["skills_executed"], 8);
    // Random faults from a file: every drive fails once in a while, every grasp slips
    // sometimes; the monitor still reaches the goal, and a bad file is named.
    let faults = dir.join("faults.toml");
    std::fs::write(
        &faults,
        "seed = 1\ngripper-slip = 0.3\nnavigation-failure = 0.3\n",
    )
    .unwrap();
    let plan_with = |file: &std::path::Path| {
        skillhost(&[
            "plan",
            "--world",
            "logistics",
            "--robot",
            "pr2",
            "--goal",
            goal,
            "--execute",
            "--faults",
            file.to_str().unwrap(),
            "--json",
        ])
    };
    let out = plan_with(&faults);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["succeeded"], true);
    // Without faults this goal takes 5 skills and no replan (the plan above).
    assert!(
        v["skills_executed"].as_u64().unwrap() > 5,
        "the faults cost extra skills: {v}"
    );
    assert!(v["replans"].as_u64().unwrap() >= 1, "{v}");
    std::fs::write(&faults, "seed = 5\ngripper-slip = 3\n").unwrap();
    let out = plan_with(&faults);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("faults.toml") && err.contains("gripper-slip"),
        "{err}"
    );
    let out = skillhost(&[
        "plan",
        "--world",
        "logistics",
        "--goal",
        "(at BOX-9 SHELF-1)",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("no entity `BOX-9`"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn pddl_export_writes_the_domain_of_the_loaded_skills_and_the_problem() {
    let dir = temp_dir("pddl");
    let out = skillhost(&[
        "pddl",
        "export",
        "--world",
        "logistics",
        "--robot",
        "little-helper",
        "--goal",
        "(and (not (empty FEEDER)) (hand-empty))",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let domain = std::fs::read_to_string(dir.join("domain.pddl")).unwrap();
    for want in [
        "(define (domain skillhost)",
        ":conditional-effects :numeric-fluents",
        "box part - item",
        "(at ?a0 - item ?a1 - location)",
        "(:action pick-up",
        "(:action unload-in",
        // `(if (on-robot ?to) 1 2)` as conditional cost effects, in one flat `and`.
        "(increase (load ?to) 1) (when (on-robot ?to) (increase (total-cost) 1)) (when (not (on-robot ?to)) (increase (total-cost) 2))",
        "; left out: place-on",
    ] {
        assert!(domain.contains(want), "{want:?} not in\n{domain}");
    }
    let problem = std::fs::read_to_string(dir.join("problem.pddl")).unwrap();
    for want in [
        "(define (problem logistics-little-helper) (:domain skillhost)",
        "BOX-1 BOX-2 BOX-3 BOX-4 - box",
        "(at BOX-1 SHELF-2)",
        "(= (load-limit RACK) 2)",
        "(:goal (and (not (empty FEEDER)) (hand-empty)))",
        "(:metric minimize (total-cost))",
    ] {
        assert!(problem.contains(want), "{want:?} not in\n{problem}");
    }
    let out = skillhost(&[
        "pddl",
        "export",
        "--world",
        "logistics",
        "--robot",
        "pr2",
        "--goal",
        "(hand-empty)",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    assert!(
        !std::fs::read_to_string(dir.join("problem.pddl"))
            .unwrap()
            .contains("RACK")
    );
}

/// Parses a domain and a problem with the independent `pddl` crate; panics naming the file.
/// PDDL is case-insensitive and that parser is not, so both go in lower case.
fn independent_parse(domain: &std::path::Path, problem: &std::path::Path) {
    use pddl::Parser as _;
    let d = std::fs::read_to_string(domain).unwrap().to_lowercase();
    pddl::Domain::from_str(&d)
        .unwrap_or_else(|e| panic!("{}: refused by the pddl crate: {e:?}", domain.display()));
    let p = std::fs::read_to_string(problem).unwrap().to_lowercase();
    pddl::Problem::from_str(&p)
        .unwrap_or_else(|e| panic!("{}: refused by the pddl crate: {e:?}", problem.display()));
}

#[test]
fn every_shipped_goal_and_example_exports_pddl_an_independent_parser_reads() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut goals: Vec<_> = std::fs::read_dir(root.join("examples/goals"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    goals.sort();
    assert!(goals.len() >= 3, "{goals:?}");
    let dir = temp_dir("pddl-independent");
    for goal in &goals {
        // The goal file names its scenario: rotor-caps.goal, the rest logistics.
        let stem = goal.file_stem().unwrap().to_str().unwrap();
        let world = if stem == "rotor-caps" {
            "rotor-caps"
        } else {
            "logistics"
        };
        for robot in ["pr2", "little-helper"] {
            let out_dir = dir.join(format!("{stem}-{robot}"));
            let out = skillhost(&[
                "pddl",
                "export",
                "--world",
                world,
                "--robot",
                robot,
                "--goal",
                &format!("@{}", goal.display()),
                "-o",
                out_dir.to_str().unwrap(),
            ]);
            assert!(
                out.status.success(),
                "{stem} {robot}: {}",
                text(&out.stderr)
            );
            independent_parse(&out_dir.join("domain.pddl"), &out_dir.join("problem.pddl"));
        }
    }
    for example in ["gripper", "refuel"] {
        let d = root.join("examples/pddl").join(example);
        independent_parse(&d.join("domain.pddl"), &d.join("problem.pddl"));
    }
}

#[test]
fn pddl_solve_and_validate_work_on_the_exported_files_and_plans_import_for_execution() {
    let dir = temp_dir("pddl-round-trip");
    let goal = "(and (not (empty FEEDER)) (hand-empty))";
    let out = skillhost(&[
        "pddl",
        "export",
        "--world",
        "logistics",
        "--robot",
        "little-helper",
        "--goal",
        goal,
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let (d, p) = (dir.join("domain.pddl"), dir.join("problem.pddl"));
    let (d, p) = (d.to_str().unwrap(), p.to_str().unwrap());
    // Solve: IPC plan on stdout, the same optimum as the embedded planner (cost 15).
    let out = skillhost(&["pddl", "solve", d, p]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let plan = text(&out.stdout);
    let lines: Vec<&str> = plan.lines().collect();
    assert_eq!(*lines.last().unwrap(), "; cost = 15", "{plan}");
    assert!(
        lines[..lines.len() - 1]
            .iter()
            .all(|l| l.starts_with('(') && l.ends_with(')'))
    );
    let diagnostics = text(&out.stderr);
    assert!(diagnostics.contains("(optimal)"), "{diagnostics}");
    // Search speed and memory, and each better plan as it came.
    for want in ["states/s", "kept × about", "cost over time: "] {
        assert!(diagnostics.contains(want), "{want:?} not in {diagnostics}");
    }
    let plan_file = dir.join("plan.txt");
    std::fs::write(&plan_file, &plan).unwrap();
    let out = skillhost(&["pddl", "validate", d, p, plan_file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stdout));
    assert_eq!(
        text(&out.stdout).trim(),
        format!("plan valid: {} steps, cost = 15", lines.len() - 1)
    );
    // A plan missing its first step (the pick-up) fails where the box is needed, exit 1.
    let broken = dir.join("broken.txt");
    std::fs::write(&broken, lines[1..].join("\n")).unwrap();
    let out = skillhost(&["pddl", "validate", d, p, broken.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stdout).contains("preconditions do not hold: (holding box-2) is false"),
        "{}",
        text(&out.stdout)
    );
    // A malformed domain: exit 2 with file:line:column.
    let bad = dir.join("bad.pddl");
    std::fs::write(
        &bad,
        "(define (domain x)\n  (:predicates (p ?a - nowhere)))",
    )
    .unwrap();
    let out = skillhost(&["pddl", "solve", bad.to_str().unwrap(), p]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("bad.pddl:2:16: `p`: unknown type `nowhere`"),
        "{}",
        text(&out.stderr)
    );
    // The (lower-case) plan imported and executed on the simulated robot; the
    // monitor's decisions are in the event log.
    let events = dir.join("events.jsonl");
    let out = skillhost(&[
        "plan",
        "--world",
        "logistics",
        "--robot",
        "little-helper",
        "--goal",
        goal,
        "--plan",
        plan_file.to_str().unwrap(),
        "--execute",
        "--json",
        "--events",
        events.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}\n{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["succeeded"], true);
    assert_eq!(v["replans"], 0);
    assert_eq!(v["decisions"][0]["cause"], "imported plan");
    let log = std::fs::read_to_string(&events).unwrap();
    let monitor: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("\"source\":\"monitor\""))
        .collect();
    assert!(
        monitor
            .first()
            .is_some_and(|l| l.contains("plan (imported plan): 4 skills, cost 15")),
        "{log}"
    );
    assert!(
        monitor.last().is_some_and(|l| l.contains("goal reached")),
        "{log}"
    );
}

#[test]
fn skills_from_several_directories_make_one_library() {
    // A developer's own skill (count-at) next to the shipped library: `--skills` twice,
    // or a path list in SKILLHOST_SKILLS.
    let own = temp_dir("own-skills");
    std::fs::copy(plugin("count_at"), own.join("count_at.wasm")).unwrap();
    let shipped = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/skills");
    let task = own.join("count.toml");
    std::fs::write(
        &task,
        "name = \"count\"\nworld = \"logistics\"\n[[step]]\nskill = \"drive-to\"\nto = \"SHELF-2\"\n\
         [[step]]\nskill = \"count-at\"\nlocation = \"SHELF-2\"\n",
    )
    .unwrap();
    let events = own.join("e.jsonl");
    let run = |args: &[&str], env: Option<std::ffi::OsString>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_skillhost"));
        c.args([
            "run",
            task.to_str().unwrap(),
            "--events",
            events.to_str().unwrap(),
        ])
        .args(args);
        match env {
            Some(v) => c.env("SKILLHOST_SKILLS", v),
            None => c.env_remove("SKILLHOST_SKILLS"),
        };
        c.output().unwrap()
    };
    let out = run(
        &[
            "--skills",
            shipped.to_str().unwrap(),
            "--skills",
            own.to_str().unwrap(),
        ],
        None,
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("count-at"),
        "{}",
        text(&out.stdout)
    );
    let list = std::env::join_paths([&shipped, &own]).unwrap();
    let out = run(&[], Some(list));
    assert!(out.status.success(), "{}", text(&out.stderr));
    // Only one of them: the task is refused before anything runs, naming the skill.
    let out = run(&["--skills", own.to_str().unwrap()], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("no skill `drive-to`"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn world_show_prints_what_a_robot_starts_from() {
    let out = skillhost(&[
        "world",
        "show",
        "--world",
        "logistics",
        "--robot",
        "little-helper",
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    for want in [
        "WORKSTATION  workstation at (1.500, 4.600, 0.850)",
        "approach-y = 3.725",
        "holds: BOX-2, BOX-3",
        "accepts = \"full\"",
        "attached(RACK, robot)",
    ] {
        assert!(stdout.contains(want), "{want:?} in {stdout}");
    }
    // The PR2-like robot has no rack; JSON is the snapshot format.
    let out = skillhost(&["world", "show", "--world", "logistics", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ids: Vec<&str> = v["entities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap())
        .collect();
    assert!(ids.contains(&"BOX-1") && !ids.contains(&"RACK"), "{ids:?}");
    let out = skillhost(&["world", "show", "--world", "nope"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("`nope` is neither a scenario file"));
}
