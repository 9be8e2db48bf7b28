//! API errors: an HTTP status, a stable code and a message, as JSON
//! `{"error": {"code": "unknown-skill", "message": "no skill `x` is loaded"}}`.

use axum::Json;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use skillhost_registry::RegistryError;

/// An error the API returns.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{code}: {message}")]
pub struct ApiError {
    /// The HTTP status.
    pub status: u16,
    /// A stable, kebab-case code (`unknown-skill`, `rejected`, `malformed`, ...).
    pub code: &'static str,
    /// What is wrong.
    pub message: String,
}

impl ApiError {
    /// An error with status `status`.
    pub fn new(status: StatusCode, code: &'static str, message: impl Into<String>) -> ApiError {
        ApiError {
            status: status.as_u16(),
            code,
            message: message.into(),
        }
    }

    /// 400 `malformed`.
    pub fn malformed(message: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::BAD_REQUEST, "malformed", message)
    }

    /// 404 with `code`.
    pub fn not_found(code: &'static str, message: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::NOT_FOUND, code, message)
    }
}

impl From<RegistryError> for ApiError {
    fn from(e: RegistryError) -> ApiError {
        let (status, code) = match &e {
            RegistryError::Rejected(_) => (StatusCode::UNPROCESSABLE_ENTITY, "rejected"),
            RegistryError::UnknownSkill(_) => (StatusCode::NOT_FOUND, "unknown-skill"),
            RegistryError::UnknownVersion { .. } => (StatusCode::NOT_FOUND, "unknown-version"),
            RegistryError::VersionExists { .. } => (StatusCode::CONFLICT, "version-exists"),
            RegistryError::Downgrade { .. } => (StatusCode::CONFLICT, "downgrade"),
            RegistryError::Active { .. } => (StatusCode::CONFLICT, "active"),
            RegistryError::InUse { .. } => (StatusCode::CONFLICT, "in-use"),
            RegistryError::NothingToRollBack(_) => (StatusCode::CONFLICT, "nothing-to-roll-back"),
            _ => (StatusCode::INTERNAL_SERVER_ERROR, "internal"),
        };
        ApiError::new(status, code, e.to_string())
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let status = StatusCode::from_u16(self.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
        let body = serde_json::json!({ "error": { "code": self.code, "message": self.message } });
        (status, Json(body)).into_response()
    }
}

/// Why a host could not start on its state directory.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StartError {
    /// The state database could not be read or written.
    #[error("state directory: {0}")]
    State(skillhost_state::StateError),
    /// The state directory belongs to another robot or world.
    #[error(
        "the state directory was made for the {robot} in `{world}`; this host is the {want_robot} in `{want_world}` (use another --state directory)"
    )]
    Mismatch {
        /// The stored robot profile.
        robot: String,
        /// The stored world.
        world: String,
        /// This host's robot profile.
        want_robot: String,
        /// This host's world.
        want_world: String,
    },
    /// The robot refused its stored state.
    #[error("the robot's stored state does not restore: {0}")]
    Robot(String),
}

// Not `#[from]`: that would also make it the error's source, and a report that prints
// the chain (`{:#}`) would say the message twice.
impl From<skillhost_state::StateError> for StartError {
    fn from(e: skillhost_state::StateError) -> Self {
        StartError::State(e)
    }
}
