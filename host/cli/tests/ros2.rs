//! `skillhost sim ros2` as a ROS 2 robot, checked by an implementation that is not ours:
//! Eclipse Cyclone DDS (the `cyclonedds` Python package that `cargo xtask test` installs
//! into target/python), with the standard message types written in its IDL, talking to
//! the simulator as an rmw_cyclonedds node would (tests/ros2/cyclone_probe.py) — state,
//! velocity control, the trajectory and head actions, detections and the depth image.

mod support;

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// The simulator's process (and its standard output, kept open); killed when dropped.
struct Sim(
    Child,
    #[allow(dead_code, reason = "held open: the simulator writes to it")] std::process::ChildStdout,
);

impl Drop for Sim {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A DDS domain of one test's own, `first` to `first + span - 1` by process id: the
/// tests run in parallel, and other machines' peers may share the network.
fn domain(first: u16, span: u32) -> u16 {
    first + (std::process::id() % span) as u16
}

/// The virtual environment's Python with Cyclone DDS.
fn python() -> PathBuf {
    support::python("cyclonedds")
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
    Sim(child, out)
}

#[test]
fn a_cyclone_dds_peer_reads_the_state_drives_the_base_and_calls_the_trajectory_action() {
    let d = domain(100, 100).to_string();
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
    // The PR2-like arm's seven joints, in its chain's order, then the gripper's.
    let names = seen["joint_names"].as_array().expect("joint states");
    assert_eq!(names.len(), 8, "{seen}");
    assert_eq!(names[0], "r_shoulder_pan_joint");
    assert_eq!(names[7], "gripper_finger_joint");
    assert_eq!(seen["joint_positions"].as_array().unwrap().len(), 8);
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
    // The head points, and the look's detections and depth image come in the standard
    // vision_msgs and sensor_msgs types: the two boxes on the workstation in front.
    assert_eq!(seen["head_accepted"], true, "{seen}");
    assert_eq!(seen["head_status"], 4, "SUCCEEDED: {seen}");
    let detections = seen["detections"].as_array().expect("detections");
    let boxes: Vec<_> = detections.iter().filter(|d| d["class"] == "box").collect();
    assert_eq!(boxes.len(), 2, "{seen}");
    assert!(
        boxes
            .iter()
            .all(|d| d["frame"] == "camera_link" && d["id"] == "KLT3147"),
        "{seen}"
    );
    assert_eq!(seen["depth"]["encoding"], "32FC1");
    assert_eq!(seen["depth"]["frame"], "camera_link_optical");
    let (w, h) = (
        seen["depth"]["width"].as_u64().unwrap(),
        seen["depth"]["height"].as_u64().unwrap(),
    );
    assert_eq!(seen["depth"]["bytes"].as_u64().unwrap(), w * h * 4);
}

/// The backend (skillhost_ros2::Ros2Robot) driving `skillhost sim ros2` over DDS only.
/// The same looks over ROS 2 (`ros`) and in process (`sim`, the same start): the
/// same detections at the same places, the same view, and nearly the same visibility
/// of a grid of probes (the depth image is pixels, the simulator's rays are exact) —
/// with some probes hidden behind fixtures, so that occlusion is really tested.
fn looks_agree(ros: &mut skillhost_ros2::Ros2Robot, sim: &mut skillhost_sim::SimRobot) {
    use skillhost_robot::{Base as _, Perception as _, Point, Region, Vector, Visibility};
    let base = sim.base_pose();
    let mut probes = Vec::new();
    for i in 0..6 {
        for j in -3..=3 {
            for k in 0..6 {
                let (x, y, z) = (0.4 + i as f64 * 0.3, j as f64 * 0.3, 0.2 + k as f64 * 0.3);
                probes.push(base * Point::new(x, y, z));
            }
        }
    }
    let a = ros.observe(None, &probes).expect("a look over ROS 2");
    let b = sim.observe(None, &probes).unwrap();
    let off = (a.view.pose.translation.vector - b.view.pose.translation.vector).norm();
    assert!(
        off < 1e-3,
        "the camera is {off} m from where it is in process"
    );
    assert!(a.view.pose.rotation.angle_to(&b.view.pose.rotation) < 1e-3);
    assert!((a.view.horizontal_fov - b.view.horizontal_fov).abs() < 1e-9);
    assert!((a.view.max_range - b.view.max_range).abs() < 1e-9);
    // Nearly equidistant things may come in either order: compared as sets.
    let labels = |o: &skillhost_robot::Observation| -> Vec<_> {
        let mut l: Vec<_> = o
            .detections
            .iter()
            .map(|d| (d.kind.clone(), d.label.clone()))
            .collect();
        l.sort();
        l
    };
    assert!(!b.detections.is_empty());
    assert_eq!(labels(&a), labels(&b));
    for x in &a.detections {
        let d = b
            .detections
            .iter()
            .filter(|y| y.label == x.label && y.size == x.size)
            .map(|y| (x.pose.translation.vector - y.pose.translation.vector).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            d < 0.05,
            "{} is {d} m from where it is seen in process",
            x.kind
        );
    }
    let count = |o: &skillhost_robot::Observation, v| o.probes.iter().filter(|p| **p == v).count();
    assert!(count(&b, Visibility::Occluded) >= 10 && count(&b, Visibility::Visible) >= 10);
    let agree = a
        .probes
        .iter()
        .zip(&b.probes)
        .filter(|(x, y)| x == y)
        .count();
    eprintln!("{agree} of {} probes' visibility agree", probes.len());
    assert!(
        agree * 100 >= probes.len() * 95,
        "{agree} of {} probes agree: over ROS 2 {} visible, {} occluded; in process {} visible, {} occluded",
        probes.len(),
        count(&a, Visibility::Visible),
        count(&a, Visibility::Occluded),
        count(&b, Visibility::Visible),
        count(&b, Visibility::Occluded),
    );
    // A region's coverage, and its detections only.
    let first = b.detections[0].pose;
    let region = Region {
        center: first,
        size: Vector::new(0.4, 0.4, 0.4),
    };
    let a = ros.observe(Some(&region), &[]).unwrap();
    let b = sim.observe(Some(&region), &[]).unwrap();
    assert!(
        (a.coverage - b.coverage).abs() <= 0.08,
        "coverage {} vs {}",
        a.coverage,
        b.coverage
    );
    assert_eq!(labels(&a), labels(&b));
    assert!(
        a.detections.len() < 2,
        "a 0.4 m region holds one box: {:?}",
        labels(&a)
    );
}

#[test]
fn the_ros2_backend_drives_the_simulated_robot_over_dds_and_a_vanished_robot_is_an_error() {
    use skillhost_robot::{Arm as _, Base as _, BaseVelocity, Capability, GripState, Gripper as _};
    use skillhost_robot::{Isometry, PrimitiveError, Robot as _};
    // Another domain than the other tests' (they run at once): 10 to 49.
    let d = domain(10, 40);
    let mut sim = sim(&["--robot", "pr2", "--domain-id", &d.to_string()]);
    // The shipped profile with a `[ros2]` table: the simulator and the backend both
    // read the file; a name ROS 2 would not take is refused, naming the field.
    let shipped = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../sim/profiles");
    let dir = std::env::temp_dir().join(format!("skillhost-ros2-profile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(shipped.join("pr2.urdf"), dir.join("pr2.urdf")).unwrap();
    let text = std::fs::read_to_string(shipped.join("pr2.toml")).unwrap();
    let path = dir.join("pr2.toml");
    std::fs::write(
        &path,
        format!("{text}\n[ros2]\ndomain-id = {d}\njoint-states = \"joint_states\"\n"),
    )
    .unwrap();
    let e = skillhost_ros2::Ros2Profile::load(&path)
        .unwrap_err()
        .to_string();
    assert!(e.contains("joint-states") && e.contains("absolute"), "{e}");
    std::fs::write(&path, format!("{text}\n[ros2]\ndomain-id = {d}\n")).unwrap();
    skillhost_sim::Profile::load(&path).expect("the simulator reads a profile with a [ros2] table");
    let profile = skillhost_ros2::Ros2Profile::load(&path).unwrap();
    assert_eq!(profile.interfaces.domain_id, d);
    let mut robot =
        skillhost_ros2::Ros2Robot::connect(profile, skillhost_ros2::Timeouts::default()).unwrap();

    // The URDF from the robot's /robot_description instead of the profile's file: a
    // stale file (the upper arm 5 cm longer) is overruled by what the robot publishes.
    let urdf = std::fs::read_to_string(dir.join("pr2.urdf")).unwrap();
    let stale = urdf.replacen(r#"<origin xyz="0.4 0 0""#, r#"<origin xyz="0.45 0 0""#, 1);
    assert_ne!(stale, urdf);
    std::fs::write(dir.join("pr2-stale.urdf"), stale).unwrap();
    let profile_text = format!("{text}\n[ros2]\ndomain-id = {d}\n");
    let stale_profile = dir.join("pr2-stale.toml");
    std::fs::write(
        &stale_profile,
        profile_text.replace(r#"urdf = "pr2.urdf""#, r#"urdf = "pr2-stale.urdf""#),
    )
    .unwrap();
    let from_file = skillhost_ros2::Ros2Profile::load(&stale_profile).unwrap();
    let mut from_topic = from_file.clone();
    from_topic.interfaces.urdf_source = skillhost_ros2::UrdfSource::Topic;
    let described =
        skillhost_ros2::Ros2Robot::connect(from_topic, skillhost_ros2::Timeouts::default())
            .unwrap();
    let stale_robot =
        skillhost_ros2::Ros2Robot::connect(from_file, skillhost_ros2::Timeouts::default()).unwrap();
    let truth = robot.tool_pose().translation.vector;
    let told = (described.tool_pose().translation.vector - truth).norm();
    let stale_off = (stale_robot.tool_pose().translation.vector - truth).norm();
    assert!(
        told < 1e-6,
        "the described chain puts the tool {told} m off"
    );
    assert!(
        stale_off > 0.01,
        "the stale file's chain is only {stale_off} m off"
    );
    drop((described, stale_robot));

    // What is driven over ROS 2 is offered; what is not yet (planned, guarded motion) is not.
    let caps = robot.info().capabilities;
    for c in [
        Capability::Arm,
        Capability::Gripper,
        Capability::MobileBase,
        Capability::ObjectDetection,
    ] {
        assert!(caps.contains(&c), "{caps:?}");
    }
    for c in [Capability::PlannedMotion, Capability::GuardedMotion] {
        assert!(!caps.contains(&c), "{caps:?}");
    }

    // Perception over ROS 2 sees what the simulator sees in process from the same start.
    let same = skillhost_sim::Profile::load(&path).unwrap();
    let scenario = skillhost_sim::Scenario::shipped("logistics").unwrap();
    let mut in_process = skillhost_sim::SimRobot::new(std::sync::Arc::new(same), &scenario, 1);
    looks_agree(&mut robot, &mut in_process);

    // The gripper closes on nothing, then opens to a width.
    let closed = robot.close(40.0).unwrap();
    assert_eq!(closed.state, GripState::NoPart, "{closed:?}");
    let open = robot.open(0.08).unwrap();
    assert_eq!(open.state, GripState::Open);
    assert!((open.width - 0.08).abs() < 1e-6, "{open:?}");

    // The arm: 5 cm up from where the tool is, solved here and sent as joints; the joint
    // states that come back put the tool there.
    let start = robot.tool_pose();
    let target = Isometry::from_parts(
        (start.translation.vector + skillhost_robot::Vector::new(0.0, 0.0, 0.05)).into(),
        start.rotation,
    );
    robot.move_to(&target).unwrap();
    std::thread::sleep(std::time::Duration::from_millis(100));
    let reached = robot.tool_pose();
    let off = (reached.translation.vector - target.translation.vector).norm();
    assert!(off < 0.01, "the tool is {off} m from where it was sent");
    // A pose out of reach is refused here, without a goal.
    let far = Isometry::translation(start.translation.x + 3.0, start.translation.y, 1.0);
    assert!(matches!(
        robot.move_to(&far),
        Err(PrimitiveError::Unreachable(_))
    ));

    // The base turns on cmd_vel, and Nav2's action turns it back.
    let before = robot.base_pose();
    for _ in 0..10 {
        robot
            .drive(
                &BaseVelocity {
                    forward: 0.0,
                    lateral: 0.0,
                    turn: 0.4,
                },
                0.1,
            )
            .unwrap();
    }
    std::thread::sleep(std::time::Duration::from_millis(700));
    let turned = before.rotation.angle_to(&robot.base_pose().rotation);
    assert!(turned > 0.2, "turned {turned} rad");
    let report = robot.navigate_to(&before).unwrap();
    let back = before.rotation.angle_to(&report.pose.rotation);
    assert!(back < 0.1, "{back} rad from the goal's heading");

    // The robot goes away: the next primitive is an error within the budget, not a hang.
    let _ = sim.0.kill();
    let _ = sim.0.wait();
    let started = std::time::Instant::now();
    let e = robot.close(40.0).unwrap_err();
    assert!(e.to_string().contains("no answer to the goal"), "{e}");
    assert!(started.elapsed() < std::time::Duration::from_secs(15));
}

/// Where each box of the simulator's truth `snapshot` rests (fixture id), and what the
/// gripper holds: the truth restored into an in-process simulator of the same scenario.
fn truth_of(
    snapshot: &skillhost_sim::robot::SimSnapshot,
    profile: &str,
) -> (Vec<(String, String)>, Option<String>) {
    let profile = std::sync::Arc::new(skillhost_sim::Profile::shipped(profile).unwrap());
    let scenario = skillhost_sim::Scenario::shipped("logistics").unwrap();
    let mut sim = skillhost_sim::SimRobot::new(profile, &scenario, 1);
    sim.restore(snapshot).expect("the truth restores");
    let world = sim.world();
    let rests = (0..world.items.len())
        .filter_map(|i| {
            let on = world.resting_on(i)?;
            Some((world.items[i].id.clone(), on.id.clone()))
        })
        .collect();
    (rests, snapshot.held.as_ref().map(|(id, _)| id.clone()))
}

/// Runs `skillhost ARGS --robot ros2:PROFILE` with ROS_DOMAIN_ID=`d`; panics unless it
/// succeeds, and returns its standard output and standard error.
fn over_ros2(args: &[&str], profile: &str, d: u16) -> (String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(args)
        .args(["--robot", &format!("ros2:{profile}")])
        .env("ROS_DOMAIN_ID", d.to_string())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "{args:?} on {profile}: {stdout}\n{stderr}"
    );
    assert!(
        stderr.contains(&format!("on the ROS 2 robot {profile} (DDS domain {d})")),
        "{stderr}"
    );
    (stdout, stderr)
}

/// The simulator's truth on DDS domain `d`, read over DDS: where each box rests and what
/// the gripper holds ([`truth_of`]).
fn truth_over_dds(d: u16, profile: &str) -> (Vec<(String, String)>, Option<String>) {
    let truth = skillhost_sim_ros2::fetch_truth(d, Duration::from_secs(10)).unwrap();
    truth_of(&truth, profile)
}

/// The fixture `item` rests on in `rests`.
fn resting_on<'r>(rests: &'r [(String, String)], item: &str) -> Option<&'r str> {
    rests
        .iter()
        .find(|(i, _)| i == item)
        .map(|(_, f)| f.as_str())
}

#[test]
fn kanban_and_a_planned_goal_run_over_ros2_on_both_profiles_and_the_simulators_truth_agrees() {
    let first = domain(200, 15);
    for (profile, d) in [("pr2", first), ("little-helper", first + 15)] {
        // The shipped profile by name; the domain from ROS_DOMAIN_ID, as ROS 2 tools take it.
        let sim_kanban = sim(&["--robot", profile, "--domain-id", &d.to_string()]);
        // Recorded as MCAP, read back by an independent reader (tests/record.rs).
        let file = std::env::temp_dir().join(format!("skillhost-ros2-kanban-{profile}-{d}.mcap"));
        let record = file.to_string_lossy().into_owned();
        let args = ["run", "kanban", "--json", "--record", &record];
        let (stdout, stderr) = over_ros2(&args, profile, d);
        let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        assert_eq!(report["succeeded"], true, "{stdout}");
        assert_eq!(report["steps"].as_array().unwrap().len(), 7);
        let rec = support::check_recording(&file, &stderr);
        // The joints as the robot's /joint_states name them, its gripper's among them.
        let names = rec["joint_names"].as_array().unwrap();
        assert!(names.iter().any(|n| n == "gripper_finger_joint"), "{rec}");
        assert_eq!(rec["events"]["step-finished"], 7, "{rec}");
        assert!(rec["detections"].as_u64().unwrap() > 0, "{rec}");
        let _ = std::fs::remove_file(&file);
        // The simulator's truth, read over DDS: the full box is on the shelf, the empty
        // one on the workstation, the gripper empty.
        let (rests, held) = truth_over_dds(d, profile);
        let on = |item: &str| resting_on(&rests, item);
        assert_eq!(on("BOX-3"), Some("SHELF-2"), "{profile}: {rests:?}");
        assert_eq!(on("BOX-1"), Some("WORKSTATION"), "{profile}: {rests:?}");
        assert_eq!(held, None, "{profile}");
        drop(sim_kanban);

        // A goal planned and executed under the monitor, on a fresh robot.
        let _sim = sim(&["--robot", profile, "--domain-id", &d.to_string()]);
        let goal = "(and (at BOX-3 SHELF-1) (hand-empty))";
        let file = std::env::temp_dir().join(format!("skillhost-ros2-plan-{profile}-{d}.mcap"));
        let record = file.to_string_lossy().into_owned();
        let args = [
            "plan",
            "--world",
            "logistics",
            "--goal",
            goal,
            "--execute",
            "--record",
            &record,
        ];
        let (stdout, stderr) = over_ros2(&args, profile, d);
        assert!(stdout.contains("goal reached"), "{stdout}");
        // The monitor's decisions are in the recording, and how the goal ended.
        let rec = support::check_recording(&file, &stderr);
        assert!(rec["events"]["decision"].as_u64().unwrap() > 0, "{rec}");
        assert_eq!(rec["events"]["goal-finished"], 1, "{rec}");
        let _ = std::fs::remove_file(&file);
        let (rests, held) = truth_over_dds(d, profile);
        let on = |item: &str| resting_on(&rests, item);
        assert_eq!(on("BOX-3"), Some("SHELF-1"), "{profile}: {rests:?}");
        assert_eq!(held, None, "{profile}");
    }
}

/// `skillhost conformance --json` with `args`; its results and pass count.
fn conformance(args: &[&str], d: u16) -> (Vec<serde_json::Value>, u64) {
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["conformance", "--json"])
        .args(args)
        .env("ROS_DOMAIN_ID", d.to_string())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let v: serde_json::Value = serde_json::from_str(&stdout)
        .unwrap_or_else(|e| panic!("{e}: {stdout}\n{}", String::from_utf8_lossy(&out.stderr)));
    (
        v["results"].as_array().unwrap().clone(),
        v["passed"].as_u64().unwrap(),
    )
}

#[test]
fn every_conformance_case_that_passes_in_process_passes_over_ros2_on_the_little_helper() {
    let d = domain(90, 10);
    let (local, local_passed) = conformance(&["--robots", "little-helper"], d);
    let (ros, ros_passed) = conformance(&["--robots", "ros2:little-helper"], d);
    assert!(local.len() > 40, "{} cases", local.len());
    assert_eq!(ros.len(), local.len(), "the same cases over ROS 2");
    assert_eq!(local_passed as usize, local.len());
    let failed: Vec<_> = ros
        .iter()
        .filter(|r| r["verdict"]["verdict"] != "pass")
        .map(|r| format!("{} · {}: {}", r["skill"], r["case"], r["verdict"]))
        .collect();
    assert_eq!(ros_passed as usize, ros.len(), "over ROS 2: {failed:#?}");
    assert!(ros.iter().all(|r| r["robot"] == "ros2:little-helper"));
}

#[test]
fn a_host_serving_a_ros2_robot_runs_a_submitted_task_and_the_simulators_truth_agrees() {
    let d = domain(230, 3);
    let _sim = sim(&["--robot", "little-helper", "--domain-id", &d.to_string()]);
    let host = support::serve_bin_env(
        env!("CARGO_BIN_EXE_skillhost").as_ref(),
        "ros2:little-helper",
        &["--no-cache"],
        Stdio::null(),
        &[("ROS_DOMAIN_ID", &d.to_string())],
    );
    let run = support::run_kanban(&host);
    assert_eq!(run["report"]["steps"].as_array().unwrap().len(), 7);
    // A robot that is not simulated in the host has no truth to show there.
    let (status, _) = support::call(support::agent().get(format!("{}/truth", host.url)).call());
    assert_eq!(status, 404);
    let (rests, held) = truth_over_dds(d, "little-helper");
    let on = |item: &str| resting_on(&rests, item);
    assert_eq!(on("BOX-3"), Some("SHELF-2"), "{rests:?}");
    assert_eq!(on("BOX-1"), Some("WORKSTATION"), "{rests:?}");
    assert_eq!(held, None);
}

#[test]
fn a_robot_that_vanishes_mid_task_fails_the_step_in_time_and_moves_nothing_in_the_world_model() {
    use std::io::BufRead as _;
    let d = domain(50, 40);
    let mut sim = sim(&["--robot", "little-helper", "--domain-id", &d.to_string()]);
    let mut run = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["run", "kanban", "--json", "--robot", "ros2:little-helper"])
        .env("ROS_DOMAIN_ID", d.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = run.stdout.take().unwrap();
    let reading = std::thread::spawn(move || std::io::read_to_string(stdout).unwrap());
    // The robot goes away once the third step (picking up the full box) has begun.
    let mut err = std::io::BufReader::new(run.stderr.take().unwrap());
    let mut seen = String::new();
    let mut buf = Vec::new();
    while !seen.contains("[3/7]") {
        buf.clear();
        let n = err.read_until(b' ', &mut buf).unwrap();
        assert!(n > 0, "the run ended before step 3: {seen}");
        seen.push_str(&String::from_utf8_lossy(&buf));
    }
    let _ = sim.0.kill();
    let _ = sim.0.wait();
    let killed = std::time::Instant::now();
    let status = run.wait().unwrap();
    let waited = killed.elapsed();
    let rest = std::io::read_to_string(err).unwrap();
    let report: serde_json::Value = serde_json::from_str(&reading.join().unwrap()).unwrap();
    assert!(!status.success(), "{seen}{rest}");
    // Within the budgets (an answer: 5 s; the state after a motion: 5 s), not a hang.
    assert!(waited < Duration::from_secs(20), "{waited:?}");
    // The step that met the vanished robot failed with a primitive error that says what
    // was not answered; the steps before it had succeeded.
    let steps = report["steps"].as_array().unwrap();
    let (failed, before) = steps.split_last().unwrap();
    assert!(before.len() >= 2, "{report}");
    assert!(
        before
            .iter()
            .all(|s| s["result"]["outcome"]["result"] == "succeeded"),
        "{report}"
    );
    assert_ne!(
        failed["result"]["outcome"]["result"], "succeeded",
        "{report}"
    );
    // Nothing moved in the world model: what the failed skill committed (a skill's
    // failure path may say where its load is) is what the model already held.
    let earlier: Vec<&str> = before
        .iter()
        .flat_map(|s| s["changes"].as_array().unwrap())
        .filter_map(|c| c.as_str())
        .collect();
    for c in failed["changes"].as_array().unwrap() {
        let c = c.as_str().unwrap();
        let (what, _) = c.split_once(" = ").unwrap_or((c, ""));
        let last = earlier
            .iter()
            .rev()
            .find(|e| e.starts_with(&format!("{what} = ")));
        assert_eq!(last, Some(&c), "the failed step changed {what}: {report}");
    }
    let why = failed.to_string();
    assert!(
        why.contains("no answer to the goal") || why.contains("after the motion within"),
        "{why}"
    );
}
