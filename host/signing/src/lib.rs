//! Signed skill components (docs/signing.md).
//!
//! The scheme is [minisign](https://jedisct1.github.io/minisign/)'s: an Ed25519 key
//! pair, and for each component a detached signature file `FILE.wasm.minisig` over the
//! component's BLAKE2b-512 hash, with a signed "trusted comment". A host started with
//! `--require-signed --trusted-key KEY.pub` loads only components whose signature
//! verifies with one of its keys; the `minisign` tool makes and checks the same files
//! (`minisign -Vm FILE.wasm -p KEY.pub`).

#![deny(missing_docs)]

use minisign::{KeyPair, PublicKey, PublicKeyBox, SecretKey, SecretKeyBox, SignatureBox};
use std::io::Cursor;
use std::path::{Path, PathBuf};

/// The file a component's signature is kept in: `FILE.wasm.minisig`.
pub fn signature_path(component: &Path) -> PathBuf {
    let mut name = component.as_os_str().to_owned();
    name.push(".minisig");
    PathBuf::from(name)
}

/// Why a signature or key was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SigningError {
    /// Signatures are required and the component has none.
    #[error(
        "unsigned: this host accepts only components signed by a trusted key (sign it with `skillhost sign --key KEY.key FILE.wasm` and upload FILE.wasm.minisig with it)"
    )]
    Unsigned,
    /// The signature is not a minisign signature.
    #[error("the signature is not a minisign signature: {0}")]
    Malformed(String),
    /// Signed, but by a key this host does not trust.
    #[error("signed by key {key}, which this host does not trust (trusted: {trusted})")]
    UntrustedKey {
        /// The signature's key id.
        key: String,
        /// The trusted key ids.
        trusted: String,
    },
    /// The signature does not verify: the component (or the signed comment) was changed
    /// after signing.
    #[error(
        "the signature by key {key} does not match the component: it was changed after signing ({reason})"
    )]
    Tampered {
        /// The signature's key id.
        key: String,
        /// What failed.
        reason: String,
    },
    /// A key file could not be read or written.
    #[error("{path}: {message}")]
    KeyFile {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// A key id as minisign prints it (16 upper-case hex digits).
fn key_id(keynum: &[u8]) -> String {
    let mut n = [0u8; 8];
    n.copy_from_slice(&keynum[..8]);
    format!("{:016X}", u64::from_le_bytes(n))
}

fn key_file(path: &Path, message: impl std::fmt::Display) -> SigningError {
    SigningError::KeyFile {
        path: path.display().to_string(),
        message: message.to_string(),
    }
}

/// A verified signature.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Verified {
    /// The id of the key that signed.
    pub key: String,
    /// The signed comment.
    pub comment: String,
}

/// The public keys a host trusts.
#[derive(Debug, Clone, Default)]
pub struct TrustedKeys {
    keys: Vec<PublicKey>,
}

impl TrustedKeys {
    /// Reads minisign public key files (`KEY.pub`, as `skillhost keygen` or `minisign -G`
    /// write them).
    pub fn load(paths: &[PathBuf]) -> Result<TrustedKeys, SigningError> {
        let mut keys = Vec::new();
        for p in paths {
            let text = std::fs::read_to_string(p).map_err(|e| key_file(p, e))?;
            let key = PublicKeyBox::from_string(&text)
                .and_then(PublicKeyBox::into_public_key)
                .map_err(|e| key_file(p, format!("not a minisign public key: {e}")))?;
            keys.push(key);
        }
        Ok(TrustedKeys { keys })
    }

    /// The trusted key ids.
    pub fn ids(&self) -> Vec<String> {
        self.keys.iter().map(|k| key_id(k.keynum())).collect()
    }

    /// Checks `signature` (a `.minisig` file's text) over `component`.
    pub fn verify(
        &self,
        component: &[u8],
        signature: Option<&str>,
    ) -> Result<Verified, SigningError> {
        let text = signature.ok_or(SigningError::Unsigned)?;
        let sig =
            SignatureBox::from_string(text).map_err(|e| SigningError::Malformed(e.to_string()))?;
        let key = key_id(sig.keynum());
        let Some(pk) = self.keys.iter().find(|k| k.keynum() == sig.keynum()) else {
            return Err(SigningError::UntrustedKey {
                key,
                trusted: self.ids().join(", "),
            });
        };
        // Legacy (non-prehashed) signatures are refused: only the current format.
        minisign::verify(pk, &sig, Cursor::new(component), true, false, false).map_err(|e| {
            SigningError::Tampered {
                key: key.clone(),
                reason: e.to_string(),
            }
        })?;
        let comment = sig
            .trusted_comment()
            .map_err(|e| SigningError::Malformed(e.to_string()))?;
        Ok(Verified { key, comment })
    }
}

