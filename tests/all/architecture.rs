//! ARCHITECTURE.md is the map newcomers read first: its crate table must be the
//! workspace as `cargo metadata` sees it — every crate, its folder, and the crates of
//! the workspace it depends on — and its folder map must name every crate's folder.

use std::collections::BTreeMap;
use std::process::Command;

/// One crate as a row of the table: its folder and its workspace dependencies.
type Row = (String, Vec<String>);

fn root() -> std::path::PathBuf {
    std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .canonicalize()
        .unwrap()
}

/// Every `skillhost-*` crate of the workspace, as `cargo metadata` describes it.
fn workspace() -> BTreeMap<String, Row> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(root())
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let root = root();
    let mut crates = BTreeMap::new();
    for p in meta["packages"].as_array().unwrap() {
        let name = p["name"].as_str().unwrap();
        if !name.starts_with("skillhost-") {
            continue;
        }
        let manifest = std::path::Path::new(p["manifest_path"].as_str().unwrap());
        let folder = manifest
            .parent()
            .unwrap()
            .strip_prefix(&root)
            .unwrap()
            .display()
            .to_string();
        let mut deps: Vec<String> = p["dependencies"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|d| d["kind"].is_null())
            .filter_map(|d| d["name"].as_str()?.strip_prefix("skillhost-"))
            .map(str::to_string)
            .collect();
        deps.sort();
        deps.dedup();
        crates.insert(name.to_string(), (folder, deps));
    }
    crates
}

/// The rows of ARCHITECTURE.md's table `| crate | folder | depends on |`.
fn table(doc: &str) -> BTreeMap<String, Row> {
    doc.lines()
        .filter(|l| l.starts_with("| skillhost-"))
        .map(|l| {
            let cells: Vec<&str> = l.trim_matches('|').split('|').map(str::trim).collect();
            assert_eq!(cells.len(), 3, "a row has crate, folder, dependencies: {l}");
            let mut deps: Vec<String> = match cells[2] {
                "—" => Vec::new(),
                list => list.split(',').map(|d| d.trim().to_string()).collect(),
            };
            deps.sort();
            (cells[0].to_string(), (cells[1].to_string(), deps))
        })
        .collect()
}

#[test]
fn the_architecture_map_is_the_workspace_cargo_metadata_describes() {
    let doc = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let (documented, actual) = (table(&doc), workspace());
    assert!(actual.len() >= 15, "cargo metadata saw {actual:?}");
    for (name, row) in &actual {
        assert_eq!(
            documented.get(name),
            Some(row),
            "ARCHITECTURE.md's table has {name} wrong: cargo metadata says folder {} depends on {}",
            row.0,
            row.1.join(", ")
        );
    }
    for name in documented.keys() {
        assert!(
            actual.contains_key(name),
            "ARCHITECTURE.md lists {name}, which is not in the workspace"
        );
    }
    // The folder map (the first code block) names every crate's folder.
    let map = doc.split("```").nth(1).expect("a folder map");
    for (name, (folder, _)) in &actual {
        assert!(
            map.lines().any(|l| l.starts_with(&format!("{folder}/"))),
            "ARCHITECTURE.md's folder map has no line for {folder}/ ({name})"
        );
    }
}
