//! The messages on the wire: serialized with the very adapter `ros2_client`'s publishers
//! use (RustDDS's `CDRSerializerAdapter`, little-endian CDR; the 4-byte encapsulation
//! header is not part of its output, it goes into the RTPS payload separately), checked
//! byte for byte against layouts computed by hand from the `.msg` files, and every type
//! round-tripped through the adapter the subscriptions use.

use std::fmt::Debug;

use ros2_client::dds::rustdds::no_key::SerializerAdapter;
use ros2_client::dds::rustdds::serialization::deserialize_from_cdr_with_rep_id;
use ros2_client::dds::rustdds::{CDRSerializerAdapter, RepresentationIdentifier};
use serde::Serialize;
use serde::de::DeserializeOwned;
use skillhost_robot::{Isometry, Point, Rotation, Vector};
use skillhost_ros2::msgs::builtin::{Duration, Time};
use skillhost_ros2::msgs::control_msgs::*;
use skillhost_ros2::msgs::geometry_msgs::{self as geo, *};
use skillhost_ros2::msgs::nav_msgs::Odometry;
use skillhost_ros2::msgs::nav2_msgs::*;
use skillhost_ros2::msgs::sensor_msgs::*;
use skillhost_ros2::msgs::std_msgs::Header;
use skillhost_ros2::msgs::tf2_msgs::TFMessage;
use skillhost_ros2::msgs::trajectory_msgs::*;
use skillhost_ros2::msgs::vision_msgs::*;
use skillhost_ros2::{RosAction, RosType};

/// The payload a `ros2_client` publisher of `T` sends.
fn cdr<T: Serialize>(value: &T) -> Vec<u8> {
    <CDRSerializerAdapter<T> as SerializerAdapter<T>>::to_bytes(value)
        .expect("serializes")
        .to_vec()
}

/// `value` through the wire and back: equal, and every byte consumed.
fn round_trip<T: Serialize + DeserializeOwned + PartialEq + Debug>(value: &T) {
    let bytes = cdr(value);
    let (back, consumed): (T, usize) =
        deserialize_from_cdr_with_rep_id(&bytes, RepresentationIdentifier::CDR_LE)
            .expect("deserializes");
    assert_eq!(&back, value);
    assert_eq!(consumed, bytes.len(), "{value:?}");
}

fn f64_le(x: f64) -> [u8; 8] {
    x.to_le_bytes()
}

/// Concatenates byte pieces.
fn bytes(pieces: &[&[u8]]) -> Vec<u8> {
    pieces.concat()
}

fn header(sec: i32, nanosec: u32, frame_id: &str) -> Header {
    Header::new(Time { sec, nanosec }, frame_id)
}

#[test]
fn header_layout() {
    let h = header(1, 2, "map");
    assert_eq!(
        cdr(&h),
        [
            1, 0, 0, 0, // stamp.sec
            2, 0, 0, 0, // stamp.nanosec
            4, 0, 0, 0, b'm', b'a', b'p', 0, // frame_id: length with the NUL, bytes, NUL
        ]
    );
}

#[test]
fn joint_state_layout_aligns_from_the_payload_start() {
    let js = JointState {
        header: header(10, 20, "base"),
        name: vec!["j1".into(), "j2".into()],
        position: vec![1.0, -0.5],
        velocity: vec![0.25, 2.0],
        effort: vec![],
    };
    let expected = bytes(&[
        &[10, 0, 0, 0, 20, 0, 0, 0],              // 0..8 stamp
        &[5, 0, 0, 0, b'b', b'a', b's', b'e', 0], // 8..17 frame_id
        &[0, 0, 0],                               // 17..20 pad to 4
        &[2, 0, 0, 0],                            // 20..24 name: 2 strings
        &[3, 0, 0, 0, b'j', b'1', 0],             // 24..31 "j1"
        &[0],                                     // 31..32 pad to 4
        &[3, 0, 0, 0, b'j', b'2', 0],             // 32..39 "j2"
        &[0],                                     // 39..40 pad to 4
        &[2, 0, 0, 0],                            // 40..44 position: 2 doubles
        &[0, 0, 0, 0],                            // 44..48 pad to 8
        &f64_le(1.0),                             // 48..56
        &f64_le(-0.5),                            // 56..64
        &[2, 0, 0, 0],                            // 64..68 velocity: 2 doubles
        &[0, 0, 0, 0],                            // 68..72 pad to 8
        &f64_le(0.25),                            // 72..80
        &f64_le(2.0),                             // 80..88
        &[0, 0, 0, 0],                            // 88..92 effort: empty
    ]);
    assert_eq!(expected.len(), 92);
    assert_eq!(cdr(&js), expected);
    // The doubles in the hand-written bytes are what they look like.
    assert_eq!(&expected[48..56], &[0, 0, 0, 0, 0, 0, 0xf0, 0x3f]);
    round_trip(&js);
}

