//! Compiled components cached on local disk, keyed by the component's content hash
//! (SHA-256) and the engine's compatibility hash (wasmtime version, target, settings),
//! so restarting a host or loading a known component again skips compilation.
//!
//! Only files this cache wrote are ever deserialized: they are named by the hash of
//! the `.wasm` they were compiled from and written atomically (temp file + rename) into
//! a directory created with owner-only permissions. Whoever can write that directory
//! can run code in the host — keep it private, like the host's binary.

use crate::error::LoadError;
use sha2::{Digest, Sha256};
use std::fmt::Write as _;
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use wasmtime::component::Component;

/// The SHA-256 of `bytes`, in lower-case hex: a component's identity in the cache and
/// in the state database.
pub fn digest(bytes: &[u8]) -> String {
    let mut hex = String::with_capacity(64);
    for b in Sha256::digest(bytes) {
        let _ = write!(hex, "{b:02x}");
    }
    hex
}

/// Most bytes of compiled code a cache keeps (the oldest files go first): a host that
/// is sent many different components does not fill its disk.
pub const MAX_CACHE_BYTES: u64 = 512 << 20;

/// A directory of compiled components.
#[derive(Debug, Clone)]
pub struct CompileCache {
    dir: PathBuf,
}

impl CompileCache {
    /// A cache in `dir` (created, owner-only, if missing).
    pub fn open(dir: &Path) -> Result<CompileCache, LoadError> {
        std::fs::create_dir_all(dir).map_err(|source| LoadError::Io {
            path: dir.display().to_string(),
            source,
        })?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt as _;
            let _ = std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o700));
        }
        Ok(CompileCache {
            dir: dir.to_path_buf(),
        })
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The cache file for `bytes` on `engine`.
    pub fn path(&self, engine: &wasmtime::Engine, bytes: &[u8]) -> PathBuf {
        // SHA-256 rather than std's `DefaultHasher`, whose output may change with the
        // toolchain: the same engine settings keep the same file name.
        let mut h = Sha256Hasher(Sha256::default());
        engine.precompile_compatibility_hash().hash(&mut h);
        let mut engine = String::with_capacity(16);
        for b in h.0.finalize().iter().take(8) {
            let _ = write!(engine, "{b:02x}");
        }
        let name = digest(bytes);
        self.dir.join(format!("{name}-{engine}.cwasm"))
    }

    /// The compiled component for `bytes` from the cache, if it has it.
    pub(crate) fn get(&self, engine: &wasmtime::Engine, bytes: &[u8]) -> Option<Component> {
        let path = self.path(engine, bytes);
        if path.exists() {
            deserialize(engine, &path).ok()
        } else {
            None
        }
    }

    /// Stores the compiled `component` of `bytes`. Called only once the component
    /// passed every check the runtime makes (a host that refuses it later, for its
    /// version or its conformance, calls [`CompileCache::forget`]). A cache file that
    /// did not load is replaced. The oldest files go when the cache passes
    /// [`MAX_CACHE_BYTES`].
    pub(crate) fn put(&self, engine: &wasmtime::Engine, bytes: &[u8], component: &Component) {
        let path = self.path(engine, bytes);
        // A cache that cannot be written only costs the next load its compilation.
        if let Ok(compiled) = component.serialize() {
            let tmp = path.with_extension(format!("tmp{}", std::process::id()));
            if std::fs::write(&tmp, compiled).is_ok() && std::fs::rename(&tmp, &path).is_err() {
                let _ = std::fs::remove_file(&tmp);
            }
        }
        self.prune(MAX_CACHE_BYTES);
    }

    /// Removes the compiled `bytes` (a component the host refused after compiling it).
    pub fn forget(&self, engine: &wasmtime::Engine, bytes: &[u8]) {
        let _ = std::fs::remove_file(self.path(engine, bytes));
    }

    /// Removes the least recently written cache files until the rest hold at most
    /// `max` bytes.
    pub fn prune(&self, max: u64) {
        let Ok(dir) = std::fs::read_dir(&self.dir) else {
            return;
        };
        let mut files: Vec<(std::time::SystemTime, u64, PathBuf)> = dir
            .flatten()
            .filter(|e| e.path().extension().is_some_and(|x| x == "cwasm"))
            .filter_map(|e| {
                let m = e.metadata().ok()?;
                Some((m.modified().ok()?, m.len(), e.path()))
            })
            .collect();
        let mut total: u64 = files.iter().map(|f| f.1).sum();
        files.sort();
        for (_, len, path) in files {
            if total <= max {
                break;
            }
            if std::fs::remove_file(&path).is_ok() {
                total -= len;
            }
        }
    }
}

#[allow(
    unsafe_code,
    reason = "wasmtime requires it to load precompiled code; the file is one this cache wrote, named by the hash of its source (see the module docs)"
)]
fn deserialize(engine: &wasmtime::Engine, path: &Path) -> wasmtime::Result<Component> {
    // SAFETY: `path` is in the cache directory and named by the content hash of the
    // component it was compiled from and by this engine's compatibility hash; only
    // `CompileCache::put` writes such files (atomically).
    unsafe { Component::deserialize_file(engine, path) }
}

/// Feeds what a [`Hash`] writes into SHA-256 (the engine's compatibility hash is only
/// available as `impl Hash`).
struct Sha256Hasher(Sha256);

impl Hasher for Sha256Hasher {
    fn write(&mut self, bytes: &[u8]) {
        self.0.update(bytes);
    }

    /// Not used: the digest is read from the inner hasher.
    fn finish(&self) -> u64 {
        0
    }
}
