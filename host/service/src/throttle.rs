//! Throttling of submissions: a per-client (peer IP) rate limit on `POST /tasks`,
//! `POST /goals` and `POST /skills` (429 `rate-limited` with `Retry-After`), by
//! tower_governor; the bound on queued runs is in [`crate::Runs`] (503 `queue-full`).

use crate::error::ApiError;
use axum::body::Body;
use axum::http::{Response, StatusCode};
use axum::response::IntoResponse as _;
use std::time::Duration;
use tower_governor::GovernorError;
use tower_governor::governor::{GovernorConfig, GovernorConfigBuilder};
use tower_governor::key_extractor::KeyExtractor;

/// The client's address ([`crate::serve`] gives every request one); requests without
/// one (a router served by other means, e.g. `axum::serve` in a bench) share one key.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PeerIp;

impl KeyExtractor for PeerIp {
    type Key = std::net::IpAddr;

    fn extract<T>(&self, req: &axum::http::Request<T>) -> Result<Self::Key, GovernorError> {
        Ok(req
            .extensions()
            .get::<axum::extract::ConnectInfo<std::net::SocketAddr>>()
            .map_or(std::net::IpAddr::from([0, 0, 0, 0]), |c| c.0.ip()))
    }
}

/// Submissions a client may make per second, on average, unless configured otherwise.
pub const DEFAULT_SUBMIT_RATE: u32 = 10;
/// Submissions a client may make at once before the rate applies.
pub const DEFAULT_SUBMIT_BURST: u32 = 60;

/// The per-client rate limit on submissions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RateLimit {
    /// Submissions per second, on average (one more allowed every 1/rate s; above
    /// 10⁹, 10⁹).
    pub per_second: u32,
    /// Submissions allowed at once.
    pub burst: u32,
}

impl Default for RateLimit {
    fn default() -> Self {
        RateLimit {
            per_second: DEFAULT_SUBMIT_RATE,
            burst: DEFAULT_SUBMIT_BURST,
        }
    }
}

/// The layer type of the rate limit.
pub(crate) type Limiter = tower_governor::GovernorLayer<
    PeerIp,
    governor::middleware::NoOpMiddleware<governor::clock::QuantaInstant>,
    Body,
>;

/// The submissions' layer for `limit` (one limiter shared by every route it is on),
/// and a task that forgets clients not seen for a while (so the map stays small). The
/// task holds the limiter weakly: it ends (at its next tick) once the layer — the
/// router — is dropped. A rate above 10⁹ a second is taken as 10⁹ (one per ns).
pub(crate) fn limiter(limit: RateLimit) -> Limiter {
    let per = (Duration::from_secs(1) / limit.per_second.max(1)).max(Duration::from_nanos(1));
    let config: GovernorConfig<PeerIp, _> = GovernorConfigBuilder::default()
        .key_extractor(PeerIp)
        .period(per)
        .burst_size(limit.burst.max(1))
        .finish()
        .expect("a non-zero period and burst");
    let config = std::sync::Arc::new(config);
    let limiter = std::sync::Arc::downgrade(config.limiter());
    if let Ok(rt) = tokio::runtime::Handle::try_current() {
        rt.spawn(async move {
            let mut every = tokio::time::interval(Duration::from_secs(60));
            loop {
                every.tick().await;
                let Some(limiter) = limiter.upgrade() else {
                    return;
                };
                limiter.retain_recent();
            }
        });
    }
    tower_governor::GovernorLayer::new(config).error_handler(too_many)
}

fn too_many(e: GovernorError) -> Response<Body> {
    match e {
        GovernorError::TooManyRequests { wait_time, headers } => {
            let mut r = ApiError::new(
                StatusCode::TOO_MANY_REQUESTS,
                "rate-limited",
                format!(
                    "too many submissions from this client; try again in {} s",
                    wait_time.max(1)
                ),
            )
            .into_response();
            if let Some(h) = headers {
                r.headers_mut().extend(h);
            }
            r
        }
        GovernorError::UnableToExtractKey => ApiError::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal",
            "the client's address is unknown",
        )
        .into_response(),
        GovernorError::Other { code, msg, .. } => ApiError::new(
            code,
            crate::jsonerr::code_of(code),
            msg.unwrap_or_else(|| "refused".into()),
        )
        .into_response(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn any_rate_makes_a_limiter_whose_task_ends_with_it() {
        for per_second in [0, 1, 1_000_000_000, 1_000_000_001, u32::MAX] {
            let l = limiter(RateLimit {
                per_second,
                burst: 0,
            });
            drop(l);
        }
    }
}
