//! The skill registry of a running host (docs/registry.md).
//!
//! Each skill (by name) has any number of loaded versions (the descriptor's semver) and
//! at most one *active* one. Every change is all-or-nothing under one lock:
//!
//! - [`Registry::load`] validates the component (through the runtime: component, world,
//!   imports against the policy, descriptor) before anything changes, and refuses a
//!   version that is loaded already or, unless allowed, older than the newest;
//! - [`Registry::activate`] and [`Registry::rollback`] switch the active version
//!   atomically. An execution *pins* a version when it starts ([`Registry::pin`]) and
//!   runs on it to the end; every pin after the switch gets the new version; so no
//!   execution ever mixes versions. Each switch advances the registry's
//!   [`generation`](Pinned::generation), which pins report;
//! - [`Registry::unload`] removes a version only when it is not active and no pin holds
//!   it.

#![deny(missing_docs)]

mod error;
mod snapshot;

pub use error::RegistryError;
pub use snapshot::{NotRestored, RegistryRecord, SkillRecord, VersionRecord};

use parking_lot::RwLock;
use semver::Version;
use serde::Serialize;
use skillhost_runtime::{CompileCache, ImportPolicy, Runtime, Skill};
use std::collections::BTreeMap;
use std::sync::Arc;

/// How [`Registry::load`] treats a new version.
#[derive(Debug, Clone, Copy, Default)]
pub struct LoadOptions {
    /// Make it the active version at once (a first version always becomes active).
    pub activate: bool,
    /// Accept a version older than the newest loaded.
    pub allow_downgrade: bool,
    /// Do not make a first version active by itself (a gate decides).
    pub no_auto_activate: bool,
}

/// What a load did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Loaded {
    /// The skill.
    pub skill: String,
    /// Its new version.
    pub version: String,
    /// Whether it is active now.
    pub active: bool,
    /// The registry's generation after the load.
    pub generation: u64,
    /// Whether compilation was skipped (the compile cache had it).
    pub cached: bool,
}

/// An active-version switch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Switch {
    /// The skill.
    pub skill: String,
    /// The version active before (none for a first activation).
    pub from: Option<String>,
    /// The version active now.
    pub to: String,
    /// The registry's generation after the switch.
    pub generation: u64,
}

/// One version of a skill, for listings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VersionInfo {
    /// The version.
    pub version: String,
    /// Whether it is the active one.
    pub active: bool,
    /// Executions holding it now.
    pub in_use: usize,
}

/// One skill, for listings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SkillInfo {
    /// The skill's name.
    pub name: String,
    /// Its active version.
    pub active: Option<String>,
    /// Every loaded version, oldest first.
    pub versions: Vec<VersionInfo>,
}

/// A version pinned by an execution: held until dropped.
#[derive(Debug, Clone)]
pub struct Pinned {
    /// The skill at the version that was active when pinned.
    pub skill: Arc<Skill>,
    /// The registry's generation when pinned.
    pub generation: u64,
}

#[derive(Default)]
struct Entry {
    versions: BTreeMap<Version, Arc<Skill>>,
    active: Option<Version>,
    /// Versions active before, most recent last (for rollback).
    history: Vec<Version>,
}

#[derive(Default)]
struct State {
    skills: BTreeMap<String, Entry>,
    generation: u64,
}

/// The registry. Cheap to share (`Arc<Registry>`); every method takes `&self`.
#[derive(Default)]
pub struct Registry {
    state: RwLock<State>,
    cache: Option<CompileCache>,
}

