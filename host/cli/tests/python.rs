//! Skills in Python: the shipped Python skill (plugins/python/survey-at, built by
//! componentize-py in `cargo xtask build-plugins`) passes its conformance cases on both
//! robots through the same WIT contract as the Rust skills, and `skillhost new --lang
//! python` writes a project that builds and passes its own.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn skillhost(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("runs")
}

/// componentize-py as `cargo xtask build-plugins` installs it.
fn componentize_py() -> PathBuf {
    let exe = root().join("target/python/bin/componentize-py");
    assert!(
        exe.exists(),
        "{} is missing: run `cargo xtask build-plugins` (it installs componentize-py there)",
        exe.display()
    );
    exe
}

#[test]
fn the_shipped_python_skill_passes_its_conformance_cases_on_both_robots() {
    let wasm = root().join("target/python-skills/survey-at.wasm");
    assert!(
        wasm.exists(),
        "{} is missing: run `cargo xtask build-plugins`",
        wasm.display()
    );
    let cases = root().join("plugins/python/survey-at/conformance.toml");
    let out = skillhost(
        &[
            "conformance",
            wasm.to_str().unwrap(),
            "--cases",
            cases.to_str().unwrap(),
        ],
        &root(),
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    assert!(stdout.contains("8 of 8 cases passed"), "{stdout}");
    // The forgotten box and the kept ones, on both robots.
    for robot in ["pr2", "little-helper"] {
        assert!(
            stdout.lines().any(|l| l.contains(robot)
                && l.contains("1 items seen at WORKSTATION; 0 not in view (kept); 1 gone")),
            "{stdout}"
        );
    }
}

#[test]
fn a_python_template_project_builds_with_componentize_py_and_passes_its_cases() {
    let dir = std::env::temp_dir().join(format!("skillhost-new-python-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = skillhost(&["new", "tally-py", "--lang", "python"], &dir);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let project = dir.join("tally-py");
    let app = std::fs::read_to_string(project.join("app.py")).unwrap();
    assert!(
        app.contains("class TallyPy:") && app.contains("Skill = export(TallyPy)"),
        "{app}"
    );
    let run = Command::new("sh")
        .arg("test.sh")
        .current_dir(&project)
        .env("SKILLHOST", env!("CARGO_BIN_EXE_skillhost"))
        .env("COMPONENTIZE_PY", componentize_py())
        .output()
        .unwrap();
    let stdout = text(&run.stdout);
    assert!(run.status.success(), "{stdout}\n{}", text(&run.stderr));
    assert!(stdout.contains("8 of 8 cases passed"), "{stdout}");
    // Only the kind the Python SDK has the procedures for.
    let out = skillhost(
        &[
            "new",
            "grab-py",
            "--lang",
            "python",
            "--kind",
            "manipulation",
        ],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("sensing template only"),
        "{}",
        text(&out.stderr)
    );
    assert!(!dir.join("grab-py").exists());
}
