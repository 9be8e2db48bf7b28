//! The registry as plain data, for the state database: which versions are loaded (by
//! component digest), which is active and the rollback history. [`Registry::restore`]
//! rebuilds it after a restart from the stored components.

use crate::{LoadOptions, Registry, RegistryError};
use semver::Version;
use serde::{Deserialize, Serialize};
use skillhost_runtime::{ImportPolicy, Runtime};

/// One loaded version.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct VersionRecord {
    /// The version it is registered as (a development build's includes `+dev.N`).
    pub version: String,
    /// SHA-256 of its component.
    pub digest: String,
}

/// One skill.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SkillRecord {
    /// The skill's name.
    pub name: String,
    /// Its loaded versions, oldest first.
    pub versions: Vec<VersionRecord>,
    /// The active version.
    pub active: Option<String>,
    /// Versions active before, most recent last.
    pub history: Vec<String>,
}

/// The whole registry.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RegistryRecord {
    /// Every skill, by name.
    pub skills: Vec<SkillRecord>,
}

/// A version [`Registry::restore`] could not bring back, and why.
#[derive(Debug)]
pub struct NotRestored {
    /// The skill.
    pub skill: String,
    /// The version.
    pub version: String,
    /// Why.
    pub reason: String,
}

impl Registry {
    /// The registry as plain data.
    pub fn record(&self) -> RegistryRecord {
        let state = self.read();
        RegistryRecord {
            skills: state
                .skills
                .iter()
                .map(|(name, e)| SkillRecord {
                    name: name.clone(),
                    versions: e
                        .versions
                        .iter()
                        .map(|(v, s)| VersionRecord {
                            version: v.to_string(),
                            digest: s.digest().to_string(),
                        })
                        .collect(),
                    active: e.active.as_ref().map(Version::to_string),
                    history: e.history.iter().map(Version::to_string).collect(),
                })
                .collect(),
        }
    }

    /// Loads every version of `record` (component bytes from `component`, or why they
    /// cannot be had; checked
    /// against `policy` of its skill like any upload), then sets the active versions
    /// and rollback histories as recorded. A version that cannot be loaded any more
    /// (component missing, no longer valid) is left out and reported; a skill whose
    /// active version was left out has none.
    pub fn restore(
        &self,
        rt: &Runtime,
        record: &RegistryRecord,
        component: impl Fn(&str) -> Result<Vec<u8>, String>,
        policy: impl Fn(&str) -> ImportPolicy,
    ) -> Vec<NotRestored> {
        let mut problems = Vec::new();
        let opts = LoadOptions {
            activate: false,
            allow_downgrade: true,
            no_auto_activate: true,
        };
        for s in &record.skills {
            for v in &s.versions {
                let mut fail = |reason: String| {
                    problems.push(NotRestored {
                        skill: s.name.clone(),
                        version: v.version.clone(),
                        reason,
                    })
                };
                let Ok(version) = Version::parse(&v.version) else {
                    fail(format!("`{}` is not a version", v.version));
                    continue;
                };
                let bytes = match component(&v.digest) {
                    Ok(b) => b,
                    Err(why) => {
                        fail(why);
                        continue;
                    }
                };
                let added = self
                    .compile(rt, &bytes, &policy(&s.name))
                    .and_then(|(skill, _)| {
                        if skill.name() != s.name {
                            return Err(RegistryError::UnknownSkill(format!(
                                "component {} describes `{}`, not `{}`",
                                v.digest,
                                skill.name(),
                                s.name
                            )));
                        }
                        self.add_as(skill, version, opts)
                    });
                if let Err(e) = added {
                    fail(e.to_string());
                }
            }
            let mut state = self.write();
            let Some(entry) = state.skills.get_mut(&s.name) else {
                continue;
            };
            let loaded = |v: &String| {
                Version::parse(v)
                    .ok()
                    .filter(|v| entry.versions.contains_key(v))
            };
            entry.active = s.active.as_ref().and_then(loaded);
            entry.history = s.history.iter().filter_map(loaded).collect();
            state.generation += 1;
        }
        problems
    }
}
