//! Bearer tokens and roles (`skillhost serve --token-file FILE`, docs/service.md).
//!
//! A token file has one token a line, `ROLE TOKEN [NAME]`; blank lines and lines
//! starting with `#` are skipped. Roles, each allowing what the one before does:
//!
//! - `read-only`: every `GET` (except `/audit`);
//! - `operator`: uploads, activation, rollback, imports, tasks, goals, cancel, resume;
//! - `admin`: everything — only it may unload, downgrade (`allow-downgrade`, or
//!   activating a version older than the active one) and read `/audit`.
//!
//! Rollback (`POST /skills/{name}/rollback`) is an operator action on purpose, although
//! it usually returns to an older version: it is the emergency brake after a bad
//! activation, and it only goes back to the version that was active before (one the
//! registry already ran), never to an arbitrary old one.
//!
//! The middleware here is a first filter on the raw request; the handlers check again
//! what only the decoded request says (an upload's `allow-downgrade`, an activation's
//! version) against the [`Caller`] extension.
//!
//! `GET /health` answers without a token (a liveness probe), but then says only
//! `{"status":"ok"}`. Presented tokens are compared in constant time, on their SHA-256
//! digests, against every token of the file.

use crate::Host;
use crate::audit::AuditRecord;
use crate::error::ApiError;
use axum::extract::{Request, State};
use axum::http::{HeaderValue, Method, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use std::path::Path;
use std::sync::Arc;
use subtle::ConstantTimeEq as _;

/// Shortest token a token file may hold [characters].
pub const MIN_TOKEN_LEN: usize = 16;

/// Who the caller is when the host has no token file (it listens on loopback only).
pub const ANONYMOUS: &str = "anonymous-loopback";

/// What a token may do; each role allows what the one before does.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Serialize,
    strum::IntoStaticStr,
    strum::EnumString,
)]
#[serde(rename_all = "kebab-case")]
#[strum(serialize_all = "kebab-case")]
pub enum Role {
    /// `GET` requests.
    ReadOnly,
    /// And uploads, activations, rollbacks, imports, tasks, goals, cancel, resume.
    Operator,
    /// And unloads, downgrades and the audit log.
    Admin,
}

impl Role {
    /// The role's name in token files.
    pub fn name(self) -> &'static str {
        self.into()
    }

    /// The role named `s`.
    pub fn from_name(s: &str) -> Option<Role> {
        s.parse().ok()
    }
}

/// Who made a request (a request extension set by the access check).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Caller {
    /// The token's name, or [`ANONYMOUS`].
    pub who: String,
    /// What it may do.
    pub role: Role,
}

/// Why a token file was refused.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TokenFileError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// A line is not `ROLE TOKEN [NAME]`.
    #[error("{path}:{line}: {message}")]
    Line {
        /// The file.
        path: String,
        /// The line number (from 1).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The file may be read by other users (unix: group or other permission bits).
    #[error(
        "{path}: readable by group or others (mode {mode:o}); it holds secrets — `chmod 600 {path}`"
    )]
    Permissions {
        /// The file.
        path: String,
        /// Its permission bits.
        mode: u32,
    },
    /// The file holds no token.
    #[error("{path}: no token (lines are `ROLE TOKEN [NAME]`, roles read-only, operator, admin)")]
    Empty {
        /// The file.
        path: String,
    },
}

struct Entry {
    digest: [u8; 32],
    caller: Caller,
}

/// The tokens of a token file.
pub struct Tokens {
    entries: Vec<Entry>,
}

impl std::fmt::Debug for Tokens {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Never the tokens themselves.
        let names: Vec<&str> = self.entries.iter().map(|e| e.caller.who.as_str()).collect();
        f.debug_struct("Tokens").field("names", &names).finish()
    }
}

fn digest(token: &str) -> [u8; 32] {
    use sha2::Digest as _;
    sha2::Sha256::digest(token.as_bytes()).into()
}

impl Tokens {
    /// Reads a token file; on unix one readable by group or others is refused.
    pub fn load(path: &Path) -> Result<Tokens, TokenFileError> {
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt as _;
            let meta = std::fs::metadata(path).map_err(|source| TokenFileError::Io {
                path: path.display().to_string(),
                source,
            })?;
            let mode = meta.permissions().mode() & 0o777;
            if mode & 0o077 != 0 {
                return Err(TokenFileError::Permissions {
                    path: path.display().to_string(),
                    mode,
                });
            }
        }
        let text = std::fs::read_to_string(path).map_err(|source| TokenFileError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Tokens::parse(&text, &path.display().to_string())
    }

