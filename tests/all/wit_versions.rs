//! The WIT contract's compatibility: released versions are frozen in
//! `wit/released/VERSION/`, and a component built against each one loads and runs on
//! this host unchanged.

use skillhost_runtime::{ImportPolicy, Interface, Outcome, PACKAGE_VERSION, cache::digest};
use skillhost_tests::{runtime, skill, test_context};
use skillhost_world::Value;
use std::path::PathBuf;

fn released(version: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../wit/released/{version}"))
}

/// Every `.wit` file of a released version, name and text, in name order, digested.
fn digest_of(version: &str) -> String {
    let mut files: Vec<PathBuf> = std::fs::read_dir(released(version))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "wit"))
        .collect();
    files.sort();
    let mut all = Vec::new();
    for f in files {
        all.extend(f.file_name().unwrap().as_encoded_bytes());
        all.push(0);
        all.extend(std::fs::read(&f).unwrap());
        all.push(0);
    }
    digest(&all)
}

#[test]
fn released_wit_versions_are_frozen() {
    // Changing a released version breaks every component built against it: add to the
    // current wit/ and release a new version instead (docs/wit-versions.md).
    assert_eq!(
        digest_of("0.1.0"),
        "7e86eb51723279b86f095f8f7eea894857976c9244bdbcced4efe0ee2c5eed4a",
        "wit/released/0.1.0 changed"
    );
    assert_eq!(
        digest_of("0.1.1"),
        "b3e67c1b759d380b580400f8fe2e8f8df6e0746b081f5ecbb4fce7d25c80cc67",
        "wit/released/0.1.1 changed"
    );
}

#[test]
fn a_component_built_against_wit_0_1_0_loads_and_runs_unchanged() {
    let frozen = skill("wit_0_1_0");
    assert_eq!(frozen.wit_version(), "0.1.0");
    assert!(
        frozen
            .imports()
            .iter()
            .any(|i| matches!(i, skillhost_runtime::Import::Host { interface } if *interface == Interface::Perception)),
        "{:?}",
        frozen.imports()
    );
    let (ctx, _) = test_context();
    let run = runtime().execute(&frozen, &ctx, &[]).unwrap();
    assert!(run.outcome.succeeded(), "{:?}", run.outcome);
    let Outcome::Succeeded { values, .. } = &run.outcome else {
        unreachable!()
    };
    let detected = values.iter().find(|(n, _)| n == "detected");
    assert!(
        matches!(detected, Some((_, Value::Int(n))) if *n >= 1),
        "{values:?}"
    );
    // The shipped skills are built against the current version.
    assert_eq!(skill("pick_up").wit_version(), PACKAGE_VERSION);
}

#[test]
fn a_component_built_against_wit_0_1_1_loads_and_runs_unchanged() {
    // Its `observe` import is `perception@0.1.1`; the host serves it with its own.
    let frozen = skill("wit_0_1_1");
    assert_eq!(frozen.wit_version(), "0.1.1");
    let (ctx, _) = test_context();
    let run = runtime().execute(&frozen, &ctx, &[]).unwrap();
    let Outcome::Succeeded { values, .. } = &run.outcome else {
        panic!("{}", run.outcome)
    };
    let value = |name: &str| values.iter().find(|(n, _)| n == name).map(|(_, v)| v);
    assert!(
        matches!(value("detected"), Some(Value::Int(n)) if *n >= 1),
        "{values:?}"
    );
    assert_eq!(
        value("coverage"),
        Some(&Value::Number(1.0)),
        "no region asked"
    );
}

#[test]
fn a_component_built_against_a_newer_or_other_line_is_refused_with_the_versions() {
    // The frozen component with its version strings rewritten to 0.1.9 (same length):
    // newer than this host.
    let bytes = std::fs::read(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../target/wasm32-wasip2/guest/wit_0_1_0.wasm"),
    )
    .unwrap();
    let newer = replace_all(&bytes, b"skillhost:skill/", b"@0.1.0", b"@0.1.9");
    let err = runtime()
        .load(&newer, &ImportPolicy::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("built against skillhost:skill@0.1.9"), "{err}");
}

/// `bytes` with every `suffix_from` that follows a `prefix…` name replaced by
/// `suffix_to` (the same length, so the binary stays well formed).
fn replace_all(bytes: &[u8], prefix: &[u8], from: &[u8], to: &[u8]) -> Vec<u8> {
    assert_eq!(from.len(), to.len());
    let mut out = bytes.to_vec();
    let mut i = 0;
    while let Some(p) = out[i..].windows(prefix.len()).position(|w| w == prefix) {
        let start = i + p;
        // The interface name runs to the '@'.
        let Some(at) = out[start..].iter().take(64).position(|&b| b == b'@') else {
            i = start + 1;
            continue;
        };
        let v = start + at;
        if out[v..].starts_with(from) {
            out[v..v + from.len()].copy_from_slice(to);
        }
        i = start + 1;
    }
    out
}

#[test]
fn the_sdk_is_versioned_with_the_wit_package_it_binds() {
    let manifest =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../sdk/Cargo.toml")).unwrap();
    let version = manifest
        .lines()
        .find_map(|l| l.strip_prefix("version = \""))
        .and_then(|v| v.strip_suffix('"'))
        .expect("a version line in sdk/Cargo.toml");
    assert_eq!(version, skillhost_runtime::PACKAGE_VERSION);
    // The package carries the contract it binds (wit/ is a link to the repository's).
    for file in ["wit/skill.wit", "wit/worlds.wit", "README.md"] {
        assert!(
            std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../sdk"))
                .join(file)
                .exists(),
            "sdk/{file}"
        );
    }
}
