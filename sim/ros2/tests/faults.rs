//! Faults over the wire: the ROS 2 backend against the simulator served on ROS 2, with
//! one interface broken each — a goal the robot rejects, a topic that stops, a stale
//! transform, a peer whose topic has another type. Each gives a clear error within its
//! budget; none hangs, and the robot still answers what is not broken.
//!
//! The broken interfaces are real DDS topics that this test publishes itself (or no one
//! does), under a namespace of each test's own.

use parking_lot::Mutex;
use ros2_client::{Node, Publisher};
use skillhost_robot::{Base as _, Gripper as _, Isometry, Perception as _, PrimitiveError};
use skillhost_ros2::msgs::RosType;
use skillhost_ros2::msgs::builtin::Time;
use skillhost_ros2::msgs::geometry_msgs::{PoseWithCovariance, TransformStamped};
use skillhost_ros2::msgs::nav_msgs::Odometry;
use skillhost_ros2::msgs::std_msgs::Header;
use skillhost_ros2::msgs::tf2_msgs::TFMessage;
use skillhost_ros2::node::{node, reliable, topic_name};
use skillhost_ros2::{ConnectError, Interfaces, Ros2Profile, Ros2Robot, Timeouts};
use skillhost_sim::{Profile, Scenario, SimRobot};
use skillhost_sim_ros2::SimServer;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The DDS domain of these tests: namespaces keep them apart.
const DOMAIN: u16 = 5;

/// Short budgets, so that a fault shows quickly — but long enough for a first goal to
/// find its action server on a loaded machine.
const QUICK: Timeouts = Timeouts {
    connect: Duration::from_secs(3),
    answer: Duration::from_secs(3),
    navigation: Duration::from_secs(10),
};

/// A namespace of this test's own.
fn namespace() -> String {
    static N: AtomicUsize = AtomicUsize::new(0);
    format!(
        "/faults_{}_{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    )
}

/// The simulated PR2-like robot served under `ns`, and the profile the backend reads
/// (the server's interfaces, to be broken by each test).
fn served(ns: &str) -> (SimServer, Ros2Profile) {
    let path = Profile::path_of("pr2").unwrap();
    let profile = Arc::new(Profile::load(&path).unwrap());
    let scenario = Scenario::shipped("logistics").unwrap();
    let interfaces = Interfaces {
        domain_id: DOMAIN,
        ..Default::default()
    };
    let robot = Arc::new(Mutex::new(SimRobot::new(profile, &scenario, 1)));
    let server = SimServer::serve(robot, interfaces, ns).expect("serves");
    let mut backend = Ros2Profile::load(&path).unwrap();
    backend.interfaces = server.interfaces().clone();
    (server, backend)
}

/// A runtime for the test's own node and publishers.
fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .unwrap()
}

/// A node of the test's own and a publisher of `T` on `name`.
fn publisher<T: RosType + serde::Serialize>(node: &mut Node, name: &str) -> Publisher<T> {
    let qos = reliable(10);
    let topic = node
        .create_topic(&topic_name(name).unwrap(), T::message_type_name(), &qos)
        .unwrap();
    node.create_publisher(&topic, Some(qos)).unwrap()
}

fn transform(parent: &str, child: &str, pose: Isometry, stamp: Time) -> TransformStamped {
    TransformStamped {
        header: Header::new(stamp, parent),
        child_frame_id: child.into(),
        transform: pose.into(),
    }
}

#[test]
fn a_goal_the_robot_rejects_is_an_invalid_argument_and_the_robot_still_answers() {
    let ns = namespace();
    let (_server, mut profile) = served(&ns);
    // Navigation goals in a frame the robot does not navigate in: Nav2 refuses them.
    profile.interfaces.frames.map = "odom".into();
    // The default answer budget: the first goal right after connecting may wait for the
    // action server's discovery on a loaded machine.
    let mut robot = Ros2Robot::connect(profile, Timeouts::default()).unwrap();
    let started = Instant::now();
    let e = robot
        .navigate_to(&Isometry::translation(2.0, 2.0, 0.0))
        .unwrap_err();
    assert!(
        matches!(&e, PrimitiveError::InvalidArgument(m) if m.contains("rejected the goal")),
        "{e}"
    );
    assert!(started.elapsed() < Duration::from_secs(5));
    assert!(robot.close(20.0).is_ok(), "the gripper still answers");
}

