//! Finding and loading the skill library the `run` and `conformance` commands use.

use anyhow::{Context as _, bail};
use skillhost_runtime::{ImportPolicy, Runtime};
use skillhost_tasks::Library;
use std::path::{Path, PathBuf};

/// `--skills` values.
#[derive(clap::Args, Clone, Debug)]
pub struct LibraryArgs {
    /// Directory of skill components (.wasm) to load; repeat it to combine libraries
    /// (your own skills next to the shipped ones). Where two hold a skill of the same
    /// name, the newer version is kept (the later directory's when equal). Default:
    /// $SKILLHOST_SKILLS (a path list, like PATH), else the library `cargo xtask
    /// build-plugins` writes (target/skills/ of this checkout).
    #[arg(long, value_name = "DIR")]
    pub skills: Vec<PathBuf>,
}

/// `$SKILLHOST_SKILLS` (a path list), else the library directory `cargo xtask
/// build-plugins` fills.
pub fn default_dirs() -> Vec<PathBuf> {
    match std::env::var_os("SKILLHOST_SKILLS") {
        Some(d) if !d.is_empty() => std::env::split_paths(&d).collect(),
        _ => vec![Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/skills")],
    }
}

impl LibraryArgs {
    /// The directories, in order.
    pub fn dirs(&self) -> Vec<PathBuf> {
        if self.skills.is_empty() {
            default_dirs()
        } else {
            self.skills.clone()
        }
    }

    /// The directories as one line, for messages.
    pub fn dirs_text(&self) -> String {
        let dirs: Vec<String> = self
            .dirs()
            .iter()
            .map(|d| d.display().to_string())
            .collect();
        dirs.join(", ")
    }

    /// The `.wasm` files of every directory, each directory's in name order.
    pub fn files(&self) -> anyhow::Result<Vec<PathBuf>> {
        let mut all = Vec::new();
        for dir in self.dirs() {
            let mut files: Vec<_> = std::fs::read_dir(&dir)
                .with_context(|| format!("cannot list the skill library {}", dir.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "wasm"))
                .collect();
            files.sort();
            all.extend(files);
        }
        Ok(all)
    }

    /// Loads every skill in the directories; prints the files it skipped on stderr.
    pub fn load(&self, rt: &Runtime) -> anyhow::Result<Library> {
        let mut lib = Library::new();
        for dir in self.dirs() {
            if !dir.is_dir() {
                bail!(
                    "no skill library at {}: build it with `cargo xtask build-plugins`, or pass --skills DIR",
                    dir.display()
                );
            }
            let (found, rejected) = Library::load_dir(rt, &dir, &ImportPolicy::default())
                .with_context(|| format!("cannot list {}", dir.display()))?;
            for r in &rejected {
                eprintln!("note: skipped {}: {}", r.path.display(), r.error);
            }
            for name in found.names() {
                lib.insert(found.get(name).expect("listed").clone());
            }
        }
        if lib.is_empty() {
            bail!("no skill components in {}", self.dirs_text());
        }
        Ok(lib)
    }
}
