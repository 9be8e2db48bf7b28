//! Adding a component to the registry the way an upload does — signature, compilation,
//! the skill's allowed imports, the state directory — shared by `POST /skills` and the
//! fleet agent, which fetches components from the fleet instead of taking them over
//! HTTP.

use crate::Host;
use crate::error::ApiError;
use skillhost_registry::{LoadOptions, Loaded, RegistryError};
use skillhost_runtime::{Import, ImportPolicy, LoadError};

/// Why [`Host::install`] added nothing.
#[derive(Debug)]
pub enum InstallError {
    /// The registry refused the component (it does not validate, imports what its
    /// skill may not, or the version exists).
    Registry(RegistryError),
    /// The signature check or the state directory failed.
    Api(ApiError),
}

impl From<RegistryError> for InstallError {
    fn from(e: RegistryError) -> InstallError {
        InstallError::Registry(e)
    }
}

impl From<InstallError> for ApiError {
    fn from(e: InstallError) -> ApiError {
        match e {
            InstallError::Registry(e) => e.into(),
            InstallError::Api(e) => e,
        }
    }
}

impl std::fmt::Display for InstallError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            InstallError::Registry(e) => write!(f, "{e}"),
            InstallError::Api(e) => write!(f, "{}", e.message),
        }
    }
}

impl Host {
    /// Checks `signature` over `bytes` (when signatures are required), compiles the
    /// component, checks its imports against its skill's allowed interfaces, keeps it
    /// in the state directory and adds it to the registry with `opts`. Blocking
    /// (compilation): call it off the async threads. Nothing is left behind on an
    /// error.
    pub fn install(
        &self,
        bytes: &[u8],
        signature: Option<&str>,
        opts: LoadOptions,
    ) -> Result<Loaded, InstallError> {
        self.check_signature(bytes, signature)
            .map_err(InstallError::Api)?;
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
        self.keep_component(bytes, signature)
            .map_err(InstallError::Api)?;
        let added = self.registry.add(skill, opts);
        if added.is_err() {
            self.forget_refused_component(bytes);
        }
        let mut loaded = added?;
        loaded.cached = cached;
        Ok(loaded)
    }
}
