//! The conformance gate (`skillhost serve --gate DIR`): a version becomes active only if
//! the conformance cases of its skill (docs/conformance.md) pass with it on this host's
//! robot profile, each in a fresh simulated cell, with the other skills at their active
//! versions. A skill without cases passes; a failing case leaves the active version as
//! it was and says which case failed and why. The last result of each version is kept
//! ([`Gate::result`]): `GET /skills/{name}` shows it, and
//! `POST /skills/{name}/{version}/conformance` runs the cases again without activating.

use parking_lot::Mutex;
use skillhost_conformance::{Suite, Verdict, run_case};
use skillhost_registry::Registry;
use skillhost_runtime::{Runtime, Skill};
use skillhost_tasks::Library;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// The conformance suites a host gates activations with.
pub struct Gate {
    suites: Vec<Suite>,
    profile: String,
    /// The last result of each (skill, version) checked.
    results: Mutex<BTreeMap<(String, String), Checked>>,
}

/// What the conformance cases said of one version on this host's profile.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Checked {
    /// The robot profile the cases ran on.
    pub profile: String,
    /// Whether every case passed.
    pub passed: bool,
    /// Cases run (those for other profiles are skipped).
    pub cases: usize,
    /// "passed N conformance case(s) on PROFILE", or which cases failed and why.
    pub summary: String,
}

impl Gate {
    /// Every `conformance.toml` in the sub-directories of `dir` (the layout of
    /// `plugins/`) and every `*.toml` in `dir` itself, for robot `profile`.
    pub fn load(dir: &Path, profile: &str) -> Result<Gate, String> {
        let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let mut files: Vec<_> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter_map(|p| {
                if p.is_dir() {
                    Some(p.join("conformance.toml")).filter(|f| f.exists())
                } else {
                    p.extension().is_some_and(|x| x == "toml").then_some(p)
                }
            })
            .collect();
        files.sort();
        let suites = files
            .iter()
            .map(|f| Suite::load(f).map_err(|e| e.to_string()))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Gate {
            suites,
            profile: profile.to_string(),
            results: Mutex::default(),
        })
    }

    /// How many cases the gate holds.
    pub fn cases(&self) -> usize {
        self.suites.iter().map(|s| s.cases.len()).sum()
    }

    /// The last result of `skill` `version`, if its cases ran.
    pub fn result(&self, skill: &str, version: &str) -> Option<Checked> {
        let results = self.results.lock();
        results
            .get(&(skill.to_string(), version.to_string()))
            .cloned()
    }

    /// Runs `candidate`'s cases and keeps the result ([`Gate::result`]); a failed
    /// one's summary lists the failures ("case: observed").
    pub fn check(&self, rt: &Runtime, registry: &Registry, candidate: &Arc<Skill>) -> Checked {
        self.check_among(rt, registry, candidate, &[])
    }

    /// [`Gate::check`] with `others` in place of their skills' active versions (a set
    /// of versions checked together, as the start-up library is).
    pub fn check_among(
        &self,
        rt: &Runtime,
        registry: &Registry,
        candidate: &Arc<Skill>,
        others: &[Arc<Skill>],
    ) -> Checked {
        let (ran, failed) = self.run(rt, registry, candidate, others);
        let summary = if failed.is_empty() {
            format!("passed {ran} conformance case(s) on {}", self.profile)
        } else {
            format!(
                "{} {} failed {} of {ran} conformance case(s) on {}: {}",
                candidate.name(),
                candidate.version(),
                failed.len(),
                self.profile,
                failed.join("; ")
            )
        };
        let checked = Checked {
            profile: self.profile.clone(),
            passed: failed.is_empty(),
            cases: ran,
            summary,
        };
        let key = (
            candidate.name().to_string(),
            candidate.version().to_string(),
        );
        let mut results = self.results.lock();
        results.insert(key, checked.clone());
        checked
    }

    /// Runs `candidate`'s cases: how many ran, and each failure ("case: observed").
    fn run(
        &self,
        rt: &Runtime,
        registry: &Registry,
        candidate: &Arc<Skill>,
        others: &[Arc<Skill>],
    ) -> (usize, Vec<String>) {
        let mut library: Library = registry.pin_all().0.into_iter().collect();
        for other in others {
            library.replace(other.clone());
        }
        library.replace(candidate.clone());
        let mut failed = Vec::new();
        let mut ran = 0;
        for suite in self.suites.iter().filter(|s| s.skill == candidate.name()) {
            for case in &suite.cases {
                if case
                    .robots
                    .as_ref()
                    .is_some_and(|r| !r.contains(&self.profile))
                {
                    continue;
                }
                ran += 1;
                let r = run_case(rt, &library, suite, case, &self.profile);
                // The case, what it expects and what happened instead.
                match &r.verdict {
                    Verdict::Pass => {}
                    Verdict::Fail(why) => failed.push(format!(
                        "`{}` (expects {}): {why}",
                        r.case,
                        case.expect.name()
                    )),
                    Verdict::Error(why) => {
                        failed.push(format!("`{}`: could not run: {why}", r.case))
                    }
                }
            }
        }
        (ran, failed)
    }
}

/// An activation and what the conformance gate said.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Gated {
    /// The switch.
    #[serde(flatten)]
    pub switch: skillhost_registry::Switch,
    /// With a gate: "passed N conformance case(s) on PROFILE"; `None` without one.
    pub gate: Option<String>,
}

impl crate::Host {
    /// Runs the conformance cases of `skill` `version` on this thread without
    /// activating it; 409 `no-gate` when the host has no gate (`serve --gate DIR`).
    pub fn check_conformance(
        &self,
        skill: &str,
        version: &semver::Version,
    ) -> Result<Checked, crate::ApiError> {
        let gate = self.gate.as_ref().ok_or_else(|| {
            crate::ApiError::new(
                axum::http::StatusCode::CONFLICT,
                "no-gate",
                "this host has no conformance cases: start it with `serve --gate DIR`",
            )
        })?;
        Ok(gate.check(&self.rt, &self.registry, &self.loaded(skill, version)?))
    }

    /// `skill` `version` as loaded; 404 `unknown-skill` when it is not.
    pub(crate) fn loaded(
        &self,
        skill: &str,
        version: &semver::Version,
    ) -> Result<Arc<Skill>, crate::ApiError> {
        self.registry.get(skill, version).ok_or_else(|| {
            crate::ApiError::from(skillhost_registry::RegistryError::UnknownSkill(format!(
                "{skill} {version}"
            )))
        })
    }
}
