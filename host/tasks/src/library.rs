//! The skill library a task draws on: loaded skills by name.

use skillhost_runtime::{ImportPolicy, LoadError, Runtime, Skill};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Loaded skills, one per name (the newest version when several files carry the same
/// name).
#[derive(Default, Clone)]
pub struct Library {
    skills: BTreeMap<String, Arc<Skill>>,
}

/// A file of a library directory that was not loaded.
#[derive(Debug)]
pub struct Rejected {
    /// The file.
    pub path: PathBuf,
    /// Why.
    pub error: LoadError,
}

impl Library {
    /// An empty library.
    pub fn new() -> Library {
        Library::default()
    }

    /// Loads every `.wasm` file in `dir` (not recursive) under `policy`. Files the
    /// runtime rejects (not skills, forbidden imports, ...) are returned, not fatal.
    pub fn load_dir(
        rt: &Runtime,
        dir: &Path,
        policy: &ImportPolicy,
    ) -> std::io::Result<(Library, Vec<Rejected>)> {
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir)?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "wasm"))
            .collect();
        files.sort();
        let mut lib = Library::new();
        let mut rejected = Vec::new();
        for path in files {
            match rt.load_file(&path, policy) {
                Ok(s) => {
                    lib.insert(Arc::new(s));
                }
                Err(error) => rejected.push(Rejected { path, error }),
            }
        }
        Ok((lib, rejected))
    }

    /// Adds `skill`, replacing a skill of the same name unless that one is newer.
    /// Returns the one that is not kept, if any.
    pub fn insert(&mut self, skill: Arc<Skill>) -> Option<Arc<Skill>> {
        match self.skills.get(skill.name()) {
            Some(old) if old.version() > skill.version() => Some(skill),
            _ => self.skills.insert(skill.name().to_string(), skill),
        }
    }

    /// Adds `skill`, replacing any skill of the same name whatever its version (a
    /// component given explicitly, e.g. the one under test). Returns the replaced one.
    pub fn replace(&mut self, skill: Arc<Skill>) -> Option<Arc<Skill>> {
        self.skills.insert(skill.name().to_string(), skill)
    }

    /// The skill called `name`.
    pub fn get(&self, name: &str) -> Option<&Arc<Skill>> {
        self.skills.get(name)
    }

    /// The names, sorted.
    pub fn names(&self) -> Vec<&str> {
        self.skills.keys().map(String::as_str).collect()
    }

    /// The skills, by name.
    pub fn iter(&self) -> impl Iterator<Item = &Arc<Skill>> {
        self.skills.values()
    }

    /// Whether no skill is loaded.
    pub fn is_empty(&self) -> bool {
        self.skills.is_empty()
    }
}

impl FromIterator<Arc<Skill>> for Library {
    /// A library of these skills (the newest of each name, as [`Library::insert`]).
    fn from_iter<I: IntoIterator<Item = Arc<Skill>>>(skills: I) -> Library {
        let mut library = Library::new();
        for s in skills {
            library.insert(s);
        }
        library
    }
}

/// Where a long run gets its skills: a fixed [`Library`], or a running host's registry
/// whose active versions change (`skillhost_service`). A run asks at each step boundary.
pub trait SkillSource {
    /// A number that changes whenever the skills may have changed.
    fn generation(&self) -> u64;
    /// The skills now, and the generation they belong to.
    fn snapshot(&self) -> (Library, u64);
}

impl SkillSource for Library {
    fn generation(&self) -> u64 {
        0
    }

    fn snapshot(&self) -> (Library, u64) {
        (self.clone(), 0)
    }
}
