//! Loading a component: every check runs before anything is registered.

use crate::Runtime;
use crate::bindings::{PACKAGE, PACKAGE_VERSION, SkillPluginPre, compatible_version};
use crate::error::LoadError;
use crate::host::HostState;
use crate::imports::{Import, ImportPolicy, classify};
use skillhost_domain::{CheckedDescriptor, Descriptor, Parameter, Vocabulary};
use skillhost_robot::Capability;
use skillhost_world::Kinds;
use std::path::Path;
use wasmtime::component::Component;

/// A loaded, validated skill, pre-instantiated and ready to execute any number of
/// times (each execution on a fresh instance).
pub struct Skill {
    pub(crate) pre: SkillPluginPre<HostState>,
    descriptor: CheckedDescriptor,
    capabilities: Vec<Capability>,
    imports: Vec<Import>,
    wit_version: String,
    size: usize,
    digest: String,
    /// The version a registry holds it under when that is not the descriptor's (a
    /// development build, `0.1.0+dev.3`).
    registered: Option<semver::Version>,
}

impl std::fmt::Debug for Skill {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Skill")
            .field("name", &self.name())
            .field("version", &self.version().to_string())
            .field("imports", &self.imports)
            .finish_non_exhaustive()
    }
}

impl Skill {
    /// The skill's name.
    pub fn name(&self) -> &str {
        &self.descriptor.descriptor.name
    }
    /// The skill's version: its descriptor's, or the one a registry holds it under
    /// ([`Skill::registered_as`]).
    pub fn version(&self) -> &semver::Version {
        self.registered.as_ref().unwrap_or(&self.descriptor.version)
    }

    /// This skill held under `version` rather than its descriptor's (a development
    /// build of it): [`Skill::version`], and so every run record, says `version`.
    pub fn registered_as(mut self, version: semver::Version) -> Skill {
        self.registered = (version != self.descriptor.version).then_some(version);
        self
    }
    /// The validated descriptor with parsed expressions.
    pub fn descriptor(&self) -> &CheckedDescriptor {
        &self.descriptor
    }
    /// Capabilities the robot must have.
    pub fn capabilities(&self) -> &[Capability] {
        &self.capabilities
    }
    /// The component's imports, classified.
    pub fn imports(&self) -> &[Import] {
        &self.imports
    }
    /// The version of the WIT package the component was built against (0.1.0 up to
    /// [`crate::PACKAGE_VERSION`]).
    pub fn wit_version(&self) -> &str {
        &self.wit_version
    }
    /// Size of the component [bytes].
    pub fn size(&self) -> usize {
        self.size
    }
    /// SHA-256 of the component, hex ([`crate::cache::digest`]).
    pub fn digest(&self) -> &str {
        &self.digest
    }
}

/// Component binary version and layer (`0d 00 01 00`) after the magic.
const COMPONENT_HEADER: [u8; 4] = [0x0d, 0x00, 0x01, 0x00];

impl Runtime {
    /// Loads a component from a file.
    pub fn load_file(&self, path: &Path, policy: &ImportPolicy) -> Result<Skill, LoadError> {
        let bytes = std::fs::read(path).map_err(|source| LoadError::Io {
            path: path.display().to_string(),
            source,
        })?;
        self.load(&bytes, policy)
    }

    /// Validates and pre-instantiates a component: it must be a component, export the
    /// skill interface, import only host interfaces `policy` allows, type-check
    /// against the host, and describe itself with a valid descriptor.
    pub fn load(&self, bytes: &[u8], policy: &ImportPolicy) -> Result<Skill, LoadError> {
        check_header(bytes)?;
        let _slot = self.loads.acquire()?;
        let component = self.compile(bytes)?;
        self.validate(component, bytes, policy)
    }

    /// The cheap checks, then Cranelift.
    fn compile(&self, bytes: &[u8]) -> Result<Component, LoadError> {
        crate::precheck::precheck(bytes, &self.limits)?;
        Component::new(&self.engine, bytes).map_err(|e| LoadError::Compile(format!("{e:#}")))
    }

