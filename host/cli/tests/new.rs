//! `skillhost new`: each kind of template project, generated in a temporary directory
//! outside the workspace, builds with plain cargo for wasm32-wasip2 and passes its own
//! conformance cases on both simulated robots through its `test.sh`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn skillhost(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A fresh directory outside the workspace.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("skillhost-new-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// One target directory for all template builds (and all runs of this test), so the
/// SDK and its dependencies compile once.
fn shared_target() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/template-projects")
}

#[test]
fn every_kind_of_template_builds_outside_the_workspace_and_passes_its_conformance_cases() {
    let root = scratch("kinds");
    for (kind, name, cases) in [
        ("manipulation", "fetch-tray", 5),
        ("mobile", "roam-to", 5),
        ("sensing", "tally-at", 4),
    ] {
        let out = skillhost(&["new", name, "--kind", kind], &root);
        assert!(out.status.success(), "{kind}: {}", text(&out.stderr));
        let project = root.join(name);
        for file in [
            "Cargo.toml",
            "README.md",
            "src/lib.rs",
            "conformance.toml",
            "scenario.toml",
            "test.sh",
        ] {
            assert!(project.join(file).exists(), "{kind}: no {file}");
        }
        let manifest = std::fs::read_to_string(project.join("Cargo.toml")).unwrap();
        assert!(manifest.contains("\n[workspace]\n"), "{manifest}");
        assert!(
            manifest.contains("skillhost-sdk = { version = \"0.1.2\", path = "),
            "{manifest}"
        );
        let run = Command::new("sh")
            .arg("test.sh")
            .current_dir(&project)
            .env("SKILLHOST", env!("CARGO_BIN_EXE_skillhost"))
            .env("CARGO_TARGET_DIR", shared_target())
            .output()
            .expect("sh runs");
        let stdout = text(&run.stdout);
        assert!(
            run.status.success(),
            "{kind}: test.sh failed\n{stdout}\n{}",
            text(&run.stderr)
        );
        let want = format!("{} of {} cases passed", 2 * cases, 2 * cases);
        assert!(stdout.contains(&want), "{kind}: {want:?} not in\n{stdout}");
        assert!(!stdout.contains("FAIL"), "{stdout}");
        // The component is the project's own, named for it.
        assert!(
            shared_target()
                .join(format!(
                    "wasm32-wasip2/release/{}.wasm",
                    name.replace('-', "_")
                ))
                .exists()
        );
    }
}

#[test]
fn a_bad_name_an_existing_directory_or_a_missing_sdk_is_refused_and_nothing_is_written() {
    let root = scratch("refused");
    let out = skillhost(&["new", "Fetch_Tray"], &root);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("is not a skill name"),
        "{}",
        text(&out.stderr)
    );
    std::fs::create_dir_all(root.join("taken")).unwrap();
    let out = skillhost(&["new", "taken"], &root);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("exists already"),
        "{}",
        text(&out.stderr)
    );
    let out = skillhost(&["new", "lost", "--sdk", "/nonexistent/sdk"], &root);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("--sdk /nonexistent/sdk"),
        "{}",
        text(&out.stderr)
    );
    assert!(!root.join("lost").exists() && !root.join("Fetch_Tray").exists());
}
