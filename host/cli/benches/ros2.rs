//! Primitive round trips over DDS on loopback (`cargo bench -p skillhost-cli --bench
//! ros2`; results in docs/benchmarks.md): the ROS 2 backend (`skillhost_ros2::Ros2Robot`)
//! driving the simulator served as a ROS 2 robot (`skillhost_sim_ros2::SimServer`) in
//! the same process but over DDS only, against the same primitive called on the
//! simulator directly. Each primitive is a goal (`send_goal`), its result
//! (`get_result`), the state after it and the simulator's work; the arm's also inverse
//! kinematics here, a look also the detections, the depth image and the coverage here.
//!
//! The order of the calls is interleaved (DDS, direct, DDS, ...), so that the machine's
//! load falls on both alike; the seed of the simulator is drawn afresh and printed.

use skillhost_robot::{Arm as _, Gripper as _, Isometry, Perception as _, Vector};
use skillhost_ros2::{Interfaces, Ros2Profile, Ros2Robot, Timeouts};
use skillhost_sim::{Profile, Scenario, SimRobot};
use skillhost_sim_ros2::SimServer;
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

const ROUNDS: usize = 200;

fn percentile(v: &mut [Duration], p: usize) -> Duration {
    v.sort();
    v[(v.len() * p / 100).min(v.len() - 1)]
}

fn main() {
    let seed: u64 = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .subsec_nanos()
        .into();
    let domain = 200 + (seed % 30) as u16;
    eprintln!("seed {seed}, DDS domain {domain}");
    let scenario = Scenario::named("logistics").unwrap();
    let profile = Arc::new(Profile::named("pr2").unwrap());
    let interfaces = Interfaces {
        domain_id: domain,
        ..Default::default()
    };
    let server = SimServer::start(
        SimRobot::new(profile.clone(), &scenario, seed),
        interfaces.clone(),
    )
    .expect("serves");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sim/profiles/pr2.toml");
    let mut ros_profile = Ros2Profile::load(&path).unwrap();
    ros_profile.interfaces = interfaces;
    let mut ros = Ros2Robot::connect(ros_profile, Timeouts::default()).expect("connects");
    let mut direct = SimRobot::new(profile, &scenario, seed);

    let (mut grip_dds, mut grip_direct, mut arm_dds, mut arm_direct) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut look_dds, mut look_direct) = (Vec::new(), Vec::new());
    let start = ros.tool_pose();
    for k in 0..ROUNDS {
        let width = if k % 2 == 0 { 0.08 } else { 0.06 };
        let t = Instant::now();
        ros.open(width).unwrap();
        grip_dds.push(t.elapsed());
        let t = Instant::now();
        direct.open(width).unwrap();
        grip_direct.push(t.elapsed());
        // 2 cm up and back: a short joint motion.
        let up = if k % 2 == 0 { 0.02 } else { 0.0 };
        let target = Isometry::from_parts(
            (start.translation.vector + Vector::new(0.0, 0.0, up)).into(),
            start.rotation,
        );
        let t = Instant::now();
        ros.move_to(&target).unwrap();
        arm_dds.push(t.elapsed());
        let t = Instant::now();
        let _ = direct.move_to(&target);
        arm_direct.push(t.elapsed());
        // A look at the work surface in front (no region).
        let t = Instant::now();
        ros.observe(None, &[]).unwrap();
        look_dds.push(t.elapsed());
        let t = Instant::now();
        direct.observe(None, &[]).unwrap();
        look_direct.push(t.elapsed());
    }
    drop(server);
    println!("| primitive ({ROUNDS} each) | over DDS, median | p90 | direct, median | p90 |");
    println!("|---|---|---|---|---|");
    for (what, dds, direct) in [
        (
            "gripper open (GripperCommand)",
            &mut grip_dds,
            &mut grip_direct,
        ),
        (
            "arm 2 cm (IK + FollowJointTrajectory)",
            &mut arm_dds,
            &mut arm_direct,
        ),
        (
            "look (PointHead + detections, depth image, calibration)",
            &mut look_dds,
            &mut look_direct,
        ),
    ] {
        println!(
            "| {what} | {:.2?} | {:.2?} | {:.2?} | {:.2?} |",
            percentile(dds, 50),
            percentile(dds, 90),
            percentile(direct, 50),
            percentile(direct, 90)
        );
    }
}
