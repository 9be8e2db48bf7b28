//! The developer loop: `skillhost serve --watch DIR` loads every `.wasm` that appears or
//! changes in DIR as a new version and activates it. A rebuild that kept its version
//! number is loaded as a development build of it (`0.1.0+dev.1`, `+dev.2`, ...), so the
//! loop needs no version bumps; what does not validate is reported and changes nothing.

use crate::Host;
use crate::events::Event;
use skillhost_registry::LoadOptions;
use skillhost_runtime::ImportPolicy;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, SystemTime};

/// How often the directory is looked at.
const POLL: Duration = Duration::from_millis(250);

/// The `.wasm` files of `dir` with (modified, size).
fn scan(dir: &Path) -> BTreeMap<PathBuf, (SystemTime, u64)> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return BTreeMap::new();
    };
    entries
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "wasm"))
        .filter_map(|p| {
            let m = std::fs::metadata(&p).ok()?;
            Some((p, (m.modified().ok()?, m.len())))
        })
        .collect()
}

/// Loads `path` into `host` as described in the module docs; one line saying what
/// happened.
fn load(host: &Host, path: &Path, builds: &mut BTreeMap<String, u64>) -> String {
    let file = path.display();
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => return format!("watch: cannot read {file}: {e}"),
    };
    let signature = std::fs::read_to_string(skillhost_signing::signature_path(path)).ok();
    if let Err(e) = host.check_signature(&bytes, signature.as_deref()) {
        return format!("watch: rejected {file}: {}", e.message);
    }
    if let Err(e) = host.keep_component(&bytes) {
        return format!("watch: cannot keep {file}: {}", e.message);
    }
    let result = host
        .registry
        .compile(&host.rt, &bytes, &ImportPolicy::default())
        .and_then(|(skill, _)| {
            let mut version = skill.version().clone();
            if host.registry.has(skill.name(), &version) {
                let n = builds.entry(skill.name().to_string()).or_default();
                *n += 1;
                version.build =
                    semver::BuildMetadata::new(&format!("dev.{n}")).expect("a valid build tag");
            }
            // With a conformance gate, activation waits for it (below).
            let gated = host.gate.is_some();
            let opts = LoadOptions {
                activate: !gated,
                allow_downgrade: true,
                no_auto_activate: gated,
            };
            host.registry.add_as(skill, version, opts)
        });
    match result {
        Ok(l) => {
            if let Err(e) = host.registry_changed(Event::Loaded {
                skill: l.skill.clone(),
                version: l.version.clone(),
                active: l.active,
            }) {
                return format!("watch: loaded {} {} but {}", l.skill, l.version, e.message);
            }
            if !l.active {
                let v = semver::Version::parse(&l.version).expect("the registry's own version");
                if let Err(e) = host.activate_checked(&l.skill, &v) {
                    return format!(
                        "watch: loaded {} {} from {file}, not activated: {}",
                        l.skill, l.version, e.message
                    );
                }
            }
            format!(
                "watch: loaded {} {} from {file} (active)",
                l.skill, l.version
            )
        }
        Err(e) => {
            host.events.send(Event::Rejected {
                reason: e.to_string(),
            });
            format!("watch: rejected {file}: {e}")
        }
    }
}

/// Watches `dir` on a thread of its own, passing each result line to `report`.
pub fn watch(host: Arc<Host>, dir: PathBuf, report: impl Fn(&str) + Send + 'static) {
    std::thread::Builder::new()
        .name("skillhost-watch".into())
        .spawn(move || {
            let mut seen: BTreeMap<PathBuf, (SystemTime, u64)> = BTreeMap::new();
            let mut builds = BTreeMap::new();
            loop {
                for (path, stamp) in scan(&dir) {
                    if seen.get(&path) != Some(&stamp) {
                        // A file still being written changes again: wait for it to settle.
                        std::thread::sleep(POLL);
                        if scan(&dir).get(&path) != Some(&stamp) {
                            continue;
                        }
                        report(&load(&host, &path, &mut builds));
                        seen.insert(path, stamp);
                    }
                }
                std::thread::sleep(POLL);
            }
        })
        .expect("a thread for --watch");
}
