//! Restoring a host from its state directory, and keeping the registry there.

use crate::error::{ApiError, StartError};
use crate::{Event, Host};
use axum::http::StatusCode;
use skillhost_registry::{Registry, RegistryRecord};
use skillhost_runtime::{Context, ImportPolicy, Interface, Runtime};
use skillhost_state::StateDb;
use skillhost_world::WorldModel;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Meta keys.
const IDENTITY: &str = "identity";
const REGISTRY: &str = "registry";
const IMPORTS: &str = "imports";
const ROBOT: &str = skillhost_state::COMPANION;

fn imports_in(stored: BTreeMap<String, Vec<String>>) -> BTreeMap<String, Vec<Interface>> {
    stored
        .into_iter()
        .map(|(skill, names)| {
            let allowed = names
                .iter()
                .filter_map(|n| Interface::from_name(n))
                .collect();
            (skill, allowed)
        })
        .collect()
}

/// Restores world, robot and registry from `state` (or, for a new state directory or
/// `replace_world`, stores the world `ctx` starts with); the allowed imports.
pub(crate) fn restore(
    state: &Arc<StateDb>,
    rt: &Runtime,
    ctx: &Context,
    registry: &Registry,
    identity: &(String, String),
    options: &crate::HostOptions,
    restored: &mut Vec<String>,
) -> Result<BTreeMap<String, Vec<Interface>>, StartError> {
    let (replace_world, trusted) = (options.replace_world, options.trusted.as_ref());
    match state.get::<(String, String)>(IDENTITY)? {
        Some(stored) if &stored != identity => {
            return Err(StartError::Mismatch {
                robot: stored.0,
                world: stored.1,
                want_robot: identity.0.clone(),
                want_world: identity.1.clone(),
            });
        }
        Some(_) => {}
        None => state.set(IDENTITY, identity)?,
    }
    let stored = if replace_world {
        None
    } else {
        state.restore_world()?
    };
    {
        let mut world = ctx.world.write();
        match stored {
            Some(r) => {
                let w = r.world;
                restored.push(format!(
                    "world model at revision {} ({} entities)",
                    w.revision(),
                    w.snapshot().entities.len()
                ));
                // One bad row does not keep the host from starting: it is left out,
                // and said here (and by `skillhost state check`).
                for q in &r.quarantined {
                    restored.push(format!("world row NOT restored (quarantined): {q}"));
                }
                *world = w;
            }
            // The robot starts where this world says, not where it was left (the
            // reset clears its stored state in the same transaction).
            None => state.reset_world(&world)?,
        }
        // The robot's state is saved with every commit; `try_lock`, because a commit
        // made while this thread holds the robot must not wait for itself.
        let robot = ctx.robot.clone();
        world.set_journal(state.journal_with(move || robot.try_lock()?.save_state()));
    }
    if let Some(Some(text)) = state.get::<Option<String>>(ROBOT)? {
        ctx.robot
            .lock()
            .restore_state(&text)
            .map_err(StartError::Robot)?;
        restored.push("robot state".into());
    }
    let imports = imports_in(state.get(IMPORTS)?.unwrap_or_default());
    if let Some(record) = state.get::<RegistryRecord>(REGISTRY)? {
        let policy = |skill: &str| match imports.get(skill) {
            Some(allowed) => ImportPolicy::allow(allowed.iter().copied()),
            None => ImportPolicy::default(),
        };
        // With signatures required, a stored component is checked again: the directory
        // may have been filled by a host that did not require them, or trusted other keys.
        let component = |digest: &str| -> Result<Vec<u8>, String> {
            let bytes = state
                .component(digest)
                .map_err(|e| e.to_string())?
                .ok_or_else(|| format!("component {digest} is not stored"))?;
            if let Some(keys) = trusted {
                let signature = state
                    .component_signature(digest)
                    .map_err(|e| e.to_string())?;
                keys.verify(&bytes, signature.as_deref())
                    .map_err(|e| e.to_string())?;
            }
            Ok(bytes)
        };
        let problems = registry.restore(rt, &record, component, policy);
        for s in registry.list() {
            restored.push(format!(
                "skill {} (versions {}; active {})",
                s.name,
                s.versions
                    .iter()
                    .map(|v| v.version.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                s.active.as_deref().unwrap_or("none")
            ));
        }
        for p in problems {
            restored.push(format!(
                "NOT restored: {} {}: {}",
                p.skill, p.version, p.reason
            ));
        }
    }
    Ok(imports)
}

fn state_failed(e: skillhost_state::StateError) -> ApiError {
    ApiError::new(
        StatusCode::INTERNAL_SERVER_ERROR,
        "state-failed",
        e.to_string(),
    )
}

impl Host {
    /// Keeps a component's bytes, and the signature it came with, in the state
    /// directory (before the registry refers to it).
    pub fn keep_component(&self, bytes: &[u8], signature: Option<&str>) -> Result<(), ApiError> {
        match &self.state {
            Some(state) => state
                .put_component(&skillhost_runtime::cache::digest(bytes), bytes, signature)
                .map_err(state_failed),
            None => Ok(()),
        }
    }

    /// Forgets a component kept by [`Host::keep_component`] whose version the
    /// registry then refused, unless a registered version has the same bytes: only
    /// accepted components stay in the state directory.
    pub fn forget_refused_component(&self, bytes: &[u8]) {
        self.registry.forget_compiled(&self.rt, bytes);
        let Some(state) = &self.state else {
            return;
        };
        let digest = skillhost_runtime::cache::digest(bytes);
        if !self.registry.references(&digest) {
            // A row left behind only costs space; the next refused upload retries.
            let _ = state.remove_component(&digest);
        }
    }

    /// Stores the registry and the allowed imports, then sends `event` (a registry
    /// change).
    pub fn registry_changed(&self, event: Event) -> Result<(), ApiError> {
        let saved = match &self.state {
            Some(state) => {
                // One change's snapshot and write at a time, so that a later snapshot is
                // never overwritten by an earlier one.
                let _one = self.persisting.lock();
                let imports: BTreeMap<String, Vec<&str>> = self
                    .imports
                    .read()
                    .iter()
                    .map(|(k, v)| (k.clone(), v.iter().map(|i| i.name()).collect()))
                    .collect();
                let values = [
                    (
                        REGISTRY,
                        serde_json::to_value(self.registry.record()).unwrap_or_default(),
                    ),
                    (IMPORTS, serde_json::to_value(&imports).unwrap_or_default()),
                ];
                state.set_all(&values).map_err(state_failed)
            }
            None => Ok(()),
        };
        self.events.send(event);
        saved
    }

    /// The whole world model now.
    pub fn world_snapshot(&self) -> skillhost_world::Snapshot {
        self.ctx.world.read().snapshot()
    }
}

/// Loads a world-model snapshot file (`serve --load-world`), naming the file in errors.
pub fn load_world(path: &std::path::Path) -> Result<WorldModel, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let snapshot = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not a world snapshot: {e}", path.display()))?;
    WorldModel::from_snapshot(&snapshot).map_err(|e| format!("{}: {e}", path.display()))
}

impl Host {
    /// Whether the state directory had a registry (then the skill library is not
    /// loaded again at start-up: what the operator loaded and unloaded stands).
    pub fn registry_was_stored(&self) -> bool {
        self.state.as_ref().is_some_and(|s| {
            s.get::<serde_json::Value>(REGISTRY)
                .ok()
                .flatten()
                .is_some()
        })
    }
}
