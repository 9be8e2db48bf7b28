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

/// The language the skill is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Lang {
    /// Rust, with the skillhost SDK (`cargo build --release --target wasm32-wasip2`).
    Rust,
    /// Python, with skillhost's Python SDK, built by componentize-py.
    Python,
}

/// The componentize-py release the Python template is built and tested with.
pub const COMPONENTIZE_PY: &str = "0.25.1";

/// Arguments of `skillhost new`.
#[derive(clap::Args)]
pub struct Args {
    /// The skill's name, kebab-case (`fetch-tray`): the directory, the crate and the
    /// name in its descriptor.
    name: String,
    /// Which kind of skill to start from [default: manipulation in Rust, sensing in
    /// Python, the only kind the Python SDK has the procedures for].
    #[arg(long, value_enum)]
    kind: Option<Kind>,
    /// The language.
    #[arg(long, value_enum, default_value = "rust")]
    lang: Lang,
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

/// Files every Rust project gets: (path in the project, template).
const COMMON: [(&str, &str); 5] = [
    ("Cargo.toml", include_str!("../templates/Cargo.toml.tmpl")),
    ("README.md", include_str!("../templates/README.md.tmpl")),
    (".gitignore", include_str!("../templates/gitignore")),
    ("test.sh", include_str!("../templates/test.sh")),
    ("scenario.toml", include_str!("../templates/scenario.toml")),
];

/// A Python project's files: the sensing skill, its cases (the Rust template's) and
/// the common scenario.
const PYTHON: [(&str, &str); 6] = [
    ("app.py", include_str!("../templates/python/app.py")),
    (
        "README.md",
        include_str!("../templates/python/README.md.tmpl"),
    ),
    (".gitignore", include_str!("../templates/python/gitignore")),
    ("test.sh", include_str!("../templates/python/test.sh")),
    ("scenario.toml", include_str!("../templates/scenario.toml")),
    (
        "conformance.toml",
        include_str!("../templates/sensing/conformance.toml"),
    ),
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
    let kind = match (args.lang, args.kind) {
        (Lang::Rust, k) => k.unwrap_or(Kind::Manipulation),
        (Lang::Python, None | Some(Kind::Sensing)) => Kind::Sensing,
        (Lang::Python, Some(k)) => bail!(
            "--lang python has a sensing template only (the Python SDK has the survey procedure, not yet the pick or drive ones); --kind {} is for Rust",
            format!("{k:?}").to_lowercase()
        ),
    };
    let (summary, exec_args, notes) = kind_text(kind);
    let notes = match args.lang {
        Lang::Rust => notes.to_string(),
        Lang::Python => {
            "`app.py` uses `skillhost_sdk.survey.survey`; to look for something else, call \
`skillhost_sdk.perception.observe(region, probes)` with probe points where the model has things: \
each probe says whether it was visible, out of view or occluded, and only what was visible and \
not detected may be forgotten."
                .to_string()
        }
    };
    let project = format!("{:?}", args.lang).to_lowercase();
    let crate_name = args.name.replace('-', "_");
    let fill = |t: &str| {
        t.replace("{{name}}", &args.name)
            .replace("{{type}}", &type_name(&args.name))
            .replace("{{crate}}", &crate_name)
            .replace("{{summary}}", summary)
            .replace("{{summary_lower}}", &summary.to_lowercase())
            .replace("{{exec_args}}", exec_args)
            .replace("{{kind_notes}}", &notes)
            .replace("{{sdk_version}}", SDK_VERSION)
            .replace(
                "{{sdk_path}}",
                &sdk.display().to_string().replace('\\', "/"),
            )
            .replace(
                "{{sdk_python_path}}",
                &sdk.join("python").display().to_string(),
            )
            .replace("{{wit_path}}", &sdk.join("wit").display().to_string())
            .replace("{{componentize_py}}", COMPONENTIZE_PY)
    };
    let files: Vec<(&str, &str)> = match args.lang {
        Lang::Rust => COMMON
            .iter()
            .chain(kind_files(kind).iter())
            .copied()
            .collect(),
        Lang::Python => PYTHON.to_vec(),
    };
    if args.lang == Lang::Python && !sdk.join("python/skillhost_sdk/__init__.py").exists() {
        bail!(
            "{}: no python/skillhost_sdk in it (the Python SDK)",
            sdk.display()
        );
    }
    for (path, template) in files {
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
        "created {} ({} {project} skill `{}`, SDK {SDK_VERSION} from {})",
        dir.display(),
        format!("{kind:?}").to_lowercase(),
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