    /// Parses the text of a token file (`path` names it in errors).
    pub fn parse(text: &str, path: &str) -> Result<Tokens, TokenFileError> {
        let mut entries: Vec<Entry> = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let bad = |message: String| TokenFileError::Line {
                path: path.to_string(),
                line: i + 1,
                message,
            };
            let mut fields = line.splitn(3, char::is_whitespace);
            let role_name = fields.next().unwrap_or_default();
            let role = Role::from_name(role_name).ok_or_else(|| {
                bad(format!(
                    "unknown role `{role_name}` (read-only, operator or admin)"
                ))
            })?;
            let token = fields
                .next()
                .ok_or_else(|| bad("no token after the role".into()))?;
            if token.len() < MIN_TOKEN_LEN {
                return Err(bad(format!(
                    "the token is shorter than {MIN_TOKEN_LEN} characters"
                )));
            }
            let digest = digest(token);
            if entries.iter().any(|e| e.digest == digest) {
                return Err(bad("the same token appears twice".into()));
            }
            let who = fields
                .next()
                .map(str::trim)
                .filter(|n| !n.is_empty())
                .map_or_else(|| format!("{} (line {})", role.name(), i + 1), String::from);
            entries.push(Entry {
                digest,
                caller: Caller { who, role },
            });
        }
        if entries.is_empty() {
            return Err(TokenFileError::Empty {
                path: path.to_string(),
            });
        }
        Ok(Tokens { entries })
    }

    /// Who `presented` belongs to. Every token is compared, each in constant time.
    pub fn find(&self, presented: &str) -> Option<Caller> {
        let d = digest(presented);
        let mut found = None;
        for e in &self.entries {
            if bool::from(e.digest.ct_eq(&d)) {
                found = Some(e.caller.clone());
            }
        }
        found
    }

    /// How many tokens the file holds.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the file holds no token (never, once parsed).
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

/// The role a request needs; `None` for `GET /health` and the console's page and
/// assets (open).
pub fn required(method: &Method, path: &str, query: Option<&str>) -> Option<Role> {
    let downgrade = query.is_some_and(|q| {
        q.split('&')
            .any(|kv| kv == "allow-downgrade=true" || kv == "allow-downgrade")
    });
    let read = *method == Method::GET || *method == Method::HEAD;
    // The console's page and assets hold no data: it asks for a token itself.
    if read && (path == "/health" || path == "/" || path.starts_with("/console/")) {
        return None;
    }
    if path == "/audit" || path.starts_with("/audit/") {
        return Some(Role::Admin);
    }
    if read {
        return Some(Role::ReadOnly);
    }
    if *method == Method::DELETE && path.starts_with("/skills/") || downgrade {
        return Some(Role::Admin);
    }
    Some(Role::Operator)
}

/// The token of an `Authorization: Bearer TOKEN` header.
fn bearer(req: &Request) -> Option<Result<&str, ()>> {
    let value = req.headers().get(header::AUTHORIZATION)?;
    let token = value
        .to_str()
        .ok()
        .and_then(|v| {
            v.strip_prefix("Bearer ")
                .or_else(|| v.strip_prefix("bearer "))
        })
        .map(str::trim)
        .filter(|t| !t.is_empty());
    Some(token.ok_or(()))
}

fn unauthorized(message: &str) -> Response {
    let mut r = ApiError::new(StatusCode::UNAUTHORIZED, "unauthorized", message).into_response();
    r.headers_mut()
        .insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
    r
}

/// At most this much of a refused request's body is read before the answer [bytes].
pub const REFUSED_DRAIN_BYTES: usize = 64 << 10;
/// At most this long a refused request's body is read before the answer.
pub const REFUSED_DRAIN_TIME: std::time::Duration = std::time::Duration::from_secs(1);