#[test]
fn twist_layout() {
    let twist = Twist {
        linear: Vector3 {
            x: 1.0,
            y: 2.0,
            z: 3.0,
        },
        angular: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 0.5,
        },
    };
    let expected = bytes(&[
        &f64_le(1.0),
        &f64_le(2.0),
        &f64_le(3.0),
        &f64_le(0.0),
        &f64_le(0.0),
        &f64_le(0.5),
    ]);
    assert_eq!(cdr(&twist), expected);
}

#[test]
fn quaternion_is_x_y_z_w_and_defaults_to_identity() {
    assert_eq!(Quaternion::default(), Quaternion::IDENTITY);
    let q = Quaternion {
        x: 1.0,
        y: 2.0,
        z: 3.0,
        w: 4.0,
    };
    let expected = bytes(&[&f64_le(1.0), &f64_le(2.0), &f64_le(3.0), &f64_le(4.0)]);
    assert_eq!(cdr(&q), expected);
}

#[test]
fn covariance_is_36_bare_doubles() {
    let mut pwc = PoseWithCovariance::default();
    pwc.pose.position.x = 7.0;
    for (i, c) in pwc.covariance.iter_mut().enumerate() {
        *c = i as f64;
    }
    let wire = cdr(&pwc);
    // 7 doubles of the pose, then the 36 of the covariance: no count in between.
    assert_eq!(wire.len(), (7 + 36) * 8);
    assert_eq!(&wire[..8], &f64_le(7.0));
    assert_eq!(&wire[6 * 8..7 * 8], &f64_le(1.0), "orientation.w");
    for i in 0..36 {
        assert_eq!(&wire[(7 + i) * 8..(8 + i) * 8], &f64_le(i as f64));
    }
    round_trip(&pwc);
}

#[test]
fn camera_info_layout() {
    let info = CameraInfo {
        header: header(0, 0, "cam"),
        height: 480,
        width: 640,
        distortion_model: "plumb_bob".into(),
        d: vec![0.1],
        k: [1.0; 9],
        r: [2.0; 9],
        p: [3.0; 12],
        binning_x: 1,
        binning_y: 2,
        roi: RegionOfInterest {
            x_offset: 3,
            y_offset: 4,
            height: 5,
            width: 6,
            do_rectify: true,
        },
    };
    let mut expected = bytes(&[
        &[0; 8],                            // 0..8 stamp
        &[4, 0, 0, 0, b'c', b'a', b'm', 0], // 8..16 frame_id
        &480u32.to_le_bytes(),              // 16..20
        &640u32.to_le_bytes(),              // 20..24
        &10u32.to_le_bytes(),               // 24..28 distortion_model
        b"plumb_bob\0",                     // 28..38
        &[0, 0],                            // 38..40 pad to 4
        &1u32.to_le_bytes(),                // 40..44 d: 1 double
        &[0, 0, 0, 0],                      // 44..48 pad to 8
        &f64_le(0.1),                       // 48..56
    ]);
    for (n, x) in [(9, 1.0), (9, 2.0), (12, 3.0)] {
        for _ in 0..n {
            expected.extend(f64_le(x)); // k, r, p: no counts
        }
    }
    for u in [1u32, 2, 3, 4, 5, 6] {
        expected.extend(u.to_le_bytes()); // binning_x, binning_y, roi's four
    }
    expected.push(1); // do_rectify
    assert_eq!(expected.len(), 56 + 30 * 8 + 6 * 4 + 1);
    assert_eq!(cdr(&info), expected);
    round_trip(&info);
}

