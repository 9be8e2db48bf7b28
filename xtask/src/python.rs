//! Python skills: componentize-py in a virtual environment of its own under
//! target/python/ (installed there on first use), and the shipped Python skills
//! (plugins/python/*/app.py) built into target/python-skills/.

use crate::system::{apt_install, has, is_root, run};
use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The componentize-py release the Python SDK and skills are built and tested with.
pub const COMPONENTIZE_PY: &str = "0.25.1";

/// The virtual environment's `componentize-py`, installed if missing or of another
/// version.
pub fn componentize_py(root: &Path) -> Result<PathBuf> {
    let venv = root.join("target/python");
    let exe = venv.join("bin/componentize-py");
    let version = |exe: &Path| {
        Command::new(exe)
            .arg("--version")
            .output()
            .ok()
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    if version(&exe).as_deref() == Some(&format!("componentize-py {COMPONENTIZE_PY}")) {
        return Ok(exe);
    }
    crate::step(&format!(
        "installing componentize-py {COMPONENTIZE_PY} into {} (Python skills)",
        venv.display()
    ));
    if !venv.join("bin/pip").exists() && !make_venv(&venv)? {
        // Debian's python3 has no venv module until python3-venv is installed.
        apt_install(&["python3-venv", "python3-pip"])?;
        if !make_venv(&venv)? {
            bail!(
                "cannot create a Python virtual environment in {}: install Python 3 with its venv module \
                 (Debian/Ubuntu: `apt-get install python3-venv`), or put componentize-py {COMPONENTIZE_PY} at {}",
                venv.display(),
                exe.display()
            );
        }
    }
    run(Command::new(venv.join("bin/pip")).args([
        "install",
        "--quiet",
        "--disable-pip-version-check",
        &format!("componentize-py=={COMPONENTIZE_PY}"),
    ]))
    .context("cannot install componentize-py from PyPI")?;
    Ok(exe)
}

/// Python packages the test suite uses as independent implementations of what we
/// implement, each with the module it is imported as: Eclipse Cyclone DDS, a ROS 2 peer
/// that is not ours (host/cli/tests/ros2.rs), and Foxglove's MCAP reader with its ROS 2
/// CDR decoder, which reads our recordings back (host/cli/tests/record.rs).
pub const TEST_PACKAGES: [(&str, &str); 3] = [
    ("cyclonedds==11.0.1", "cyclonedds"),
    ("mcap==1.6.0", "mcap"),
    ("mcap-ros2-support==0.6.0", "mcap_ros2"),
];

/// Installs [`TEST_PACKAGES`] into the virtual environment (made by
/// [`componentize_py`]) where an import fails.
pub fn ensure_test_packages(root: &Path) -> Result<()> {
    // The same environment, made if missing.
    componentize_py(root)?;
    let venv = root.join("target/python");
    let python = venv.join("bin/python3");
    let missing: Vec<&str> = TEST_PACKAGES
        .into_iter()
        .filter(|(_, module)| {
            !Command::new(&python)
                .args(["-c", &format!("import {module}")])
                .output()
                .is_ok_and(|o| o.status.success())
        })
        .map(|(requirement, _)| requirement)
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    crate::step(&format!(
        "installing {} into {} (the tests' independent peers)",
        missing.join(" "),
        venv.display()
    ));
    run(Command::new(venv.join("bin/pip"))
        .args(["install", "--quiet", "--disable-pip-version-check"])
        .args(&missing))
    .with_context(|| format!("cannot install {} from PyPI", missing.join(" ")))
}

fn make_venv(venv: &Path) -> Result<bool> {
    let Some(python) = ["python3", "python"].into_iter().find(|p| has(p)) else {
        if is_root() && has("apt-get") {
            return Ok(false);
        }
        bail!(
            "no python3 on PATH: install Python 3 (Debian/Ubuntu: `apt-get install python3 python3-venv`)"
        );
    };
    let _ = std::fs::remove_dir_all(venv);
    Ok(Command::new(python)
        .args(["-m", "venv"])
        .arg(venv)
        .output()
        .is_ok_and(|o| o.status.success()))
}

/// The newest modification time of the files under `dir` with extension `ext`.
fn newest(dir: &Path, ext: &str) -> Option<std::time::SystemTime> {
    let mut best = None;
    for e in std::fs::read_dir(dir).ok()?.flatten() {
        let p = e.path();
        let t = if p.is_dir() {
            newest(&p, ext)
        } else if p.extension().is_some_and(|x| x == ext) {
            e.metadata().and_then(|m| m.modified()).ok()
        } else {
            None
        };
        best = best.max(t);
    }
    best
}

/// Builds every plugins/python/<name>/app.py into target/python-skills/<name>.wasm
/// (skipped when the component is newer than the skill, the Python SDK and the WIT).
pub fn build_skills(root: &Path) -> Result<()> {
    let dirs: Vec<PathBuf> = match std::fs::read_dir(root.join("plugins/python")) {
        Ok(rd) => {
            let mut v: Vec<PathBuf> = rd
                .flatten()
                .map(|e| e.path())
                .filter(|p| p.join("app.py").exists())
                .collect();
            v.sort();
            v
        }
        Err(_) => return Ok(()),
    };
    let out_dir = root.join("target/python-skills");
    std::fs::create_dir_all(&out_dir)?;
    let inputs = [
        newest(&root.join("sdk/python"), "py"),
        newest(&root.join("wit"), "wit"),
    ]
    .into_iter()
    .max()
    .flatten();
    let mut exe = None;
    for dir in &dirs {
        let name = dir
            .file_name()
            .expect("a directory")
            .to_string_lossy()
            .to_string();
        let out = out_dir.join(format!("{name}.wasm"));
        let built = std::fs::metadata(&out).and_then(|m| m.modified()).ok();
        if built.is_some() && built >= inputs.max(newest(dir, "py")) {
            continue;
        }
        let exe = match &exe {
            Some(e) => e,
            None => exe.insert(componentize_py(root)?),
        };
        crate::step(&format!(
            "building the Python skill {name} (componentize-py)"
        ));
        run(Command::new(exe)
            .current_dir(root)
            .args([
                "-d",
                "wit",
                "-w",
                "skill-plugin",
                "componentize",
                "--stub-wasi",
                "app",
                "-p",
            ])
            .arg(dir)
            .args(["-p", "sdk/python", "-o"])
            .arg(&out))?;
    }
    eprintln!("    {} Python skills in target/python-skills/", dirs.len());
    Ok(())
}
