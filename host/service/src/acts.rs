//! The skill acts — install, activate, roll back, unload, set a skill's imports — each
//! written once. Every way a component reaches a host (`POST /skills`, `serve --watch`,
//! the start-up library, the fleet agent) calls these, so each act checks the same
//! things in the same order, stores its result in the state directory, sends its event
//! and undoes itself on failure in one place:
//!
//! ```text
//! install: signature → compile → the skill's import policy → expected identity →
//!          keep the bytes → add → `loaded` event → activation (through the gate)
//!          → `switched` event; a refused activation unloads what the install added
//! ```

use crate::Host;
use crate::error::ApiError;
use crate::events::Event;
use crate::gate::Gated;
use axum::http::StatusCode;
use skillhost_registry::{LoadOptions, Loaded, RegistryError, Switch};
use skillhost_runtime::{Import, ImportPolicy, Interface, LoadError, Skill};
use std::sync::Arc;

/// Whether an activation runs the conformance gate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Check {
    /// Through the host's gate, when it has one.
    Gate,
    /// Without it: a fleet's rollback to a version the gate passed before.
    Skip,
}

/// How a version that [`Host::install`] adds becomes active.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Activation {
    /// Not by itself: a later [`Host::activate`] decides.
    Later,
    /// If its skill has no active version yet (through the gate, when the host has one).
    IfFirst,
    /// At once, checked as said.
    Now(Check),
}

/// What [`Host::install`] is asked to do.
#[derive(Debug, Clone, Copy)]
pub struct Install<'a> {
    /// The component's detached signature (minisign), when it came with one.
    pub signature: Option<&'a str>,
    /// How the new version becomes active.
    pub activation: Activation,
    /// Accept a version older than the newest loaded.
    pub allow_downgrade: bool,
    /// A version already registered is added as its next development build
    /// (`1.0.0+dev.N`: the `--watch` loop, which needs no version bumps).
    pub dev_build: bool,
    /// The component must be this skill at this version (a fleet target names both).
    pub expect: Option<(&'a str, &'a semver::Version)>,
}

impl Default for Install<'_> {
    fn default() -> Self {
        Install {
            signature: None,
            activation: Activation::IfFirst,
            allow_downgrade: false,
            dev_build: false,
            expect: None,
        }
    }
}

/// What [`Host::install`] did.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Installed {
    /// The version added and whether it is active.
    #[serde(flatten)]
    pub loaded: Loaded,
    /// "passed N conformance case(s) on PROFILE" when the gate ran and passed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gate: Option<String>,
}

impl Host {
    /// Installs a component: checks its signature (when signatures are required),
    /// compiles it (through the compile cache), checks its imports against its skill's
    /// allowed interfaces (`PUT /skills/{name}/imports`) and its identity against
    /// [`Install::expect`], keeps it in the state directory, adds it to the registry
    /// and activates it as [`Install::activation`] says. Every refusal is sent as a
    /// `rejected` event; nothing of a refused component stays: a version whose
    /// activation the gate refuses is unloaded again. Blocking (compilation, the
    /// gate's cases): call it off the async threads.
    pub fn install(&self, bytes: &[u8], req: Install<'_>) -> Result<Installed, ApiError> {
        self.check_signature(bytes, req.signature)?;
        let (skill, version, cached) = self.admit(bytes, &req).inspect_err(|e| {
            // Compiled (and maybe cached) before a check refused it.
            self.forget_refused_component(bytes);
            if e.code != "state-failed" {
                self.events.send(Event::Rejected {
                    reason: e.message.clone(),
                });
            }
        })?;
        let gated = self.gate.is_some();
        let opts = LoadOptions {
            activate: matches!(req.activation, Activation::Now(Check::Skip))
                || (!gated && matches!(req.activation, Activation::Now(Check::Gate))),
            allow_downgrade: req.allow_downgrade,
            // A first version activates by itself only where nothing else decides.
            no_auto_activate: gated || !matches!(req.activation, Activation::IfFirst),
        };
        let added = self.registry.add_as(skill, version, opts);
        let mut loaded = match added {
            Ok(l) => l,
            Err(e) => {
                self.forget_refused_component(bytes);
                let e = ApiError::from(e);
                self.events.send(Event::Rejected {
                    reason: e.message.clone(),
                });
                return Err(e);
            }
        };
        loaded.cached = cached;
        self.registry_changed(Event::Loaded {
            skill: loaded.skill.clone(),
            version: loaded.version.clone(),
            active: loaded.active,
        })?;
        let gate_now = gated
            && match req.activation {
                Activation::Later | Activation::Now(Check::Skip) => false,
                Activation::Now(Check::Gate) => true,
                Activation::IfFirst => !self.registry.has_active(&loaded.skill),
            };
        let mut gate = None;
        if gate_now {
            let v = registered(&loaded.version)?;
            match self.activate(&loaded.skill, &v, Check::Gate) {
                Ok(g) => {
                    loaded.active = true;
                    loaded.generation = g.switch.generation;
                    gate = g.gate;
                }
                Err(e) => return Err(self.undo_install(&loaded, bytes, e)),
            }
        }
        Ok(Installed { loaded, gate })
    }

