//! `skillhost new`: a standalone skill project — a skill, its conformance cases and
//! scenario, a README and a test script — that builds with plain
//! `cargo build --release --target wasm32-wasip2` outside any workspace.

use anyhow::{Context as _, bail};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// What the skill does; each kind is a working skill to start from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// Picks up an object (the SDK's pick: re-detect, grasp, lift, self-check).
    Manipulation,
    /// Drives to a location's approach pose (the SDK's drive, load raised first).
    Mobile,
    /// Counts what is at a location and corrects the world model by the coverage rule.
    Sensing,
}

/// Arguments of `skillhost new`.
#[derive(clap::Args)]
pub struct Args {
    /// The skill's name, kebab-case (`fetch-tray`): the directory, the crate and the
    /// name in its descriptor.
    name: String,
    /// Which kind of skill to start from.
    #[arg(long, value_enum, default_value = "manipulation")]
    kind: Kind,
    /// Where to create the project [default: ./NAME]; it must not exist yet.
    #[arg(long)]
    dir: Option<PathBuf>,
    /// The skillhost SDK to depend on: the path of a skillhost checkout's `sdk/`
    /// [default: the SDK of the checkout this binary was built from].
    #[arg(long)]
    sdk: Option<PathBuf>,
}

/// The SDK's version: the WIT package's, which the SDK follows.
const SDK_VERSION: &str = skillhost_runtime::PACKAGE_VERSION;

/// Files every project gets: (path in the project, template).
const COMMON: [(&str, &str); 5] = [
    ("Cargo.toml", include_str!("../templates/Cargo.toml.tmpl")),
    ("README.md", include_str!("../templates/README.md.tmpl")),
    (".gitignore", include_str!("../templates/gitignore")),
    ("test.sh", include_str!("../templates/test.sh")),
    ("scenario.toml", include_str!("../templates/scenario.toml")),
];

/// The skill and its cases, per kind.
fn kind_files(kind: Kind) -> [(&'static str, &'static str); 2] {
    match kind {
        Kind::Manipulation => [
            (
                "src/lib.rs",
                include_str!("../templates/manipulation/lib.rs"),
            ),
            (
                "conformance.toml",
                include_str!("../templates/manipulation/conformance.toml"),
            ),
        ],
        Kind::Mobile => [
            ("src/lib.rs", include_str!("../templates/mobile/lib.rs")),
            (
                "conformance.toml",
                include_str!("../templates/mobile/conformance.toml"),
            ),
        ],
        Kind::Sensing => [
            ("src/lib.rs", include_str!("../templates/sensing/lib.rs")),
            (
                "conformance.toml",
                include_str!("../templates/sensing/conformance.toml"),
            ),
        ],
    }
}

/// Per kind: (summary, `exec` arguments, what to change).
fn kind_text(kind: Kind) -> (&'static str, &'static str, &'static str) {
    match kind {
        Kind::Manipulation => (
            "Pick up an object from where it stands",
            "--arg object=BOX-2",
            "`src/lib.rs` uses the SDK's `pick` procedure as it is; its building blocks \
(`pick::grasps`, `pick::reachable`, `pick::approach`, `place::free_slot`, …) are public, \
so a new grasp strategy replaces one step and keeps the rest.",
        ),
        Kind::Mobile => (
            "Drive to a location's approach pose",
            "--arg to=SHELF",
            "`src/lib.rs` drives with `mobile::drive_to`; `mobile::approach_pose`, \
`mobile::raise_to_carry_height` and `mobile::within_robot_at` are the pieces, to drive \
somewhere else (a pose next to an item, a docking station) the same way.",
        ),
        Kind::Sensing => (
            "Count the items at a location without forgetting what it could not see",
            "--arg location=WORKSTATION",
            "`src/lib.rs` uses `survey::survey`; to look for something else, call \
`perception::observe` with probe points where the model has things: each probe says \
whether it was visible, out of view or occluded, and only what was visible and not \
detected may be forgotten.",
        ),
    }
}

