//! rustls's crypto provider for the TLS of `serve --tls-cert` and the client's
//! `https://` (also included by `tests/hardening.rs`, so it needs nothing but rustls).

/// rustls's `ring` provider (aws-lc-rs, rustls's post-quantum default, needs cmake to
/// build).
#[allow(
    deprecated,
    reason = "deprecated only for lacking post-quantum key exchange; aws-lc-rs needs cmake"
)]
pub(crate) fn ring_provider() -> rustls::crypto::CryptoProvider {
    rustls::crypto::ring::default_provider()
}
