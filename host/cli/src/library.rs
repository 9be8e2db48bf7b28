//! Finding and loading the skill library the `run` and `conformance` commands use.

use anyhow::{Context as _, bail};
use skillhost_runtime::{ImportPolicy, Runtime};
use skillhost_tasks::Library;
use std::path::{Path, PathBuf};

/// `--skills` value.
#[derive(clap::Args, Clone, Debug)]
pub struct LibraryArgs {
    /// Directory of skill components (.wasm) to load; default: $SKILLHOST_SKILLS, else
    /// the library `cargo xtask build-plugins` writes (target/skills/ of this checkout).
    #[arg(long, value_name = "DIR")]
    pub skills: Option<PathBuf>,
}

/// `$SKILLHOST_SKILLS`, else the library directory `cargo xtask build-plugins` fills.
pub fn default_dir() -> PathBuf {
    match std::env::var_os("SKILLHOST_SKILLS") {
        Some(d) => PathBuf::from(d),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/skills"),
    }
}

impl LibraryArgs {
    /// The directory.
    pub fn dir(&self) -> PathBuf {
        self.skills.clone().unwrap_or_else(default_dir)
    }

    /// Loads every skill in the directory; prints the files it skipped on stderr.
    pub fn load(&self, rt: &Runtime) -> anyhow::Result<Library> {
        let dir = self.dir();
        if !dir.is_dir() {
            bail!(
                "no skill library at {}: build it with `cargo xtask build-plugins`, or pass --skills DIR",
                dir.display()
            );
        }
        let (lib, rejected) = Library::load_dir(rt, &dir, &ImportPolicy::default())
            .with_context(|| format!("cannot list {}", dir.display()))?;
        for r in &rejected {
            eprintln!("note: skipped {}: {}", r.path.display(), r.error);
        }
        if lib.is_empty() {
            bail!("no skill components in {}", dir.display());
        }
        Ok(lib)
    }
}