/// Executions holding `skill` (every `Arc` but the registry's own).
fn in_use(skill: &Arc<Skill>) -> usize {
    Arc::strong_count(skill) - 1
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Registry {
        Registry::default()
    }

    /// An empty registry that keeps compiled components in `cache`.
    pub fn with_cache(cache: CompileCache) -> Registry {
        Registry {
            cache: Some(cache),
            ..Registry::default()
        }
    }

    fn read(&self) -> parking_lot::RwLockReadGuard<'_, State> {
        self.state.read()
    }

    fn write(&self) -> parking_lot::RwLockWriteGuard<'_, State> {
        self.state.write()
    }

    /// Validates and adds a component as a new version of the skill it describes.
    /// Compilation runs outside the lock; the registry changes only if every check
    /// passes.
    pub fn load(
        &self,
        rt: &Runtime,
        bytes: &[u8],
        policy: &ImportPolicy,
        opts: LoadOptions,
    ) -> Result<Loaded, RegistryError> {
        let (skill, cached) = match &self.cache {
            Some(cache) => rt.load_cached(bytes, policy, cache)?,
            None => (rt.load(bytes, policy)?, false),
        };
        let mut loaded = self.add(skill, opts)?;
        loaded.cached = cached;
        Ok(loaded)
    }

    /// Loads a component through the registry's compile cache (if it has one) without
    /// adding it: for callers that check more before [`Registry::add`].
    pub fn compile(
        &self,
        rt: &Runtime,
        bytes: &[u8],
        policy: &ImportPolicy,
    ) -> Result<(Skill, bool), RegistryError> {
        Ok(match &self.cache {
            Some(cache) => rt.load_cached(bytes, policy, cache)?,
            None => (rt.load(bytes, policy)?, false),
        })
    }

    /// Forgets the compiled code of `bytes` in the compile cache, unless a registered
    /// version is that component: what the host refused after compiling leaves nothing.
    pub fn forget_compiled(&self, rt: &Runtime, bytes: &[u8]) {
        if let Some(cache) = &self.cache
            && !self.references(&skillhost_runtime::cache::digest(bytes))
        {
            cache.forget(rt.engine(), bytes);
        }
    }

    /// Whether a registered version is the component whose SHA-256 is `digest`.
    pub fn references(&self, digest: &str) -> bool {
        self.record()
            .skills
            .iter()
            .flat_map(|s| &s.versions)
            .any(|v| v.digest == digest)
    }

    /// Adds an already validated skill (see [`Registry::load`]).
    pub fn add(&self, skill: Skill, opts: LoadOptions) -> Result<Loaded, RegistryError> {
        let version = skill.version().clone();
        self.add_as(skill, version, opts)
    }

    /// Adds a skill under `version` instead of its descriptor's (a development build:
    /// `0.1.0+dev.3`, see `skillhost serve --watch`).
    pub fn add_as(
        &self,
        skill: Skill,
        version: Version,
        opts: LoadOptions,
    ) -> Result<Loaded, RegistryError> {
        let skill = skill.registered_as(version.clone());
        let name = skill.name().to_string();
        let mut state = self.write();
        let entry = state.skills.entry(name.clone()).or_default();
        if entry.versions.contains_key(&version) {
            return Err(RegistryError::VersionExists {
                skill: name,
                version,
            });
        }
        if let Some(newest) = entry.versions.keys().next_back()
            && *newest > version
            && !opts.allow_downgrade
        {
            return Err(RegistryError::Downgrade {
                skill: name,
                version,
                newest: newest.clone(),
            });
        }
        entry.versions.insert(version.clone(), Arc::new(skill));
        let activate = opts.activate || (entry.active.is_none() && !opts.no_auto_activate);
        if activate && let Some(old) = entry.active.replace(version.clone()) {
            entry.history.push(old);
        }
        state.generation += 1;
        Ok(Loaded {
            skill: name,
            version: version.to_string(),
            active: activate,
            generation: state.generation,
            cached: false,
        })
    }

    /// Makes `version` the active version of `skill`.
    pub fn activate(&self, skill: &str, version: &Version) -> Result<Switch, RegistryError> {
        let mut state = self.write();
        let entry = state
            .skills
            .get_mut(skill)
            .ok_or_else(|| RegistryError::UnknownSkill(skill.into()))?;
        if !entry.versions.contains_key(version) {
            return Err(unknown_version(skill, version, entry));
        }
        let from = entry.active.replace(version.clone());
        if let Some(old) = &from
            && old != version
        {
            entry.history.push(old.clone());
        }
        state.generation += 1;
        Ok(Switch {
            skill: skill.into(),
            from: from.map(|v| v.to_string()),
            to: version.to_string(),
            generation: state.generation,
        })
    }

    /// Makes the version active before the current one active again.
    pub fn rollback(&self, skill: &str) -> Result<Switch, RegistryError> {
        let mut state = self.write();
        let entry = state
            .skills
            .get_mut(skill)
            .ok_or_else(|| RegistryError::UnknownSkill(skill.into()))?;
        // Earlier versions unloaded since are skipped.
        let previous = loop {
            match entry.history.pop() {
                None => return Err(RegistryError::NothingToRollBack(skill.into())),
                Some(v) if entry.versions.contains_key(&v) => break v,
                Some(_) => {}
            }
        };
        let from = entry.active.replace(previous.clone());
        state.generation += 1;
        Ok(Switch {
            skill: skill.into(),
            from: from.map(|v| v.to_string()),
            to: previous.to_string(),
            generation: state.generation,
        })
    }

    /// Removes a version that is neither active nor in use; the last version of a skill
    /// takes the skill with it.
    pub fn unload(&self, skill: &str, version: &Version) -> Result<(), RegistryError> {
        let mut state = self.write();
        let entry = state
            .skills
            .get_mut(skill)
            .ok_or_else(|| RegistryError::UnknownSkill(skill.into()))?;
        let Some(s) = entry.versions.get(version) else {
            return Err(unknown_version(skill, version, entry));
        };
        if entry.active.as_ref() == Some(version) && entry.versions.len() > 1 {
            return Err(RegistryError::Active {
                skill: skill.into(),
                version: version.clone(),
            });
        }
        let executions = in_use(s);
        if executions > 0 {
            return Err(RegistryError::InUse {
                skill: skill.into(),
                version: version.clone(),
                executions,
            });
        }
        entry.versions.remove(version);
        entry.history.retain(|v| v != version);
        if entry.active.as_ref() == Some(version) {
            entry.active = None;
        }
        if entry.versions.is_empty() {
            state.skills.remove(skill);
        }
        state.generation += 1;
        Ok(())
    }

    /// Pins the active version of `skill` for one execution.
    pub fn pin(&self, skill: &str) -> Option<Pinned> {
        let state = self.read();
        let entry = state.skills.get(skill)?;
        let skill = entry.versions.get(entry.active.as_ref()?)?.clone();
        Some(Pinned {
            skill,
            generation: state.generation,
        })
    }

    /// Pins the active version of every skill at once (one generation), e.g. for a
    /// task run that must not mix versions.
    pub fn pin_all(&self) -> (Vec<Arc<Skill>>, u64) {
        let state = self.read();
        let skills = state
            .skills
            .values()
            .filter_map(|e| e.versions.get(e.active.as_ref()?).cloned())
            .collect();
        (skills, state.generation)
    }

    /// The registry's generation: it changes with every load, switch and unload.
    pub fn generation(&self) -> u64 {
        self.read().generation
    }

    /// The loaded `version` of `skill`.
    pub fn get(&self, skill: &str, version: &Version) -> Option<Arc<Skill>> {
        self.read()
            .skills
            .get(skill)?
            .versions
            .get(version)
            .cloned()
    }

    /// Whether `skill` has an active version.
    pub fn has_active(&self, skill: &str) -> bool {
        self.read()
            .skills
            .get(skill)
            .is_some_and(|e| e.active.is_some())
    }

    /// Whether `skill` has `version` loaded.
    pub fn has(&self, skill: &str, version: &Version) -> bool {
        self.read()
            .skills
            .get(skill)
            .is_some_and(|e| e.versions.contains_key(version))
    }

    /// Every skill with its versions, by name.
    pub fn list(&self) -> Vec<SkillInfo> {
        let state = self.read();
        state
            .skills
            .iter()
            .map(|(name, e)| SkillInfo {
                name: name.clone(),
                active: e.active.as_ref().map(|v| v.to_string()),
                versions: e
                    .versions
                    .iter()
                    .map(|(v, s)| VersionInfo {
                        version: v.to_string(),
                        active: e.active.as_ref() == Some(v),
                        in_use: in_use(s),
                    })
                    .collect(),
            })
            .collect()
    }
}

fn unknown_version(skill: &str, version: &Version, entry: &Entry) -> RegistryError {
    RegistryError::UnknownVersion {
        skill: skill.into(),
        version: version.clone(),
        loaded: entry
            .versions
            .keys()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(", "),
    }
}
