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
    replace_world: bool,
    restored: &mut Vec<String>,
) -> Result<BTreeMap<String, Vec<Interface>>, StartError> {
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
    let stored = if replace_world { None } else { state.world()? };
    {
        let mut world = ctx.world.write().unwrap_or_else(|p| p.into_inner());
        match stored {
            Some(w) => {
                restored.push(format!(
                    "world model at revision {} ({} entities)",
                    w.revision(),
                    w.snapshot().entities.len()
                ));
                *world = w;
            }
            None => {
                state.reset_world(&world)?;
                // The robot starts where this world says, not where it was left.
                state.set(ROBOT, &None::<String>)?;
            }
        }
        // The robot's state is saved with every commit; `try_lock`, because a commit
        // made while this thread holds the robot must not wait for itself.
        let robot = ctx.robot.clone();
        world.set_journal(state.journal_with(move || robot.try_lock().ok()?.save_state()));
    }
    if let Some(Some(text)) = state.get::<Option<String>>(ROBOT)? {
        ctx.robot
            .lock()
            .unwrap_or_else(|p| p.into_inner())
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
        let problems = registry.restore(
            rt,
            &record,
            |digest| state.component(digest).ok().flatten(),
            policy,
        );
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
    /// Keeps a component's bytes in the state directory (before the registry refers
    /// to it).
    pub fn keep_component(&self, bytes: &[u8]) -> Result<(), ApiError> {
        match &self.state {
            Some(state) => state
                .put_component(&skillhost_runtime::cache::digest(bytes), bytes)
                .map_err(state_failed),
            None => Ok(()),
        }
    }

    /// Stores the registry and the allowed imports, then sends `event` (a registry
    /// change).
    pub fn registry_changed(&self, event: Event) -> Result<(), ApiError> {
        let saved = match &self.state {
            Some(state) => {
                let imports: BTreeMap<String, Vec<&str>> = self
                    .imports
                    .read()
                    .unwrap_or_else(|p| p.into_inner())
                    .iter()
                    .map(|(k, v)| (k.clone(), v.iter().map(|i| i.name()).collect()))
                    .collect();
                state
                    .set(REGISTRY, &self.registry.record())
                    .and_then(|()| state.set(IMPORTS, &imports))
                    .map_err(state_failed)
            }
            None => Ok(()),
        };
        self.events.send(event);
        saved
    }

    /// The whole world model now.
    pub fn world_snapshot(&self) -> skillhost_world::Snapshot {
        self.ctx
            .world
            .read()
            .unwrap_or_else(|p| p.into_inner())
            .snapshot()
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
