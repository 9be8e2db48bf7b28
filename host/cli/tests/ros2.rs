//! `skillhost sim ros2` as a ROS 2 robot, checked by an implementation that is not ours:
//! Eclipse Cyclone DDS (the `cyclonedds` Python package that `cargo xtask test` installs
//! into target/python), with the standard message types written in its IDL, talking to
//! the simulator as an rmw_cyclonedds node would (tests/ros2/cyclone_probe.py).

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};

/// The simulator's process; killed when dropped.
struct Sim(Child);

impl Drop for Sim {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A DDS domain of this test's own (tests run in parallel, and other machines' peers
/// may share the network): 100 to 199 by process id.
fn domain() -> u16 {
    100 + (std::process::id() % 100) as u16
}

/// The virtual environment's Python with Cyclone DDS, or a panic that says how to get it.
fn python() -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/python/bin/python3");
    let ok = Command::new(&p)
        .args(["-c", "import cyclonedds"])
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        ok,
        "{} cannot import cyclonedds: run `cargo xtask test`, which installs it",
        p.display()
    );
    p
}

/// Starts `skillhost sim ros2` with `args` and waits for its first line.
fn sim(args: &[&str]) -> Sim {
    let mut child = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["sim", "ros2"])
        .args(args)
        .stdout(Stdio::piped())
        .spawn()
        .expect("starts");
    let mut out = child.stdout.take().unwrap();
    let mut line = Vec::new();
    let mut byte = [0u8; 1];
    while std::io::Read::read(&mut out, &mut byte).unwrap() == 1 && byte[0] != b'\n' {
        line.push(byte[0]);
    }
    let line = String::from_utf8_lossy(&line);
    assert!(line.contains("as a ROS 2 robot"), "{line}");
    Sim(child)
}

#[test]
fn a_cyclone_dds_peer_reads_the_state_drives_the_base_and_calls_the_trajectory_action() {
    let d = domain().to_string();
    let _sim = sim(&[
        "--robot",
        "pr2",
        "--domain-id",
        &d,
        "--service-mapping",
        "cyclone",
    ]);
    let probe = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/ros2/cyclone_probe.py");
    let out = Command::new(python()).arg(&probe).arg(&d).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let seen: serde_json::Value = serde_json::from_str(text.trim()).expect("one JSON line");
    eprintln!("{seen}");
    // The PR2-like arm's seven joints, in its chain's order.
    let names = seen["joint_names"].as_array().expect("joint states");
    assert_eq!(names.len(), 7, "{seen}");
    assert_eq!(names[0], "r_shoulder_pan_joint");
    assert_eq!(seen["joint_positions"].as_array().unwrap().len(), 7);
    let tf = seen["tf"].to_string();
    assert!(
        tf.contains(r#"["map","base_link"]"#) && tf.contains(r#"["base_link","tool0"]"#),
        "{tf}"
    );
    assert_eq!(seen["odom_frames"], serde_json::json!(["map", "base_link"]));
    // 0.3 rad/s for about 1 s plus the watchdog's 0.5 s.
    let turned = seen["odom_turned"]
        .as_f64()
        .expect("odometry before and after");
    assert!((0.2..0.7).contains(&turned), "turned {turned} rad");
    // The trajectory goal is accepted, succeeds, and the joint is where it was sent.
    assert_eq!(seen["accepted"], true, "{seen}");
    assert_eq!(seen["result"]["status"], 4, "SUCCEEDED: {seen}");
    assert_eq!(seen["result"]["error_code"], 0, "{seen}");
    let (after, target) = (
        seen["joint0_after"].as_f64().unwrap(),
        seen["joint0_target"].as_f64().unwrap(),
    );
    assert!((after - target).abs() < 1e-9, "{after} vs {target}");
    // A goal for a joint the arm does not have is rejected.
    assert_eq!(seen["bad_accepted"], false, "{seen}");
}
