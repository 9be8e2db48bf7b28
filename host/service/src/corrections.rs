//! `POST /world/corrections`: an operator's correction of the world model — a box that
//! really vanished, an entity a skill attached where no drive can carry it, a robot
//! pose that is off. The changes are one transaction: all are checked against the
//! model as it is (the same checks a skill's changes pass), and either all commit,
//! durably and with an event, or none does and the answer names the change that was
//! refused. The simulator's truth is physical and does not change.

use crate::audit::Subject;
use crate::error::ApiError;
use crate::{Event, Host};
use axum::Json;
use axum::extract::rejection::JsonRejection;
use axum::extract::{Extension, State};
use axum::http::StatusCode;
use axum::response::IntoResponse;
use serde::Deserialize;
use skillhost_world::{Change, ChangeSet};
use std::sync::Arc;

/// Most changes one correction may make.
pub const MAX_CORRECTION_CHANGES: usize = 1_000;

/// Longest reason [bytes].
const MAX_REASON: usize = 1_000;

/// The request's body.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Correction {
    /// The changes, in the format of a run's step changes.
    changes: Vec<Change>,
    /// Why (kept in the event and the audit log).
    reason: String,
}

/// Applies a correction (see the module docs); 409 `run-live` while a run is queued or
/// running (cancel it first: its skills decide with the model as it is).
pub(crate) async fn correct_world(
    State(h): State<Arc<Host>>,
    j: Result<Json<Correction>, JsonRejection>,
) -> Result<impl IntoResponse, ApiError> {
    let Correction { changes, reason } = j
        .map(|Json(v)| v)
        .map_err(|e| ApiError::malformed(e.body_text()))?;
    let reason = reason.trim().to_string();
    if reason.is_empty() || reason.len() > MAX_REASON {
        return Err(ApiError::malformed(format!(
            "`reason` must say why, in 1 to {MAX_REASON} bytes"
        )));
    }
    if changes.is_empty() || changes.len() > MAX_CORRECTION_CHANGES {
        return Err(ApiError::malformed(format!(
            "a correction makes 1 to {MAX_CORRECTION_CHANGES} changes, not {}",
            changes.len()
        )));
    }
    if let Some(live) = h.runs.list().into_iter().find(|r| r.state.is_live()) {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "run-live",
            format!(
                "run {} is {}: cancel it (POST /runs/{}/cancel) before correcting the world model",
                live.id,
                <&str>::from(live.state),
                live.id
            ),
        ));
    }
    let (applied, revision) = {
        let mut world = h.ctx.world.write();
        let mut tx = ChangeSet::new();
        for (i, c) in changes.iter().enumerate() {
            tx.record(&world, c.clone())
                .map_err(|e| refused(i, c, &e.to_string()))?;
        }
        let applied = world.commit(&tx).map_err(|e| {
            ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, "refused", e.to_string())
        })?;
        (applied, world.revision())
    };
    h.events.send(Event::Corrected {
        reason: reason.clone(),
        changes: applied.iter().map(ToString::to_string).collect(),
        revision,
    });
    let subject = Subject(format!("world revision {revision}: {reason}"));
    Ok((
        Extension(subject),
        Json(serde_json::json!({ "revision": revision, "changes": applied })),
    ))
}

/// 422 `refused`, naming change `i` (from 1) and why.
fn refused(i: usize, c: &Change, why: &str) -> ApiError {
    ApiError::new(
        StatusCode::UNPROCESSABLE_ENTITY,
        "refused",
        format!("change {} ({c}): {why}; nothing was changed", i + 1),
    )
}