    /// Installs the start-up library (`serve` without `--empty`): every component
    /// with [`Host::install`], and with a gate the versions checked as a set — each
    /// one's cases run with the others of the set, which they usually need (a pick's
    /// case drives first) — then activated where they passed. One line for each thing
    /// done, in order.
    pub fn install_library(&self, components: &[(String, Vec<u8>, Option<String>)]) -> Vec<String> {
        let gated = self.gate.is_some();
        let mut lines = Vec::new();
        let mut added: Vec<Arc<Skill>> = Vec::new();
        for (origin, bytes, signature) in components {
            let req = Install {
                signature: signature.as_deref(),
                activation: if gated {
                    Activation::Later
                } else {
                    Activation::IfFirst
                },
                ..Install::default()
            };
            match self.install(bytes, req) {
                Ok(i) => {
                    let l = &i.loaded;
                    let cached = if l.cached { " (cached)" } else { "" };
                    lines.push(format!("loaded {} {}{cached}", l.skill, l.version));
                    if let Some(s) = registered(&l.version)
                        .ok()
                        .and_then(|v| self.registry.get(&l.skill, &v))
                    {
                        added.push(s);
                    }
                }
                Err(e) => lines.push(format!("skipped {origin}: {}", e.message)),
            }
        }
        let Some(gate) = &self.gate else {
            return lines;
        };
        // Checked first, all of them, then activated: an activation does not change
        // what the next one is checked with.
        let verdicts: Vec<_> = added
            .iter()
            .map(|s| (s, gate.check_among(&self.rt, &self.registry, s, &added)))
            .collect();
        for (s, checked) in verdicts {
            let (name, version) = (s.name(), s.version());
            let line = if !checked.passed {
                self.events.send(Event::Rejected {
                    reason: checked.summary.clone(),
                });
                format!("  {name} {version}: not activated: {}", checked.summary)
            } else {
                match self.activate(name, version, Check::Skip) {
                    Ok(_) => format!("  {name} {version}: conformance gate passed"),
                    Err(e) => format!("  {name} {version}: not activated: {}", e.message),
                }
            };
            lines.push(line);
        }
        lines
    }

    /// Compiles `bytes` and checks everything that needs no change: the skill's
    /// import policy, the expected identity; then keeps the bytes. The skill, the
    /// version to add it under, and whether it came from the compile cache.
    fn admit(
        &self,
        bytes: &[u8],
        req: &Install<'_>,
    ) -> Result<(Skill, semver::Version, bool), ApiError> {
        // Compiled under the most permissive policy, then held to its own skill's: the
        // skill's name is known only once it is compiled.
        let (skill, cached) = self
            .registry
            .compile(&self.rt, bytes, &ImportPolicy::default())?;
        let policy = self.policy_for(skill.name());
        for i in skill.imports() {
            if let Import::Host { interface } = i
                && !policy.allows(*interface)
            {
                let allowed: Vec<&str> = policy.allowed().map(|i| i.name()).collect();
                return Err(RegistryError::Rejected(LoadError::ForbiddenImport {
                    interface: *interface,
                    allowed: allowed.join(", "),
                })
                .into());
            }
        }
        if let Some((name, version)) = req.expect
            && (skill.name() != name || skill.version() != version)
        {
            return Err(ApiError::new(
                StatusCode::UNPROCESSABLE_ENTITY,
                "rejected",
                format!(
                    "the component is {} {}, not {name} {version}",
                    skill.name(),
                    skill.version()
                ),
            ));
        }
        let mut version = skill.version().clone();
        if req.dev_build && self.registry.has(skill.name(), &version) {
            let n = self.next_dev_build(skill.name(), &version);
            version.build = semver::BuildMetadata::new(&format!("dev.{n}"))
                .map_err(|e| ApiError::malformed(e.to_string()))?;
        }
        self.keep_component(bytes, req.signature)?;
        Ok((skill, version, cached))
    }

