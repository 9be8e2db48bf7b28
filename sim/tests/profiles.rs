//! Robot profile files: the shipped ones load, and a broken one says which file and
//! field is wrong and why, for every kind of mistake a profile author makes.

use skillhost_sim::Profile;
use std::path::{Path, PathBuf};

fn shipped(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("profiles")
        .join(file)
}

/// The shipped PR2-like profile with `edit` applied, loaded from a temporary directory
/// next to a copy of its URDF; the error's text.
fn load_edited(name: &str, edit: impl Fn(String) -> String) -> String {
    let dir = std::env::temp_dir().join(format!("skillhost-profile-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(shipped("pr2.urdf"), dir.join("pr2.urdf")).unwrap();
    let text = edit(std::fs::read_to_string(shipped("pr2.toml")).unwrap());
    let path = dir.join("mine.toml");
    std::fs::write(&path, text).unwrap();
    let e = Profile::named(path.to_str().unwrap()).expect_err(name);
    e.to_string()
}

#[test]
fn the_shipped_profiles_load_by_name_and_by_path() {
    for name in ["pr2", "little-helper"] {
        let p = Profile::named(name).unwrap();
        assert_eq!(p.name, name);
        let by_path = Profile::named(shipped(&format!("{name}.toml")).to_str().unwrap()).unwrap();
        assert_eq!((by_path.name, by_path.chain.dof()), (p.name, 7));
    }
}

/// A change to a profile file's text.
type Edit = fn(String) -> String;

#[test]
fn a_broken_profile_names_the_file_the_field_and_what_is_wrong() {
    let cases: [(&str, Edit, &str); 8] = [
        (
            "nan",
            |t| t.replace("max_lin_vel = 0.55", "max_lin_vel = nan"),
            "base.max_lin_vel: must be finite and > 0",
        ),
        (
            "ranges",
            |t| t.replace("max_range = 3.0", "max_range = 0.2"),
            "sensor.max_range: ranges must be finite, min_range >= 0 and max_range > min_range",
        ),
        (
            "forces",
            |t| t.replace("max_force = 100.0", "max_force = 5.0"),
            "gripper.max_force: must be finite, > 0 and >= min_force",
        ),
        (
            "radii",
            |t| {
                t.replace(
                    "link_radius = [0.0, 0.0, 0.09, 0.0, 0.07, 0.0, 0.0]",
                    "link_radius = [0.1]",
                )
            },
            "arm.link_radius: has 1 entries; the chain has 7 joints",
        ),
        (
            "home",
            |t| t.replace("home = [-0.5, 1.0,", "home = [-9.5, 1.0,"),
            "arm.home: value -9.5 is outside the limits of `r_shoulder_pan_joint`",
        ),
        (
            "unknown field",
            |t| t.replace("[gripper]", "[gripper]\ncolour = 1"),
            "unknown field `colour`",
        ),
        (
            "urdf",
            |t| t.replace("urdf = \"pr2.urdf\"", "urdf = \"missing.urdf\""),
            "missing.urdf",
        ),
        (
            "tool",
            |t| {
                t.replace(
                    "tool_link = \"r_gripper_tool_frame\"",
                    "tool_link = \"nose\"",
                )
            },
            "no joint chain from `base_footprint` to `nose`",
        ),
    ];
    for (name, edit, want) in cases {
        let e = load_edited(&name.replace(' ', "-"), edit);
        assert!(
            e.contains("mine.toml") || e.contains(".urdf"),
            "{name}: no file in {e}"
        );
        assert!(e.contains(want), "{name}: {want:?} not in {e}");
    }
}
