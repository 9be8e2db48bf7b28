//! The developer loop: `skillhost serve --watch DIR` loads every `.wasm` that appears or
//! changes in DIR as a new version and activates it. A rebuild that kept its version
//! number is loaded as a development build of it (`0.1.0+dev.1`, `+dev.2`, ...), so the
//! loop needs no version bumps; what does not validate is reported and changes nothing.

use crate::Host;
use crate::{Activation, Check, Install};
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
    let req = Install {
        signature: signature.as_deref(),
        activation: Activation::Now(Check::Gate),
        allow_downgrade: true,
        dev_build: true,
        expect: None,
    };
    match host.install(&bytes, req) {
        Ok(i) => format!(
            "watch: loaded {} {} from {file} (active)",
            i.loaded.skill, i.loaded.version
        ),
        Err(e) if e.code == "conformance-failed" => {
            format!("watch: {file} not activated: {}", e.message)
        }
        Err(e) => format!("watch: rejected {file}: {}", e.message),
    }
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
