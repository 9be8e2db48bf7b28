//! The skill acts of a running host (`skillhost_service::Host`): every path a component
//! takes into a host — an upload, the `--watch` loop, the start-up library, a fleet
//! target — goes through `Host::install`, so a skill's import policy holds on each.
//! (The HTTP route and the fleet agent are exercised against a real `serve` in the
//! CLI's tests; here each path's entry point is called as those callers call it.)

use parking_lot::Mutex;
use skillhost_runtime::{Interface, Runtime, RuntimeConfig};
use skillhost_service::{Activation, Check, Host, HostOptions, Install};
use skillhost_tests::{plugin, plugin_bytes, sim_cell};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A host on the PR2-like robot in the logistics cell, no skills, no state directory.
fn host() -> Arc<Host> {
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    let rt = Arc::new(Runtime::new(RuntimeConfig::default()).expect("a runtime"));
    Host::new(rt, ctx, "pr2", "logistics", HostOptions::default())
        .expect("a host")
        .0
}

#[test]
fn a_skills_import_policy_holds_on_every_path_into_the_host() {
    let host = host();
    // `versioned` imports `robot`; its skill may now import `log` only.
    host.set_imports("versioned", vec![Interface::Log]).unwrap();
    let bytes = plugin_bytes("versioned_v1");
    let refused = |message: &str| message.contains("imports `robot`");

    // An upload (`POST /skills`), and a fleet target (the agent's request).
    let e = host.install(&bytes, Install::default()).unwrap_err();
    assert!(refused(&e.message), "{e:?}");
    let version = semver::Version::new(1, 0, 0);
    let fleet = Install {
        activation: Activation::Now(Check::Skip),
        allow_downgrade: true,
        expect: Some(("versioned", &version)),
        ..Install::default()
    };
    let e = host.install(&bytes, fleet).unwrap_err();
    assert!(refused(&e.message), "{e:?}");

    // The start-up library.
    let lines = host.install_library(&[("versioned_v1.wasm".into(), bytes.clone(), None)]);
    assert!(
        lines.len() == 1 && lines[0].starts_with("skipped versioned_v1.wasm") && refused(&lines[0]),
        "{lines:?}"
    );

    // The `--watch` loop.
    let dir = std::env::temp_dir().join(format!("skillhost-acts-watch-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(plugin("versioned_v1"), dir.join("versioned.wasm")).unwrap();
    let reported = Arc::new(Mutex::new(Vec::<String>::new()));
    let sink = reported.clone();
    skillhost_service::watch(host.clone(), dir.clone(), move |line| {
        sink.lock().push(line.to_string())
    });
    let start = Instant::now();
    while reported.lock().is_empty() && start.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(50));
    }
    let lines = reported.lock().clone();
    assert!(
        lines.len() == 1 && lines[0].starts_with("watch: rejected") && refused(&lines[0]),
        "{lines:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);

    // Nothing was added on any path; without the policy the same bytes install.
    assert!(host.active_skills().is_empty());
    host.set_imports("versioned", Interface::ALL.to_vec())
        .unwrap();
    let installed = host.install(&bytes, Install::default()).unwrap();
    assert_eq!(
        (installed.loaded.skill.as_str(), installed.loaded.active),
        ("versioned", true)
    );
}

#[test]
fn a_fleet_target_must_be_the_skill_and_version_it_names() {
    let host = host();
    let bytes = plugin_bytes("versioned_v1");
    let other = semver::Version::new(2, 0, 0);
    let e = host
        .install(
            &bytes,
            Install {
                activation: Activation::Now(Check::Gate),
                expect: Some(("versioned", &other)),
                ..Install::default()
            },
        )
        .unwrap_err();
    assert!(
        e.message
            .contains("is versioned 1.0.0, not versioned 2.0.0"),
        "{e:?}"
    );
    assert!(!host.has_version("versioned", &semver::Version::new(1, 0, 0)));
}