#[test]
fn small_integers_and_bools_are_packed_and_aligned() {
    // GripperCommand result: two doubles and two one-byte bools.
    let result = GripperCommandResult {
        position: 0.04,
        effort: 10.0,
        stalled: true,
        reached_goal: false,
    };
    assert_eq!(
        cdr(&result),
        bytes(&[&f64_le(0.04), &f64_le(10.0), &[1, 0]])
    );

    // NavigateToPose feedback ends in an int16 and a float32 (aligned to 4).
    let feedback = NavigateToPoseFeedback {
        current_pose: PoseStamped {
            header: header(1, 2, "map"),
            pose: Pose::default(),
        },
        navigation_time: Duration { sec: 3, nanosec: 4 },
        estimated_time_remaining: Duration { sec: 5, nanosec: 6 },
        number_of_recoveries: -2,
        distance_remaining: 1.5,
    };
    let wire = cdr(&feedback);
    assert_eq!(wire.len(), 96);
    assert_eq!(&wire[..16], &cdr(&header(1, 2, "map"))[..]);
    assert_eq!(&wire[16..24], &f64_le(0.0)); // position.x: 16 is already 8-aligned
    assert_eq!(&wire[64..72], &f64_le(1.0)); // orientation.w
    assert_eq!(
        &wire[72..88],
        &[3, 0, 0, 0, 4, 0, 0, 0, 5, 0, 0, 0, 6, 0, 0, 0]
    );
    assert_eq!(&wire[88..90], &(-2i16).to_le_bytes());
    assert_eq!(&wire[90..92], &[0, 0]);
    assert_eq!(&wire[92..96], &1.5f32.to_le_bytes());

    // NavigateToPose result: uint16, then a string aligned to 4.
    let result = NavigateToPoseResult {
        error_code: 9001,
        error_msg: "bt".into(),
    };
    assert_eq!(
        cdr(&result),
        bytes(&[
            &9001u16.to_le_bytes(),
            &[0, 0],
            &[3, 0, 0, 0, b'b', b't', 0]
        ])
    );
}

fn pose(x: f64) -> Pose {
    Pose::from(Isometry::new(
        Vector::new(x, -x, 0.5),
        Vector::new(0.1, 0.2, x),
    ))
}

fn transform_stamped(child: &str) -> TransformStamped {
    TransformStamped {
        header: header(5, 6, "odom"),
        child_frame_id: child.into(),
        transform: Transform::from(Isometry::new(
            Vector::new(1.0, 2.0, 3.0),
            Vector::new(0.0, 0.0, 1.0),
        )),
    }
}

fn covariance() -> [f64; 36] {
    std::array::from_fn(|i| i as f64 * 0.01)
}

fn point(t: f64) -> JointTrajectoryPoint {
    JointTrajectoryPoint {
        positions: vec![t, 2.0 * t],
        velocities: vec![0.1, 0.2],
        accelerations: vec![],
        effort: vec![3.0],
        time_from_start: Duration::from_secs_f64(t),
    }
}

fn multi_dof_point(t: f64) -> MultiDOFJointTrajectoryPoint {
    MultiDOFJointTrajectoryPoint {
        transforms: vec![transform_stamped("a").transform],
        velocities: vec![Twist::default(), twist(t)],
        accelerations: vec![twist(-t)],
        time_from_start: Duration::from_secs_f64(t),
    }
}

fn twist(x: f64) -> Twist {
    Twist {
        linear: Vector3 { x, y: 0.5, z: 0.0 },
        angular: Vector3 {
            x: 0.0,
            y: 0.0,
            z: -x,
        },
    }
}

fn joint_trajectory() -> JointTrajectory {
    JointTrajectory {
        header: header(0, 0, ""),
        joint_names: vec!["shoulder".into(), "elbow".into()],
        points: vec![point(0.5), point(1.0)],
    }
}

fn multi_dof_trajectory() -> MultiDOFJointTrajectory {
    MultiDOFJointTrajectory {
        header: header(1, 0, "world"),
        joint_names: vec!["base".into()],
        points: vec![multi_dof_point(2.0)],
    }
}

