//! `--record FILE.mcap`: runs recorded with ROS 2 message schemas, read back by readers
//! that are not ours (Foxglove's `mcap` Python package and its ROS 2 CDR decoder, which
//! `cargo xtask test` installs into target/python) — channels, schemas, every message
//! decoded, message counts, stamps, and what the messages say against the run's own
//! report. Over ROS 2, host/cli/tests/ros2.rs records its kanban runs the same way.

mod support;

use std::process::{Command, Stdio};

/// A scratch directory of this test's own.
fn scratch(name: &str) -> std::path::PathBuf {
    support::scratch("record", name)
}

#[test]
fn a_recorded_run_reads_back_in_an_independent_mcap_reader_and_agrees_with_its_report() {
    let dir = scratch("run");
    let file = dir.join("kanban.mcap");
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .current_dir(&dir)
        .args([
            "run",
            "kanban",
            "--robot",
            "little-helper",
            "--json",
            "--record",
        ])
        .arg(&file)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rec = support::check_recording(&file, &stderr);

    // The events: every step started and finished, as the report has them.
    let steps = report["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 7);
    assert_eq!(rec["events"]["step-started"], 7, "{rec}");
    assert_eq!(rec["steps_ok"], serde_json::json!(vec![true; 7]), "{rec}");
    assert_eq!(rec["events"]["run-finished"], 1, "{rec}");
    assert_eq!(rec["primitive_failures"], 0, "{rec}");
    // The world model's changes, commit by commit, are the ones the steps reported.
    let reported: usize = steps
        .iter()
        .map(|s| s["changes"].as_array().unwrap().len())
        .sum();
    assert!(reported > 0);
    assert_eq!(rec["world_changes"], reported, "{rec}");
    assert_eq!(rec["world_revisions"].as_array().unwrap().len(), 7, "{rec}");
    // Stamped in simulated time: the recording spans the run's simulated seconds.
    let span = rec["span_s"].as_f64().unwrap();
    let simulated = report["sim_time"].as_f64().unwrap();
    assert!(
        (span - simulated).abs() < 0.2,
        "{span} s recorded, {simulated} s run"
    );
    // The arm's joints and the gripper's, as the simulator names them.
    let names = rec["joint_names"].as_array().unwrap();
    assert_eq!(names.len(), 8, "{rec}");
    assert_eq!(names[7], "gripper_finger_joint");
    // Looks detected the boxes; the base pose topic and tf agree on where the robot is.
    assert!(
        rec["detected"]
            .as_array()
            .unwrap()
            .iter()
            .any(|d| d == "box:BOX-3"),
        "{rec}"
    );
    assert_eq!(rec["base_last"], rec["frames_last"]["base_link"], "{rec}");
    // The world model's frames end where the task put the boxes: BOX-3 on SHELF-2,
    // BOX-1 on the workstation (their frames are the model's poses).
    let frame = |id: &str| -> Vec<f64> {
        serde_json::from_value(rec["frames_last"][id].clone()).unwrap_or_default()
    };
    let model = skillhost_sim::Scenario::shipped("logistics").unwrap();
    let fixture = |id: &str| {
        model
            .world
            .fixtures
            .iter()
            .find(|f| f.id == id)
            .map(|f| f.pose.translation.vector)
            .unwrap()
    };
    for (item, on) in [("BOX-3", "SHELF-2"), ("BOX-1", "WORKSTATION")] {
        let (p, f) = (frame(item), fixture(on));
        assert!(
            (p[0] - f.x).hypot(p[1] - f.y) < 0.5,
            "{item} recorded at {p:?}, {on} is at {f:?}"
        );
    }
}

#[test]
fn a_host_stopped_by_sigterm_finishes_its_recording_with_the_hosts_events() {
    let dir = scratch("serve");
    let file = dir.join("serve.mcap");
    let log = dir.join("serve.log");
    let record = file.to_string_lossy().into_owned();
    let mut host = support::serve_logged("pr2", &["--no-cache", "--record", &record], &log);
    support::run_kanban(&host);
    // Stopped as a service manager stops it.
    let pid = host.child.id().to_string();
    let term = Command::new("kill")
        .args(["-TERM", &pid])
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(term.success());
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
    let status = loop {
        if let Some(s) = host.child.try_wait().unwrap() {
            break s;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the host did not stop"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    assert!(status.success(), "{status}");
    let stderr = std::fs::read_to_string(&log).unwrap();
    let rec = support::check_recording(&file, &stderr);
    // The host's own events: the run's states and its seven steps.
    assert_eq!(rec["events"]["step"], 7, "{rec}");
    assert!(rec["events"]["run"].as_u64().unwrap() >= 2, "{rec}");
    assert_eq!(rec["primitive_failures"], 0, "{rec}");
    assert_eq!(rec["world_revisions"].as_array().unwrap().len(), 7, "{rec}");
}
