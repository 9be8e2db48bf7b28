//! The machine's programs and Debian packages: what the test suite and demos need
//! beyond cargo, installed with apt-get where the machine allows it.

use anyhow::{Context, Result, bail};
use std::process::Command;

/// Whether `program --version` runs.
pub fn has(program: &str) -> bool {
    Command::new(program).arg("--version").output().is_ok()
}

/// Whether we run as root (apt-get can install).
pub fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// Runs `cmd`, failing unless it exits 0.
pub fn run(cmd: &mut Command) -> Result<()> {
    let status = cmd
        .status()
        .with_context(|| format!("cannot run {:?}", cmd.get_program()))?;
    if !status.success() {
        bail!("{:?} failed ({status})", cmd.get_program());
    }
    Ok(())
}

/// Installs Debian `packages` with apt-get (refreshing the package lists if the first
/// attempt fails). `Ok(false)` when this machine cannot (not root, or no apt-get).
pub fn apt_install(packages: &[&str]) -> Result<bool> {
    if !(is_root() && has("apt-get")) {
        return Ok(false);
    }
    crate::step(&format!("installing {} (apt-get)", packages.join(" ")));
    let install = || {
        run(Command::new("apt-get")
            // No package may stop to ask a question.
            .env("DEBIAN_FRONTEND", "noninteractive")
            .args(["install", "-y", "-q"])
            .args(packages))
    };
    install().or_else(|_| {
        run(Command::new("apt-get").args(["update", "-q"]))?;
        install()
    })?;
    Ok(true)
}

/// `nats-server` (the fleet's tests and demo run real ones), installed from Debian's
/// package where missing.
pub fn ensure_nats_server() -> Result<()> {
    if has("nats-server") {
        return Ok(());
    }
    if apt_install(&["nats-server"])? && has("nats-server") {
        return Ok(());
    }
    bail!(
        "nats-server is missing and cannot be installed here (needs root and apt-get): install \
         the Debian package (`sudo apt-get install nats-server`) or a release from nats.io on PATH"
    )
}

/// Debian's Chromium and ChromeDriver (the console's tests drive a real browser),
/// installed where missing.
pub fn ensure_chromium() -> Result<()> {
    let program = |var: &str, name: &str| std::env::var(var).unwrap_or_else(|_| name.into());
    let ready =
        || has(&program("CHROMIUM", "chromium")) && has(&program("CHROMEDRIVER", "chromedriver"));
    if ready() {
        return Ok(());
    }
    if apt_install(&["chromium", "chromium-driver"])? && ready() {
        return Ok(());
    }
    bail!(
        "chromium and chromedriver are missing and cannot be installed here (needs root and \
         apt-get): install Debian's packages (`sudo apt-get install chromium chromium-driver`), \
         or set CHROMIUM and CHROMEDRIVER to a Chromium and its matching driver"
    )
}
