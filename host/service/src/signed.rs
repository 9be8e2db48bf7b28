//! The signature requirement (`serve --require-signed`, docs/signing.md): uploads carry
//! their minisign signature base64-encoded in the `skillhost-signature` header; files
//! (the library, `--watch`) carry it next to them as `FILE.wasm.minisig`.

use crate::error::ApiError;
use crate::{Event, Host};
use axum::http::{HeaderMap, StatusCode};
use base64::Engine as _;
use skillhost_signing::{SigningError, Verified};

/// The upload header with the signature (base64 of the `.minisig` file).
pub const SIGNATURE_HEADER: &str = "skillhost-signature";

/// The signature text of an upload, if it has one.
pub(crate) fn from_headers(headers: &HeaderMap) -> Result<Option<String>, ApiError> {
    let Some(value) = headers.get(SIGNATURE_HEADER) else {
        return Ok(None);
    };
    let decoded = base64::engine::general_purpose::STANDARD
        .decode(value.as_bytes())
        .map_err(|e| ApiError::malformed(format!("{SIGNATURE_HEADER}: not base64: {e}")))?;
    String::from_utf8(decoded)
        .map(Some)
        .map_err(|_| ApiError::malformed(format!("{SIGNATURE_HEADER}: not a minisign signature")))
}

impl Host {
    /// With signatures required, checks `signature` over `component` (else passes).
    /// A refusal is sent as a `rejected` event and answered 422 `unsigned`,
    /// `untrusted-key` or `bad-signature`.
    pub fn check_signature(
        &self,
        component: &[u8],
        signature: Option<&str>,
    ) -> Result<Option<Verified>, ApiError> {
        let Some(keys) = &self.trusted else {
            return Ok(None);
        };
        keys.verify(component, signature).map(Some).map_err(|e| {
            self.events.send(Event::Rejected {
                reason: e.to_string(),
            });
            let code = match e {
                SigningError::Unsigned => "unsigned",
                SigningError::UntrustedKey { .. } => "untrusted-key",
                _ => "bad-signature",
            };
            ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, code, e.to_string())
        })
    }
}