#[test]
fn every_message_round_trips() {
    round_trip(&Time {
        sec: -3,
        nanosec: 999_999_999,
    });
    round_trip(&Duration::from_secs_f64(12.5));
    round_trip(&header(1, 2, "map"));
    round_trip(&Vector3 {
        x: 1.0,
        y: -2.0,
        z: 3.5,
    });
    round_trip(&geo::Point {
        x: 0.1,
        y: 0.2,
        z: 0.3,
    });
    round_trip(&pose(0.3).orientation);
    round_trip(&pose(0.3));
    round_trip(&PoseStamped {
        header: header(1, 2, "map"),
        pose: pose(1.0),
    });
    round_trip(&transform_stamped("x").transform);
    round_trip(&transform_stamped("tool0"));
    round_trip(&twist(0.7));
    round_trip(&PoseWithCovariance {
        pose: pose(2.0),
        covariance: covariance(),
    });
    round_trip(&TwistWithCovariance {
        twist: twist(0.2),
        covariance: covariance(),
    });
    let wrench = Wrench {
        force: Vector3 {
            x: 0.0,
            y: 0.0,
            z: -9.81,
        },
        torque: Vector3 {
            x: 0.1,
            y: 0.0,
            z: 0.0,
        },
    };
    round_trip(&wrench);
    round_trip(&WrenchStamped {
        header: header(3, 4, "tool0"),
        wrench,
    });
    round_trip(&JointState {
        header: header(1, 2, ""),
        name: vec!["a".into(), "bc".into(), "def".into()],
        position: vec![0.0, 1.0, 2.0],
        velocity: vec![],
        effort: vec![0.5; 3],
    });
    round_trip(&RegionOfInterest {
        x_offset: 1,
        y_offset: 2,
        height: 3,
        width: 4,
        do_rectify: true,
    });
    round_trip(&TFMessage {
        transforms: vec![transform_stamped("a"), transform_stamped("bb")],
    });
    round_trip(&TFMessage::default());
    round_trip(&Odometry {
        header: header(9, 8, "odom"),
        child_frame_id: "base_link".into(),
        pose: PoseWithCovariance {
            pose: pose(0.1),
            covariance: covariance(),
        },
        twist: TwistWithCovariance {
            twist: twist(0.3),
            covariance: covariance(),
        },
    });
    round_trip(&point(0.25));
    round_trip(&joint_trajectory());
    round_trip(&multi_dof_point(1.5));
    round_trip(&multi_dof_trajectory());

    let tolerance = JointTolerance {
        name: "elbow".into(),
        position: 0.01,
        velocity: 0.1,
        acceleration: -1.0,
    };
    let component_tolerance = JointComponentTolerance {
        joint_name: "base".into(),
        component: JointComponentTolerance::ROTATION,
        position: 0.05,
        velocity: 0.0,
        acceleration: 0.0,
    };
    round_trip(&tolerance);
    round_trip(&component_tolerance);
    round_trip(&FollowJointTrajectoryGoal {
        trajectory: joint_trajectory(),
        multi_dof_trajectory: multi_dof_trajectory(),
        path_tolerance: vec![tolerance.clone()],
        component_path_tolerance: vec![component_tolerance.clone()],
        goal_tolerance: vec![tolerance.clone(), tolerance],
        component_goal_tolerance: vec![component_tolerance],
        goal_time_tolerance: Duration::from_secs_f64(0.5),
    });
    round_trip(&FollowJointTrajectoryResult {
        error_code: FollowJointTrajectoryResult::PATH_TOLERANCE_VIOLATED,
        error_string: "elbow off by 0.2 rad".into(),
    });
    round_trip(&FollowJointTrajectoryFeedback {
        header: header(1, 2, ""),
        joint_names: vec!["shoulder".into(), "elbow".into()],
        desired: point(1.0),
        actual: point(0.9),
        error: point(0.1),
        multi_dof_joint_names: vec!["base".into()],
        multi_dof_desired: multi_dof_point(1.0),
        multi_dof_actual: multi_dof_point(0.9),
        multi_dof_error: multi_dof_point(0.1),
    });
    let command = GripperCommand {
        position: 0.08,
        max_effort: 40.0,
    };
    round_trip(&command);
    round_trip(&GripperCommandGoal { command });
    round_trip(&GripperCommandResult {
        position: 0.03,
        effort: 39.0,
        stalled: true,
        reached_goal: false,
    });
    round_trip(&GripperCommandFeedback {
        position: 0.05,
        effort: 2.0,
        stalled: false,
        reached_goal: true,
    });

    round_trip(&NavigateToPoseGoal {
        pose: PoseStamped {
            header: header(0, 0, "map"),
            pose: pose(4.0),
        },
        behavior_tree: String::new(),
    });
    round_trip(&NavigateToPoseResult {
        error_code: NavigateToPoseResult::NONE,
        error_msg: String::new(),
    });
    round_trip(&NavigateToPoseFeedback {
        current_pose: PoseStamped {
            header: header(7, 0, "map"),
            pose: pose(3.0),
        },
        navigation_time: Duration::from_secs_f64(12.0),
        estimated_time_remaining: Duration::from_secs_f64(4.5),
        number_of_recoveries: 1,
        distance_remaining: 2.75,
    });

    let hypothesis = ObjectHypothesis {
        class_id: "box".into(),
        score: 0.9,
    };
    let detection = Detection3D {
        header: header(1, 2, "camera"),
        results: vec![ObjectHypothesisWithPose {
            hypothesis: hypothesis.clone(),
            pose: PoseWithCovariance {
                pose: pose(0.4),
                covariance: covariance(),
            },
        }],
        bbox: BoundingBox3D {
            center: pose(0.4),
            size: Vector3 {
                x: 0.3,
                y: 0.2,
                z: 0.1,
            },
        },
        id: "track-7".into(),
    };
    round_trip(&hypothesis);
    round_trip(&detection.results[0]);
    round_trip(&detection.bbox);
    round_trip(&detection);
    round_trip(&Detection3DArray {
        header: header(1, 2, "camera"),
        detections: vec![detection.clone(), detection],
    });
    round_trip(&Detection3DArray::default());
}