/// The access check and audit of every request (a middleware over the whole router):
/// finds the caller, answers 401 `unauthorized` / 403 `forbidden` when its role does
/// not allow the request, and records every state-changing request (not `GET`, `HEAD`
/// or `OPTIONS`) in the audit log — refused unauthenticated ones counted per client
/// ([`crate::audit::Audit::refused_unauthenticated`]), not each recorded.
///
/// It is a first filter on the raw request: what only the decoded request says (an
/// upload's `allow-downgrade`) the handlers check again against the [`Caller`]
/// extension.
pub async fn access(State(h): State<Arc<Host>>, mut req: Request, next: Next) -> Response {
    let method = req.method().clone();
    let path = req.uri().path().to_string();
    let target = req
        .uri()
        .path_and_query()
        .map_or_else(|| path.clone(), |p| p.as_str().to_string());
    let peer = req
        .extensions()
        .get::<axum::extract::ConnectInfo<std::net::SocketAddr>>()
        .map(|c| c.0.ip());
    let need = required(&method, &path, req.uri().query());
    let caller = match (&h.tokens, bearer(&req)) {
        (None, _) => Ok(Some(Caller {
            who: ANONYMOUS.into(),
            role: Role::Admin,
        })),
        (Some(_), None) => Ok(None),
        (Some(tokens), Some(Ok(t))) => tokens.find(t).map(Some).ok_or(()),
        (Some(_), Some(Err(()))) => Err(()),
    };
    let response = match (&caller, need) {
        (_, None) => None,
        (Err(()), Some(_)) => Some(unauthorized("the bearer token is not known to this host")),
        (Ok(None), Some(_)) => Some(unauthorized(
            "this host needs a bearer token (Authorization: Bearer TOKEN; `--token` or $SKILLHOST_TOKEN for the client commands)",
        )),
        (Ok(Some(c)), Some(need)) if c.role < need => Some(
            ApiError::new(
                StatusCode::FORBIDDEN,
                "forbidden",
                format!(
                    "{method} {path} needs the {} role; `{}` has {}",
                    need.name(),
                    c.who,
                    c.role.name()
                ),
            )
            .into_response(),
        ),
        _ => None,
    };
    let caller = caller.ok().flatten();
    let response = match response {
        Some(mut r) => {
            // Read (and drop) a little of the refused request's body first — a client
            // still sending a small one would otherwise see the connection reset
            // instead of this answer — but no more than 64 KiB or 1 s: a refused
            // request must not hold its connection (and its slot) for the body timeout.
            // Then the connection is closed.
            let drain =
                axum::body::to_bytes(req.into_body(), REFUSED_DRAIN_BYTES.min(h.max_upload));
            let _ = tokio::time::timeout(REFUSED_DRAIN_TIME.min(h.body_timeout), drain).await;
            r.headers_mut()
                .insert(header::CONNECTION, HeaderValue::from_static("close"));
            r
        }
        None => {
            if let Some(c) = &caller {
                req.extensions_mut().insert(c.clone());
            }
            next.run(req).await
        }
    };
    let changes = !(method == Method::GET || method == Method::HEAD || method == Method::OPTIONS);
    if changes {
        let status = response.status().as_u16();
        // A refused request without a (known) token is counted, not recorded: a flood of
        // them must not push the real records out of the log.
        if caller.is_none() && status == StatusCode::UNAUTHORIZED.as_u16() {
            h.audit.refused(peer, &method, &target);
            return response;
        }
        let subject = response
            .extensions()
            .get::<crate::audit::Subject>()
            .map(|s| s.0.clone())
            .or_else(|| crate::audit::subject_of_path(&path));
        let record = AuditRecord {
            seq: 0,
            at: crate::audit::now(),
            who: caller
                .as_ref()
                .map_or_else(|| "unauthenticated".into(), |c| c.who.clone()),
            role: caller.as_ref().map(|c| c.role.name().to_string()),
            method: method.to_string(),
            path: crate::audit::cut_path(target),
            subject,
            status,
        };
        // Refusals are kept apart and counted per client and minute: a flood of them
        // cannot push accepted changes out of the log.
        if status >= 400 {
            h.audit.record_refusal(peer, record);
        } else {
            h.audit.record(record);
        }
    }
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = "# tokens\nread-only rrrrrrrrrrrrrrrrrrrr dashboard\n\noperator oooooooooooooooooooo\nadmin aaaaaaaaaaaaaaaaaaaa Ada Lovelace\n";

    #[test]
    fn a_token_file_names_roles_and_callers() {
        let t = Tokens::parse(FILE, "tokens").unwrap();
        assert_eq!(t.len(), 3);
        assert_eq!(
            t.find("rrrrrrrrrrrrrrrrrrrr"),
            Some(Caller {
                who: "dashboard".into(),
                role: Role::ReadOnly
            })
        );
        assert_eq!(
            t.find("oooooooooooooooooooo").unwrap().who,
            "operator (line 4)"
        );
        assert_eq!(t.find("aaaaaaaaaaaaaaaaaaaa").unwrap().who, "Ada Lovelace");
        assert_eq!(t.find("aaaaaaaaaaaaaaaaaaa"), None);
        assert_eq!(t.find(""), None);
        assert!(!format!("{t:?}").contains("aaaa"), "no token in Debug");
    }

    #[test]
    fn bad_token_files_are_refused_with_their_line() {
        let e = |text: &str| Tokens::parse(text, "f").unwrap_err().to_string();
        assert!(e("root xxxxxxxxxxxxxxxxxxxxxx").contains("f:1: unknown role `root`"));
        assert!(e("\nadmin short").contains("f:2: the token is shorter"));
        assert!(e("admin").contains("no token"));
        assert!(
            e("admin xxxxxxxxxxxxxxxxxxxxxx a\noperator xxxxxxxxxxxxxxxxxxxxxx b")
                .contains("twice")
        );
        assert!(e("# nothing\n").contains("no token"));
    }

    #[test]
    fn each_request_needs_its_role() {
        let r = |m: Method, p: &str, q: Option<&str>| required(&m, p, q);
        assert_eq!(r(Method::GET, "/health", None), None);
        assert_eq!(r(Method::GET, "/runs", None), Some(Role::ReadOnly));
        assert_eq!(r(Method::GET, "/audit", None), Some(Role::Admin));
        assert_eq!(r(Method::POST, "/goals", None), Some(Role::Operator));
        assert_eq!(
            r(Method::POST, "/skills", Some("activate=true")),
            Some(Role::Operator)
        );
        assert_eq!(
            r(
                Method::POST,
                "/skills",
                Some("activate=false&allow-downgrade=true")
            ),
            Some(Role::Admin)
        );
        assert_eq!(
            r(Method::DELETE, "/skills/a/1.0.0", None),
            Some(Role::Admin)
        );
        assert_eq!(r(Method::PATCH, "/health", None), Some(Role::Operator));
    }
}
