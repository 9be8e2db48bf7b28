//! `GET /fleet`: the fleet as this host sees it, for the console's Fleet view. The
//! fleet layer sits on top of this crate (it drives a [`crate::Host`]), so it hands
//! the host a [`FleetViewer`] when the host joins a fleet; without one the host is
//! not part of a fleet and says so.

use crate::ApiError;
use axum::http::StatusCode;
use futures_util::future::BoxFuture;
use std::sync::Arc;

/// Reads the fleet's state (live hosts with their versions, lost hosts, rollouts,
/// goals) as JSON; `Err` says why it could not.
pub type FleetViewer =
    Arc<dyn Fn() -> BoxFuture<'static, Result<serde_json::Value, String>> + Send + Sync>;

/// The fleet's state: 404 `no-fleet` when the host is not part of one, 503
/// `fleet-unreachable` when the fleet did not answer.
pub async fn view(h: &crate::Host) -> Result<serde_json::Value, ApiError> {
    let viewer = h.fleet.get().cloned().ok_or_else(|| {
        ApiError::not_found(
            "no-fleet",
            "this host is not part of a fleet (serve --fleet URL --robot-id ID)",
        )
    })?;
    viewer().await.map_err(|why| {
        ApiError::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "fleet-unreachable",
            format!("the fleet did not answer: {why}"),
        )
    })
}