    /// [`Runtime::load`] with compiled code cached in `cache` (see [`crate::cache`]): a
    /// component loaded before with this engine skips compilation. Whether the cache
    /// had it is returned too.
    pub fn load_cached(
        &self,
        bytes: &[u8],
        policy: &ImportPolicy,
        cache: &crate::cache::CompileCache,
    ) -> Result<(Skill, bool), LoadError> {
        check_header(bytes)?;
        let _slot = self.loads.acquire()?;
        if let Some(component) = cache.get(&self.engine, bytes) {
            return Ok((self.validate(component, bytes, policy)?, true));
        }
        let component = self.compile(bytes)?;
        let skill = self.validate(component.clone(), bytes, policy)?;
        cache.put(&self.engine, bytes, &component);
        Ok((skill, false))
    }

    /// Every check after compilation: exports, imports against `policy`, host types,
    /// the descriptor.
    fn validate(
        &self,
        component: Component,
        bytes: &[u8],
        policy: &ImportPolicy,
    ) -> Result<Skill, LoadError> {
        let ty = component.component_type();
        let exports: Vec<String> = ty
            .exports(&self.engine)
            .map(|(n, _)| n.to_string())
            .collect();
        // The skill interface of any compatible version (the generated bindings find
        // it by semver, as the linker finds the imports).
        let wit_version = exports.iter().find_map(|n| {
            let v = n.strip_prefix(&format!("{PACKAGE}/skill@"))?;
            compatible_version(v).then(|| v.to_string())
        });
        let prefix = format!("{PACKAGE}/skill@");
        let Some(wit_version) = wit_version else {
            if let Some(found) = exports.iter().find_map(|n| n.strip_prefix(&prefix)) {
                return Err(LoadError::WitVersion {
                    found: found.to_string(),
                    host: PACKAGE_VERSION.to_string(),
                });
            }
            return Err(LoadError::WrongWorld {
                expected: format!("{PACKAGE}/skill@{PACKAGE_VERSION} (or an earlier 0.1)"),
                found: if exports.is_empty() {
                    "nothing".into()
                } else {
                    exports.join(", ")
                },
            });
        };
        let mut imports = Vec::new();
        for (name, _) in ty.imports(&self.engine) {
            let import = classify(name);
            match &import {
                Import::Other { name, reason } => {
                    return Err(LoadError::UnknownImport {
                        name: name.clone(),
                        reason: reason.clone(),
                    });
                }
                Import::Host { interface } if !policy.allows(*interface) => {
                    let allowed: Vec<_> = policy.allowed().map(|i| i.name()).collect();
                    return Err(LoadError::ForbiddenImport {
                        interface: *interface,
                        allowed: if allowed.is_empty() {
                            "none".into()
                        } else {
                            allowed.join(", ")
                        },
                    });
                }
                _ => imports.push(import),
            }
        }
        let instance_pre = self
            .linker
            .instantiate_pre(&component)
            .map_err(|e| LoadError::Incompatible(format!("{e:#}")))?;
        let pre = SkillPluginPre::new(instance_pre)
            .map_err(|e| LoadError::Incompatible(format!("{e:#}")))?;
        let raw = self.describe(&pre).map_err(LoadError::Describe)?;
        let capabilities: Vec<Capability> = raw.capabilities.iter().map(|c| (*c).into()).collect();
        let descriptor = Descriptor {
            name: raw.name,
            version: raw.version,
            summary: raw.summary,
            parameters: raw
                .parameters
                .into_iter()
                .map(|p| Parameter {
                    name: p.name,
                    type_name: p.type_name,
                    description: p.description,
                })
                .collect(),
            preconditions: raw.preconditions,
            effects: raw.effects,
            cost: raw.cost,
            capabilities: capabilities.iter().map(|c| c.name().to_string()).collect(),
        };
        let descriptor = descriptor.validate(&Vocabulary::default(), &Kinds::default())?;
        Ok(Skill {
            pre,
            descriptor,
            capabilities,
            imports,
            wit_version,
            size: bytes.len(),
            digest: crate::cache::digest(bytes),
            registered: None,
        })
    }
}

/// The component magic and header, before any compilation.
fn check_header(bytes: &[u8]) -> Result<(), LoadError> {
    if bytes.len() < 8 || &bytes[..4] != b"\0asm" {
        return Err(LoadError::NotWasm);
    }
    if bytes[4..8] != COMPONENT_HEADER {
        return Err(LoadError::NotAComponent);
    }
    Ok(())
}
