//! The web console (`GET /`): a page and its scripts, embedded in the binary so that a
//! host needs no web server, no CDN and no internet. Everything it shows and does goes
//! through the same HTTP API and event stream as any other client (docs/console.md).

use axum::Router;
use axum::extract::Path;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use std::sync::Arc;

/// The console's files: name, content type, text.
const ASSETS: &[(&str, &str, &str)] = &[
    (
        "console.css",
        "text/css",
        include_str!("../console/console.css"),
    ),
    (
        "api.js",
        "text/javascript",
        include_str!("../console/api.js"),
    ),
    (
        "app.js",
        "text/javascript",
        include_str!("../console/app.js"),
    ),
    (
        "world.js",
        "text/javascript",
        include_str!("../console/world.js"),
    ),
    (
        "skills.js",
        "text/javascript",
        include_str!("../console/skills.js"),
    ),
    (
        "sequence.js",
        "text/javascript",
        include_str!("../console/sequence.js"),
    ),
    (
        "taskfile.js",
        "text/javascript",
        include_str!("../console/taskfile.js"),
    ),
    (
        "control.js",
        "text/javascript",
        include_str!("../console/control.js"),
    ),
    (
        "teach.js",
        "text/javascript",
        include_str!("../console/teach.js"),
    ),
    (
        "runs.js",
        "text/javascript",
        include_str!("../console/runs.js"),
    ),
    (
        "fleet.js",
        "text/javascript",
        include_str!("../console/fleet.js"),
    ),
];

const INDEX: &str = include_str!("../console/index.html");

/// Scripts and styles from the host itself only; nothing from elsewhere.
const POLICY: &str = "default-src 'self'; img-src 'self' data:; style-src 'self'; \
                      script-src 'self'; connect-src 'self'; frame-ancestors 'none'";

/// `/` and `/console/{file}`.
pub fn router() -> Router<Arc<crate::Host>> {
    Router::new()
        .route(
            "/",
            get(|| async { page("text/html; charset=utf-8", INDEX) }),
        )
        .route("/console/{file}", get(asset))
}

async fn asset(Path(file): Path<String>) -> Response {
    match ASSETS.iter().find(|(name, _, _)| *name == file) {
        Some((_, kind, text)) => page(kind, text),
        None => crate::error::ApiError::not_found(
            "not-found",
            format!("the console has no file `{file}`"),
        )
        .into_response(),
    }
}

fn page(kind: &str, text: &'static str) -> Response {
    let mut r = (StatusCode::OK, text).into_response();
    let h = r.headers_mut();
    h.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_str(kind).unwrap_or(HeaderValue::from_static("text/plain")),
    );
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    h.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static(POLICY),
    );
    h.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    r
}