/// Writes a new key pair: `BASE.pub` (give it to hosts) and `BASE.key` (the secret key,
/// unencrypted, owner-only permissions; keep it like a password). Refuses to overwrite.
/// The key id.
pub fn keygen(base: &Path) -> Result<String, SigningError> {
    let (public, secret) = (base.with_extension("pub"), base.with_extension("key"));
    for p in [&public, &secret] {
        if p.exists() {
            return Err(key_file(p, "exists already; not overwritten"));
        }
    }
    let pair = KeyPair::generate_unencrypted_keypair().map_err(|e| key_file(base, e))?;
    let id = key_id(pair.pk.keynum());
    let pk_text = pair
        .pk
        .to_box()
        .map_err(|e| key_file(&public, e))?
        .into_string();
    let sk_text = pair
        .sk
        .to_box(Some(&format!("skillhost secret key {id}")))
        .map_err(|e| key_file(&secret, e))?
        .into_string();
    write_private(&secret, &sk_text)?;
    std::fs::write(&public, pk_text).map_err(|e| key_file(&public, e))?;
    Ok(id)
}

fn write_private(path: &Path, text: &str) -> Result<(), SigningError> {
    use std::io::Write as _;
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create_new(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::mode(&mut options, 0o600);
    let mut f = options.open(path).map_err(|e| key_file(path, e))?;
    f.write_all(text.as_bytes()).map_err(|e| key_file(path, e))
}

/// Signs `component` with the secret key in `key` (a `.key` file from [`keygen`]);
/// the `.minisig` text. `comment` is signed too (e.g. the file name and skill).
pub fn sign(key: &Path, component: &[u8], comment: &str) -> Result<String, SigningError> {
    let text = std::fs::read_to_string(key).map_err(|e| key_file(key, e))?;
    let sk: SecretKey = SecretKeyBox::from_string(&text)
        .and_then(SecretKeyBox::into_unencrypted_secret_key)
        .map_err(|e| key_file(key, format!("not an unencrypted minisign secret key: {e}")))?;
    let pk = PublicKey::from_secret_key(&sk).map_err(|e| key_file(key, e))?;
    let sig = minisign::sign(
        Some(&pk),
        &sk,
        Cursor::new(component),
        Some(comment),
        Some(&format!(
            "signature from skillhost key {}",
            key_id(pk.keynum())
        )),
    )
    .map_err(|e| key_file(key, e))?;
    Ok(sig.into_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(dir: &Path, name: &str) -> (PathBuf, String) {
        let base = dir.join(name);
        let id = keygen(&base).unwrap();
        (base, id)
    }

    #[test]
    fn signatures_verify_only_for_the_signed_bytes_and_trusted_keys() {
        let dir = std::env::temp_dir().join(format!("skillhost-signing-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let (ops, ops_id) = keys(&dir, "ops");
        let (other, _) = keys(&dir, "other");
        assert!(keygen(&ops).is_err(), "no overwriting");
        let trusted = TrustedKeys::load(&[ops.with_extension("pub")]).unwrap();
        assert_eq!(trusted.ids(), std::slice::from_ref(&ops_id));

        let component = b"\0asm component bytes".to_vec();
        let sig = sign(&ops.with_extension("key"), &component, "pick-up 1.0.0").unwrap();
        let ok = trusted.verify(&component, Some(&sig)).unwrap();
        assert_eq!(
            (ok.key.as_str(), ok.comment.as_str()),
            (ops_id.as_str(), "pick-up 1.0.0")
        );

        assert_eq!(
            trusted.verify(&component, None),
            Err(SigningError::Unsigned)
        );
        let mut changed = component.clone();
        changed[5] ^= 1;
        assert!(matches!(
            trusted.verify(&changed, Some(&sig)),
            Err(SigningError::Tampered { .. })
        ));
        let by_other = sign(&other.with_extension("key"), &component, "x").unwrap();
        assert!(matches!(
            trusted.verify(&component, Some(&by_other)),
            Err(SigningError::UntrustedKey { .. })
        ));
        // The signed comment cannot be edited either.
        let forged = sig.replace("pick-up 1.0.0", "pick-up 9.9.9");
        assert!(matches!(
            trusted.verify(&component, Some(&forged)),
            Err(SigningError::Tampered { .. })
        ));
        assert!(matches!(
            trusted.verify(&component, Some("garbage")),
            Err(SigningError::Malformed(_))
        ));
        let e = TrustedKeys::load(&[ops.with_extension("key")]).unwrap_err();
        assert!(e.to_string().contains("not a minisign public key"), "{e}");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt as _;
            let mode = std::fs::metadata(ops.with_extension("key"))
                .unwrap()
                .permissions()
                .mode();
            assert_eq!(mode & 0o777, 0o600);
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