/// `fetch-tray` → `FetchTray`.
fn type_name(name: &str) -> String {
    name.split('-')
        .map(|w| {
            let mut c = w.chars();
            c.next()
                .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                .unwrap_or_default()
        })
        .collect()
}

/// Whether `name` is a kebab-case skill name that is also a valid crate and type name.
fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 64
        && name.starts_with(|c: char| c.is_ascii_lowercase())
        && !name.ends_with('-')
        && !name.contains("--")
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
}

/// The SDK directory of the checkout this binary was built from, if it is still there.
fn checkout_sdk() -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sdk");
    p.join("Cargo.toml")
        .exists()
        .then(|| p.canonicalize().ok())
        .flatten()
}

/// Runs `skillhost new`.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    if !valid_name(&args.name) {
        bail!(
            "`{}` is not a skill name: use kebab-case, a-z, 0-9 and single `-`, starting with a letter (e.g. `fetch-tray`)",
            args.name
        );
    }
    let sdk = match &args.sdk {
        Some(p) => p
            .canonicalize()
            .with_context(|| format!("--sdk {}: no such directory", p.display()))?,
        None => checkout_sdk().context(
            "this binary's skillhost checkout has no sdk/ any more: pass --sdk PATH/TO/skillhost/sdk",
        )?,
    };
    if !sdk.join("Cargo.toml").exists() {
        bail!(
            "--sdk {}: no Cargo.toml in it (the SDK is skillhost's sdk/ directory)",
            sdk.display()
        );
    }
    let dir = args
        .dir
        .clone()
        .unwrap_or_else(|| PathBuf::from(&args.name));
    if dir.exists() {
        bail!(
            "{} exists already; choose another name or --dir",
            dir.display()
        );
    }
    let (summary, exec_args, notes) = kind_text(args.kind);
    let crate_name = args.name.replace('-', "_");
    let fill = |t: &str| {
        t.replace("{{name}}", &args.name)
            .replace("{{type}}", &type_name(&args.name))
            .replace("{{crate}}", &crate_name)
            .replace("{{summary}}", summary)
            .replace("{{summary_lower}}", &summary.to_lowercase())
            .replace("{{exec_args}}", exec_args)
            .replace("{{kind_notes}}", notes)
            .replace("{{sdk_version}}", SDK_VERSION)
            .replace(
                "{{sdk_path}}",
                &sdk.display().to_string().replace('\\', "/"),
            )
    };
    for (path, template) in COMMON.iter().chain(kind_files(args.kind).iter()) {
        let out = dir.join(path);
        if let Some(parent) = out.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("cannot create {}", parent.display()))?;
        }
        std::fs::write(&out, fill(template))
            .with_context(|| format!("cannot write {}", out.display()))?;
    }
    make_executable(&dir.join("test.sh"))?;
    println!(
        "created {} ({} skill `{}`, SDK {SDK_VERSION} from {})",
        dir.display(),
        format!("{:?}", args.kind).to_lowercase(),
        args.name,
        sdk.display()
    );
    println!(
        "next:\n  cd {}\n  ./test.sh      # build, then its conformance cases on both robots",
        dir.display()
    );
    Ok(ExitCode::SUCCESS)
}

#[cfg(unix)]
fn make_executable(path: &Path) -> anyhow::Result<()> {
    use std::os::unix::fs::PermissionsExt as _;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))
        .with_context(|| format!("cannot make {} executable", path.display()))
}

#[cfg(not(unix))]
fn make_executable(_: &Path) -> anyhow::Result<()> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_types_and_bad_names_are_refused() {
        assert_eq!(type_name("fetch-tray"), "FetchTray");
        assert_eq!(type_name("count2-at"), "Count2At");
        for bad in [
            "",
            "Fetch",
            "fetch_tray",
            "-x",
            "x-",
            "a--b",
            "9lives",
            "sp ace",
        ] {
            assert!(!valid_name(bad), "{bad:?}");
        }
        assert!(valid_name("fetch-tray"));
    }
}