#[test]
fn point_head_and_depth_image_layouts() {
    let goal = PointHeadGoal {
        target: PointStamped {
            header: header(1, 2, "map"),
            point: geo::Point {
                x: 1.0,
                y: 2.0,
                z: 3.0,
            },
        },
        pointing_axis: Vector3 {
            x: 1.0,
            y: 0.0,
            z: 0.0,
        },
        pointing_frame: "cam".into(),
        min_duration: Duration { sec: 0, nanosec: 5 },
        max_velocity: 0.5,
    };
    let expected = bytes(&[
        &cdr(&header(1, 2, "map")), // 16 bytes: the point's doubles are aligned
        &f64_le(1.0),
        &f64_le(2.0),
        &f64_le(3.0),
        &f64_le(1.0),
        &f64_le(0.0),
        &f64_le(0.0),
        &[4, 0, 0, 0, b'c', b'a', b'm', 0], // pointing_frame at 64
        &[0, 0, 0, 0, 5, 0, 0, 0],          // min_duration at 72
        &f64_le(0.5),                       // max_velocity at 80
    ]);
    assert_eq!(cdr(&goal), expected);
    round_trip(&goal);
    // The empty result is one placeholder byte, as rosidl generates it.
    assert_eq!(cdr(&PointHeadResult::default()), [0]);
    round_trip(&PointHeadFeedback {
        pointing_angle_error: 0.1,
    });

    let image = Image::depth(header(1, 2, "cam_optical"), 2, 1, &[1.5, f32::NAN]);
    let mut expected = cdr(&header(1, 2, "cam_optical")); // 24 bytes
    expected.extend(1u32.to_le_bytes()); // height
    expected.extend(2u32.to_le_bytes()); // width
    expected.extend([6, 0, 0, 0, b'3', b'2', b'F', b'C', b'1', 0]); // encoding
    expected.push(0); // is_bigendian
    expected.push(0); // padding to 4 for step
    expected.extend(8u32.to_le_bytes()); // step
    expected.extend(8u32.to_le_bytes()); // data's length
    expected.extend(1.5f32.to_le_bytes());
    expected.extend(f32::NAN.to_le_bytes());
    assert_eq!(cdr(&image), expected);
    assert_eq!(image.depth_at(0, 0), Some(1.5));
    assert!(image.depth_at(1, 0).is_some_and(f32::is_nan));
    assert_eq!(image.depth_at(2, 0), None);
    assert_eq!(image.depth_at(0, 1), None);
    let bytes_back: (Image, usize) =
        deserialize_from_cdr_with_rep_id(&cdr(&image), RepresentationIdentifier::CDR_LE)
            .expect("deserializes");
    assert_eq!(bytes_back.0.depth_at(0, 0), Some(1.5));
}