    /// Unloads what an install added after its activation was refused (`refused`),
    /// so that the fixed build can come back under the same version; the refusal,
    /// saying so.
    fn undo_install(&self, loaded: &Loaded, bytes: &[u8], mut refused: ApiError) -> ApiError {
        let Ok(v) = registered(&loaded.version) else {
            return refused;
        };
        if self.registry.unload(&loaded.skill, &v).is_ok() {
            self.forget_refused_component(bytes);
            let stored = self.registry_changed(Event::Unloaded {
                skill: loaded.skill.clone(),
                version: loaded.version.clone(),
            });
            refused.message.push_str(&format!(
                " — {} {} was unloaded: load the fixed build under the same version",
                loaded.skill, loaded.version
            ));
            if let Err(e) = stored {
                refused.message.push_str(&format!(" ({})", e.message));
            }
        }
        refused
    }

    /// Makes `skill` `version` active, through the conformance gate (if any) when
    /// `check` says so, on this thread (the cases run here); the switch is stored and
    /// sent as an event. A gate's refusal is sent as a `rejected` event and answered
    /// 409 `conformance-failed`.
    pub fn activate(
        &self,
        skill: &str,
        version: &semver::Version,
        check: Check,
    ) -> Result<Gated, ApiError> {
        let mut passed = None;
        if let (Some(gate), Check::Gate) = (&self.gate, check) {
            let checked = gate.check(&self.rt, &self.registry, &self.loaded(skill, version)?);
            if !checked.passed {
                self.events.send(Event::Rejected {
                    reason: checked.summary.clone(),
                });
                return Err(ApiError::new(
                    StatusCode::CONFLICT,
                    "conformance-failed",
                    checked.summary,
                ));
            }
            passed = Some(checked.summary);
        }
        let s = self.registry.activate(skill, version)?;
        self.switched(&s)?;
        Ok(Gated {
            switch: s,
            gate: passed,
        })
    }

    /// Goes back to the version of `skill` that was active before the active one (the
    /// emergency brake after a bad activation); stored and sent as an event.
    pub fn rollback(&self, skill: &str) -> Result<Switch, ApiError> {
        let s = self.registry.rollback(skill)?;
        self.switched(&s)?;
        Ok(s)
    }

    /// Unloads `skill` `version` (not the active one, and only once no execution holds
    /// it); stored and sent as an event.
    pub fn unload(&self, skill: &str, version: &semver::Version) -> Result<(), ApiError> {
        self.registry.unload(skill, version)?;
        self.registry_changed(Event::Unloaded {
            skill: skill.to_string(),
            version: version.to_string(),
        })
    }

    /// Sets the interfaces `skill`'s future installs may import; stored and sent as
    /// an event. Versions already loaded are not checked again.
    pub fn set_imports(&self, skill: &str, allowed: Vec<Interface>) -> Result<(), ApiError> {
        let allow = allowed.iter().map(|i| i.name().to_string()).collect();
        self.imports.write().insert(skill.to_string(), allowed);
        self.registry_changed(Event::Imports {
            skill: skill.to_string(),
            allow,
        })
    }

    /// Stores a switch and sends it as an event.
    fn switched(&self, s: &Switch) -> Result<(), ApiError> {
        self.registry_changed(Event::Switched {
            skill: s.skill.clone(),
            from: s.from.clone(),
            to: s.to.clone(),
        })
    }

    /// 1 + the highest `N` of the registered `VERSION+dev.N` builds of `skill`.
    fn next_dev_build(&self, skill: &str, version: &semver::Version) -> u64 {
        let base = semver::Version {
            build: semver::BuildMetadata::EMPTY,
            ..version.clone()
        };
        self.registry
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
}

/// A version the registry itself reported (always valid).
fn registered(version: &str) -> Result<semver::Version, ApiError> {
    semver::Version::parse(version).map_err(|e| {
        ApiError::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal",
            format!("the registry reported version `{version}`: {e}"),
        )
    })
}
