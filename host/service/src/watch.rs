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

/// When a file last changed, and its size.
type Stamp = (SystemTime, u64);

fn stamp(p: &Path) -> Option<Stamp> {
    let m = std::fs::metadata(p).ok()?;
    Some((m.modified().ok()?, m.len()))
}

/// The `.wasm` files of `dir` with their stamp and their signature file's (a signature
/// written after its component counts as a change).
fn scan(dir: &Path) -> BTreeMap<PathBuf, (Stamp, Option<Stamp>)> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return BTreeMap::new();
    };
    entries
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "wasm"))
        .filter_map(|p| {
            let wasm = stamp(&p)?;
            let sig = stamp(&skillhost_signing::signature_path(&p));
            Some((p, (wasm, sig)))
        })
        .collect()
}

/// Loads `path` into `host` as described in the module docs; one line saying what
/// happened.
fn load(host: &Host, path: &Path) -> String {
    let file = path.display();
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => return format!("watch: cannot read {file}: {e}"),
    };
    // Already loaded (e.g. restored from the state directory): nothing to do.
    let digest = skillhost_runtime::cache::digest(&bytes);
    for s in host.registry.record().skills {
        if let Some(v) = s.versions.iter().find(|v| v.digest == digest) {
            return format!(
                "watch: {file} is loaded already as {} {}",
                s.name, v.version
            );
        }
    }
    let signature = std::fs::read_to_string(skillhost_signing::signature_path(path)).ok();
    if let Err(e) = host.check_signature(&bytes, signature.as_deref()) {
        return format!("watch: rejected {file}: {}", e.message);
    }
    if let Err(e) = host.keep_component(&bytes, signature.as_deref()) {
        return format!("watch: cannot keep {file}: {}", e.message);
    }
    let result = host
        .registry
        .compile(&host.rt, &bytes, &ImportPolicy::default())
        .and_then(|(skill, _)| {
            let mut version = skill.version().clone();
            if host.registry.has(skill.name(), &version) {
                // The next development build number after those registered (restored
                // ones included).
                let n = next_dev_build(host, skill.name(), &version);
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

/// 1 + the highest `N` of the registered `VERSION+dev.N` builds of `skill`.
fn next_dev_build(host: &Host, skill: &str, version: &semver::Version) -> u64 {
    let base = semver::Version {
        build: semver::BuildMetadata::EMPTY,
        ..version.clone()
    };
    host.registry
        .list()
        .into_iter()
        .filter(|s| s.name == skill)
        .flat_map(|s| s.versions)
        .filter_map(|v| semver::Version::parse(&v.version).ok())
        .filter(|v| {
            v.major == base.major
                && v.minor == base.minor
                && v.patch == base.patch
                && v.pre == base.pre
        })
        .filter_map(|v| v.build.as_str().strip_prefix("dev.")?.parse::<u64>().ok())
        .max()
        .unwrap_or(0)
        + 1
}

/// Watches `dir` on a thread of its own, passing each result line to `report`.
pub fn watch(host: Arc<Host>, dir: PathBuf, report: impl Fn(&str) + Send + 'static) {
    std::thread::Builder::new()
        .name("skillhost-watch".into())
        .spawn(move || {
            let mut seen = BTreeMap::new();
            loop {
                for (path, stamp) in scan(&dir) {
                    if seen.get(&path) != Some(&stamp) {
                        // A file still being written changes again: wait for it to settle.
                        std::thread::sleep(POLL);
                        if scan(&dir).get(&path) != Some(&stamp) {
                            continue;
                        }
                        report(&load(&host, &path));
                        seen.insert(path, stamp);
                    }
                }
                std::thread::sleep(POLL);
            }
        })
        .expect("a thread for --watch");
}