#[test]
fn types_carry_their_ros_names() {
    assert_eq!(
        JointState::message_type_name().dds_msg_type(),
        "sensor_msgs::msg::dds_::JointState_"
    );
    assert_eq!(
        TFMessage::message_type_name().dds_msg_type(),
        "tf2_msgs::msg::dds_::TFMessage_"
    );
    assert_eq!((Header::PACKAGE, Header::NAME), ("std_msgs", "Header"));
    assert_eq!(Time::NAME, "Time");
    assert_eq!(Detection3DArray::PACKAGE, "vision_msgs");
    assert_eq!(
        (GripperCommand::PACKAGE, GripperCommand::NAME),
        ("control_msgs", "GripperCommand")
    );
    let action = FollowJointTrajectoryAction::action_type_name();
    assert_eq!(
        (action.package_name(), action.type_name()),
        ("control_msgs", "FollowJointTrajectory")
    );
    let action = GripperCommandAction::action_type_name();
    assert_eq!(action.type_name(), "GripperCommand");
    let action = PointHeadAction::action_type_name();
    assert_eq!(
        (action.package_name(), action.type_name()),
        ("control_msgs", "PointHead")
    );
    assert_eq!(
        Image::message_type_name().dds_msg_type(),
        "sensor_msgs::msg::dds_::Image_"
    );
    let action = NavigateToPoseAction::action_type_name();
    assert_eq!(
        (action.package_name(), action.type_name()),
        ("nav2_msgs", "NavigateToPose")
    );
}

fn assert_isometry_near(a: &Isometry, b: &Isometry) {
    assert!(
        (a.translation.vector - b.translation.vector).norm() < 1e-12,
        "{a} vs {b}"
    );
    assert!(a.rotation.angle_to(&b.rotation) < 1e-9, "{a} vs {b}");
}

#[test]
fn isometries_round_trip_through_poses_and_transforms() {
    let cases = [
        Isometry::identity(),
        Isometry::new(Vector::new(1.0, -2.0, 0.25), Vector::new(0.0, 0.0, 1.2)),
        Isometry::new(Vector::new(-0.3, 0.0, 4.0), Vector::new(0.7, -0.4, 2.9)),
        // A half turn: w = 0.
        Isometry::from_parts(
            Vector::new(0.0, 1.0, 0.0).into(),
            Rotation::from_axis_angle(&Vector::x_axis(), std::f64::consts::PI),
        ),
    ];
    for iso in cases {
        let pose = Pose::from(iso);
        assert_eq!(pose.position.x, iso.translation.x);
        assert_eq!(pose.orientation.w, iso.rotation.quaternion().w);
        assert_eq!(pose.orientation.x, iso.rotation.quaternion().i);
        assert_isometry_near(&Isometry::try_from(pose).unwrap(), &iso);

        // Through the wire as well.
        let wire = cdr(&pose);
        let (back, _): (Pose, usize) =
            deserialize_from_cdr_with_rep_id(&wire, RepresentationIdentifier::CDR_LE).unwrap();
        assert_isometry_near(&Isometry::try_from(back).unwrap(), &iso);

        let transform = Transform::from(iso);
        assert_eq!(transform.translation.z, iso.translation.z);
        assert_isometry_near(&Isometry::try_from(transform).unwrap(), &iso);
    }
}

#[test]
fn vectors_and_points_convert_both_ways() {
    let v = Vector::new(1.0, 2.0, 3.0);
    let ros = Vector3::from(v);
    assert_eq!((ros.x, ros.y, ros.z), (1.0, 2.0, 3.0));
    assert_eq!(Vector::from(ros), v);
    let p = Point::new(-1.0, 0.5, 9.0);
    let ros = geo::Point::from(p);
    assert_eq!((ros.x, ros.y, ros.z), (-1.0, 0.5, 9.0));
    assert_eq!(Point::from(ros), p);
}

#[test]
fn time_converts_to_and_from_seconds() {
    let t = Time::from_secs_f64(12.345_678_9);
    assert_eq!(t.sec, 12);
    assert!((i64::from(t.nanosec) - 345_678_900).abs() <= 1, "{t:?}");
    assert!((t.as_secs_f64() - 12.345_678_9).abs() < 1e-9);
    assert_eq!(Time::default(), Time::ZERO);
    assert_eq!(Duration::default().as_secs_f64(), 0.0);
}
