//! The conformance suite: every shipped plugin's own cases pass on both robot profiles,
//! and the suite notices when a plugin does not do what its cases say.

use skillhost_conformance::{Expect, Suite, Verdict, run_case};
use skillhost_tests::{library, runtime};
use std::path::{Path, PathBuf};

fn plugin_dirs() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../plugins");
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("Cargo.toml").exists())
        .collect();
    dirs.sort();
    dirs
}

#[test]
fn every_shipped_plugin_passes_its_cases_on_both_robots() {
    let mut total = 0;
    for dir in plugin_dirs() {
        let path = dir.join("conformance.toml");
        let suite = Suite::load(&path).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        assert!(library().get(&suite.skill).is_some(), "{}", suite.skill);
        let mut negatives = 0;
        for robot in ["pr2", "little-helper"] {
            let mut ran = 0;
            for case in suite.cases.iter().filter(|c| {
                c.robots
                    .as_ref()
                    .is_none_or(|r| r.iter().any(|r| r == robot))
            }) {
                let r = run_case(runtime(), library(), &suite, case, robot);
                assert_eq!(
                    r.verdict,
                    Verdict::Pass,
                    "{} · {robot} · {}: {}",
                    suite.skill,
                    case.name,
                    r.observed
                );
                ran += 1;
                if case.expect != Expect::Success {
                    negatives += 1;
                }
            }
            assert!(ran >= 3, "{}: only {ran} cases on {robot}", suite.skill);
            total += ran;
        }
        assert!(
            negatives >= 6,
            "{}: {negatives} negative cases",
            suite.skill
        );
    }
    assert!(total >= 100, "{total} case runs");
}

fn suite(text: &str) -> Suite {
    Suite::parse(text, Path::new("test.conformance.toml")).unwrap()
}

#[test]
fn a_case_that_expects_what_the_skill_does_not_do_fails() {
    let s = suite(
        r#"skill = "pick-up"
[[case]]
name = "claims a box out of reach can be picked"
scenario = "logistics"
call = { object = "BOX-1" }
expect = "success"

[[case]]
name = "right kind of failure, wrong reason"
scenario = "logistics"
call = { object = "BOX-1" }
expect = "precondition"
reason = "gripper empty"

[[case]]
name = "claims the box is held afterwards"
scenario = "logistics"
call = { object = "BOX-3" }
expect = "success"
held = "BOX-2"

[[case]]
name = "set-up that cannot run"
scenario = "logistics"
setup = [{ skill = "place-at", object = "BOX-2", to = "SHELF-1" }]
call = { object = "BOX-3" }
expect = "success"
"#,
    );
    let verdicts: Vec<Verdict> = s
        .cases
        .iter()
        .map(|c| run_case(runtime(), library(), &s, c, "pr2").verdict)
        .collect();
    assert!(
        matches!(&verdicts[0], Verdict::Fail(w) if w.contains("expected success, got precondition")),
        "{:?}",
        verdicts[0]
    );
    assert!(
        matches!(&verdicts[1], Verdict::Fail(w) if w.contains("without \"gripper empty\"")),
        "{:?}",
        verdicts[1]
    );
    assert!(
        matches!(&verdicts[2], Verdict::Fail(w) if w.contains("not holding `BOX-2`")),
        "{:?}",
        verdicts[2]
    );
    assert!(
        matches!(&verdicts[3], Verdict::Error(w) if w.contains("set-up failed at step 1")),
        "{:?}",
        verdicts[3]
    );
}

#[test]
fn added_removed_attribute_and_relation_checks_fail_when_the_model_disagrees() {
    let s = suite(
        r#"skill = "pick-up"
[[case]]
name = "claims a box was added and another removed"
scenario = "logistics"
call = { object = "BOX-3" }
expect = "success"
added = ["BOX-3"]
removed = ["BOX-9"]

[[case]]
name = "claims a value and relations"
scenario = "logistics"
call = { object = "BOX-3" }
expect = "success"
attributes = { "BOX-3.full" = false, "BOX-2.colour" = "red" }
relations = ["holding(robot, BOX-2)"]
no-relations = ["holding(robot, BOX-3)"]
"#,
    );
    let verdict = |i: usize| run_case(runtime(), library(), &s, &s.cases[i], "pr2").verdict;
    let Verdict::Fail(w) = verdict(0) else {
        panic!("{:?}", verdict(0))
    };
    assert!(w.contains("`BOX-3` was there before the call"), "{w}");
    assert!(w.contains("`BOX-9` was not there before the call"), "{w}");
    let Verdict::Fail(w) = verdict(1) else {
        panic!("{:?}", verdict(1))
    };
    for want in [
        "BOX-3.full = true, not false",
        "BOX-2 has no `colour`",
        "holding(robot, BOX-2) does not hold",
        "holding(robot, BOX-3) holds",
    ] {
        assert!(w.contains(want), "{want:?} in {w}");
    }
    let err = Suite::parse(
        "skill = \"pick-up\"\n[[case]]\nname = \"x\"\nscenario = \"logistics\"\ncall = { object = \"BOX-3\" }\nexpect = \"success\"\nrelations = [\"holding robot\"]\n",
        Path::new("c.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("write it as name(subject, object)"), "{err}");
}

#[test]
fn malformed_conformance_files_name_the_file_line_and_case() {
    let err = |text: &str| {
        Suite::parse(text, Path::new("c.toml"))
            .unwrap_err()
            .to_string()
    };
    let e = err(
        "skill = \"pick-up\"\n\n[[case]]\nname = \"x\"\nscenario = \"logistics\"\ncall = {}\nexpect = \"works\"",
    );
    assert!(
        e.contains("c.toml:3")
            && e.contains("case `x`")
            && e.contains("unknown expectation `works`"),
        "{e}"
    );
    let e = err(
        "skill = \"pick-up\"\n[[case]]\nname = \"y\"\nscenario = \"logistics\"\ncall = {}\nexpect = \"precondition\"",
    );
    assert!(e.contains("needs `reason`"), "{e}");
    let e = err(
        "skill = \"pick-up\"\n[[case]]\nname = \"z\"\nscenario = \"logistics\"\ncall = { skill = \"drive-to\" }\nexpect = \"success\"",
    );
    assert!(e.contains("takes no `skill`"), "{e}");
    let e = err("skill = \"pick-up\"\n");
    assert!(e.contains("c.toml") && e.contains("case"), "{e}");
}