#[test]
fn odometry_that_stops_is_an_error_after_the_next_motion_not_a_hang() {
    let ns = namespace();
    let (server, mut profile) = served(&ns);
    let rogue = format!("{ns}/odom_rogue");
    profile.interfaces.odometry = rogue.clone();
    let rt = runtime();
    let _enter = rt.enter();
    let mut own = node(DOMAIN, "faults_odom").unwrap();
    let odom = publisher::<Odometry>(&mut own, &rogue);
    // The odometry comes while the backend connects, then stops.
    let base = server.robot().lock().base_pose();
    let sample = Odometry {
        header: Header::new(Time::now(), "map"),
        child_frame_id: "base_link".into(),
        pose: PoseWithCovariance {
            pose: base.into(),
            ..Default::default()
        },
        ..Default::default()
    };
    let feeding = Arc::new(std::sync::atomic::AtomicBool::new(true));
    let feed = feeding.clone();
    let feeder = std::thread::spawn(move || {
        while feed.load(Ordering::Relaxed) {
            let _ = odom.publish(sample.clone());
            std::thread::sleep(Duration::from_millis(20));
        }
    });
    let mut robot = Ros2Robot::connect(profile, QUICK).expect("connects while odometry comes");
    feeding.store(false, Ordering::Relaxed);
    feeder.join().unwrap();
    std::thread::sleep(Duration::from_millis(100));
    let started = Instant::now();
    let e = robot.close(20.0).unwrap_err();
    assert!(
        e.to_string().contains(&rogue) && e.to_string().contains("after the motion"),
        "{e}"
    );
    assert!(
        started.elapsed() < Duration::from_secs(8),
        "{:?}",
        started.elapsed()
    );
}

#[test]
fn a_stale_camera_transform_is_an_error_naming_it() {
    let ns = namespace();
    let (server, mut profile) = served(&ns);
    let rogue = format!("{ns}/tf_rogue");
    profile.interfaces.tf = rogue.clone();
    let rt = runtime();
    let _enter = rt.enter();
    let mut own = node(DOMAIN, "faults_tf").unwrap();
    let tf = publisher::<TFMessage>(&mut own, &rogue);
    // The frames as a robot that stopped updating them a minute ago left them.
    let old = Time::from_secs_f64(Time::now().as_secs_f64() - 60.0);
    let base = server.robot().lock().base_pose();
    let camera = Isometry::translation(-0.1, 0.0, 1.7);
    let mut robot = Ros2Robot::connect(profile, QUICK).unwrap();
    for _ in 0..5 {
        tf.publish(TFMessage {
            transforms: vec![
                transform("map", "base_link", base, old),
                transform("base_link", "camera_link", camera, old),
            ],
        })
        .unwrap();
        std::thread::sleep(Duration::from_millis(20));
    }
    let started = Instant::now();
    let e = robot.observe(None, &[]).unwrap_err();
    assert!(e.to_string().contains("stale"), "{e}");
    assert!(e.to_string().contains("camera"), "{e}");
    assert!(
        started.elapsed() < Duration::from_secs(8),
        "{:?}",
        started.elapsed()
    );
}

#[test]
fn a_topic_of_another_type_is_not_taken_for_the_joint_states() {
    let ns = namespace();
    let (server, mut profile) = served(&ns);
    // The server publishes odometry there: a peer with the wrong type for joint states.
    profile.interfaces.joint_states = server.interfaces().odometry.clone();
    let started = Instant::now();
    let e = match Ros2Robot::connect(profile, QUICK) {
        Ok(_) => panic!("connected to odometry as joint states"),
        Err(e) => e,
    };
    assert!(
        matches!(&e, ConnectError::Silent { type_name, .. } if *type_name == "sensor_msgs/msg/JointState"),
        "{e}"
    );
    assert!(e.to_string().contains("another type"), "{e}");
    assert!(started.elapsed() < Duration::from_secs(5));
}
