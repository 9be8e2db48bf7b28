//! `skillhost keygen` and `skillhost sign` (docs/signing.md).

use anyhow::Context as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `skillhost keygen`.
#[derive(clap::Args)]
pub struct KeygenArgs {
    /// Where to write the pair: BASE.pub (for hosts' --trusted-key) and BASE.key (the
    /// secret key, owner-only; keep it safe). Existing files are not overwritten.
    base: PathBuf,
}

/// Arguments of `skillhost sign`.
#[derive(clap::Args)]
pub struct SignArgs {
    /// The secret key (BASE.key from `skillhost keygen`).
    #[arg(long)]
    key: PathBuf,
    /// Components to sign; each gets FILE.wasm.minisig next to it.
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

pub fn keygen(a: &KeygenArgs) -> anyhow::Result<ExitCode> {
    let id = skillhost_signing::keygen(&a.base)?;
    println!(
        "key {id}: public {} (give it to hosts: serve --require-signed --trusted-key), secret {} (keep it safe)",
        a.base.with_extension("pub").display(),
        a.base.with_extension("key").display()
    );
    Ok(ExitCode::SUCCESS)
}

pub fn sign(a: &SignArgs) -> anyhow::Result<ExitCode> {
    for f in &a.files {
        let bytes = std::fs::read(f).with_context(|| format!("cannot read {}", f.display()))?;
        let name = f
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let comment = format!(
            "file:{name} sha256:{}",
            skillhost_runtime::cache::digest(&bytes)
        );
        let sig = skillhost_signing::sign(&a.key, &bytes, &comment)?;
        let out = skillhost_signing::signature_path(f);
        std::fs::write(&out, sig).with_context(|| format!("cannot write {}", out.display()))?;
        println!("{}", out.display());
    }
    Ok(ExitCode::SUCCESS)
}
