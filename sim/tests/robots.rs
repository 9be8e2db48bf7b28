//! The two simulated robots, primitive by primitive.

use rand::SeedableRng;
use skillhost_robot::*;
use skillhost_sim::events::to_json_lines;
use skillhost_sim::{Profile, Scenario, SimRobot};
use std::path::Path;
use std::sync::Arc;

/// A shelf with a top board and a middle board over its back half (SHELF), a
/// table (TABLE), and a small block and a box on the table.
const CELL: &str = r#"
name = "cell"
floor = [6.0, 6.0]
[robot]
start_at = "SHELF"
[[fixture]]
id = "SHELF"
kind = "shelf"
pose = [2.0, 2.0, 0.0]
size = [0.8, 0.5, 0.8]
[[fixture.part]]
center = [0.0, 0.0, 1.61]
size = [0.8, 0.5, 0.02]
[[fixture.part]]
center = [0.0, 0.1, 1.15]
size = [0.8, 0.3, 0.02]
[[fixture]]
id = "TABLE"
kind = "table"
pose = [4.5, 2.0, 0.0]
size = [0.8, 0.6, 0.85]
[[item]]
id = "BLOCK"
kind = "part"
model = "block"
on = "TABLE"
at = [-0.2, -0.15]
[[item]]
id = "BOX-1"
model = "KLT3147"
on = "TABLE"
at = [0.15, -0.12]
yaw_deg = 90.0
"#;

fn robot(profile: &str, start_at: &str, seed: u64) -> SimRobot {
    let text = CELL.replace(
        "start_at = \"SHELF\"",
        &format!("start_at = \"{start_at}\""),
    );
    let scenario = Scenario::parse(&text, Path::new("cell.toml")).unwrap();
    SimRobot::new(
        Arc::new(Profile::shipped(profile).unwrap()),
        &scenario,
        seed,
    )
}

/// Puts the tool at `target` directly, for set-up: the first IK solution whose arm is
/// clear of the fixtures.
fn place_tool(r: &mut SimRobot, target: &Isometry) {
    let chain = r.profile().chain.clone();
    let local = r.true_base().inverse() * target;
    let fixtures = skillhost_sim::collision::obstacles(
        &skillhost_sim::World {
            items: vec![],
            ..r.world().clone()
        },
        None,
    );
    for seed in 0..40 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let Some(q) = chain.inverse(&local, r.joints(), 10, &mut rng) else {
            continue;
        };
        let shapes = skillhost_sim::collision::robot_shapes(
            r.profile(),
            r.world(),
            &r.true_base(),
            &q,
            0.0,
            None,
        );
        let links: Vec<_> = shapes
            .into_iter()
            .filter(|m| m.part == skillhost_sim::collision::Part::Link)
            .collect();
        if skillhost_sim::collision::first_collision(&links, &fixtures).is_none() {
            r.set_joints(&q).unwrap();
            return;
        }
    }
    panic!(
        "set-up pose {:?} not reachable without collision",
        target.translation.vector.as_slice()
    );
}

fn pointing(dir: Rotation, x: Real, y: Real, z: Real) -> Isometry {
    Isometry::from_parts(Vector::new(x, y, z).into(), dir)
}

/// Tool x along world +y (into the shelf), horizontal.
fn forward() -> Rotation {
    Rotation::from_axis_angle(&Vector::z_axis(), std::f64::consts::FRAC_PI_2)
}

/// Tool x along world −z.
fn down() -> Rotation {
    Rotation::from_axis_angle(&Vector::y_axis(), std::f64::consts::FRAC_PI_2)
}

#[test]
fn pr2_plans_around_the_shelf_board_that_the_blind_arm_hits() {
    // From under the middle board to over it: straight through the board.
    let start = pointing(forward(), 2.1, 2.2, 0.95);
    let goal = pointing(forward(), 2.1, 2.2, 1.35);

    let mut pr2 = robot("pr2", "SHELF", 1);
    place_tool(&mut pr2, &start);
    let report = pr2.move_to(&goal).expect("the PR2 plans a way around");
    assert_eq!(report.strategy, MotionStrategy::Planned);
    let reached = pr2.tool_pose();
    assert!((reached.translation.vector - goal.translation.vector).norm() < 2e-3);
    let waypoints = match pr2.events().last() {
        Some(skillhost_sim::events::Event::Arm { waypoints, .. }) => *waypoints,
        other => panic!("expected an arm event, got {other:?}"),
    };
    assert!(
        waypoints > 2,
        "a detour needs intermediate way-points, got {waypoints}"
    );

    // The blind arm does not plan: its controller checks the joint motion against the
    // cell's map and refuses it before it moves.
    let mut lh = robot("little-helper", "SHELF", 1);
    place_tool(&mut lh, &start);
    let before = lh.tool_pose();
    let events = lh.events().len();
    match lh.move_to(&goal) {
        Err(PrimitiveError::Unreachable(why)) => {
            assert!(why.contains("sweep through `SHELF`"), "{why}");
        }
        other => panic!("expected the motion through SHELF refused, got {other:?}"),
    }
    assert!((lh.tool_pose().translation.vector - before.translation.vector).norm() < 1e-9);
    assert_eq!(lh.events().len(), events, "nothing moved, nothing hit");
}

#[test]
fn guarded_motion_stops_on_the_table_top() {
    let mut pr2 = robot("pr2", "TABLE", 2);
    pr2.open(0.08).unwrap();
    // Above the table, clear of the items.
    place_tool(&mut pr2, &pointing(down(), 4.5, 1.85, 1.10));
    let r = pr2
        .move_guarded(
            &-Vector::z(),
            &Guard {
                max_distance: 0.5,
                stop_on_contact: true,
                max_force: None,
            },
        )
        .unwrap();
    assert_eq!(r.stopped_by, StopReason::Contact("TABLE".into()));
    assert!(
        (r.pose.translation.z - 0.85).abs() < 2e-3,
        "stopped at z = {}",
        r.pose.translation.z
    );
    assert!((r.travelled - 0.25).abs() < 2e-3);
    assert!(r.duration > 0.0);
    // Without contact it goes the full distance.
    let r = pr2
        .move_guarded(
            &Vector::z(),
            &Guard {
                max_distance: 0.1,
                stop_on_contact: true,
                max_force: None,
            },
        )
        .unwrap();
    assert_eq!(r.stopped_by, StopReason::Distance);
    // The Little-Helper-like arm cannot do it at all.
    let mut lh = robot("little-helper", "TABLE", 2);
    let e = lh
        .move_guarded(
            &-Vector::z(),
            &Guard {
                max_distance: 0.1,
                stop_on_contact: true,
                max_force: None,
            },
        )
        .unwrap_err();
    assert!(
        matches!(&e, PrimitiveError::Unsupported(m) if m.contains("guarded-motion")),
        "{e}"
    );
}

#[test]
fn grippers_hold_what_fits_report_nothing_otherwise_and_have_their_own_stroke() {
    for profile in ["pr2", "little-helper"] {
        let mut r = robot(profile, "TABLE", 3);
        // Nothing between the fingers.
        r.open(0.08).unwrap();
        place_tool(&mut r, &pointing(down(), 4.5, 1.85, 1.10));
        let s = r.close(30.0).unwrap();
        assert_eq!((s.state, s.width), (GripState::NoPart, 0.0), "{profile}");
        // The 5 cm block, fingers across it.
        r.open(0.08).unwrap();
        let block = r.world().item("BLOCK").unwrap().pose.translation.vector;
        place_tool(&mut r, &pointing(down(), block.x, block.y, block.z + 0.01));
        let s = r.close(30.0).unwrap();
        assert_eq!(s.state, GripState::Holding, "{profile}");
        // Within the arm's IK accuracy of 5 mrad.
        assert!((s.width - 0.05).abs() < 1e-3, "{profile}: {}", s.width);
        assert_eq!(r.held(), Some("BLOCK"));
        // It travels with the tool ...
        let up = pointing(down(), block.x, block.y, block.z + 0.15);
        place_tool(&mut r, &up);
        let z = r.world().item("BLOCK").unwrap().pose.translation.z;
        assert!(
            (z - (block.z + 0.14)).abs() < 2e-3,
            "{profile}: block at {z}"
        );
        // ... and comes to rest on the table when released.
        r.open(0.08).unwrap();
        assert_eq!(r.held(), None);
        assert!((r.world().item("BLOCK").unwrap().pose.translation.z - block.z).abs() < 1e-9);
    }
    let mut pr2 = robot("pr2", "TABLE", 3);
    let mut lh = robot("little-helper", "TABLE", 3);
    assert!(
        matches!(pr2.open(0.10), Err(PrimitiveError::InvalidArgument(m)) if m.contains("0..0.090"))
    );
    assert!(lh.open(0.10).is_ok());
    assert!(lh.open(0.12).is_err());
}

#[test]
fn a_box_too_wide_for_the_gripper_is_taken_by_its_rim() {
    let mut pr2 = robot("pr2", "TABLE", 4);
    let b = pr2.world().item("BOX-1").unwrap().clone();
    // The box stands with its long side along world y; its +y wall's rim.
    let rim = b.pose * Point::new(b.size.x / 2.0 - 0.006, 0.0, b.size.z / 2.0 - 0.02);
    pr2.open(0.05).unwrap();
    // The fingers close along tool y, which for a top-down tool is world y: across
    // the wall.
    place_tool(&mut pr2, &Isometry::from_parts(rim.coords.into(), down()));
    let s = pr2.close(30.0).unwrap();
    assert_eq!(s.state, GripState::Holding);
    assert!(
        (s.width - skillhost_sim::world::BOX_WALL).abs() < 1e-3,
        "{}",
        s.width
    );
    assert_eq!(pr2.held(), Some("BOX-1"));
}

#[test]
fn the_grip_force_must_carry_the_weight_and_is_clamped_to_the_grippers_range() {
    // BOX-1 full of parts weighing 4 kg: two pads with friction 0.5 need 39.2 N.
    let text = CELL
        .replace("start_at = \"SHELF\"", "start_at = \"TABLE\"")
        .replace("yaw_deg = 90.0", "yaw_deg = 90.0\nfull = true\nmass = 4.0");
    let scenario = Scenario::parse(&text, Path::new("cell.toml")).unwrap();
    let grip = |force: Real| {
        let mut pr2 = SimRobot::new(Arc::new(Profile::shipped("pr2").unwrap()), &scenario, 4);
        let b = pr2.world().item("BOX-1").unwrap().clone();
        let rim = b.pose * Point::new(b.size.x / 2.0 - 0.006, 0.0, b.size.z / 2.0 - 0.02);
        pr2.open(0.05).unwrap();
        place_tool(&mut pr2, &Isometry::from_parts(rim.coords.into(), down()));
        let state = pr2.close(force).unwrap().state;
        let log = to_json_lines(pr2.events());
        (state, pr2.held().map(str::to_string), log)
    };
    let (state, held, log) = grip(30.0);
    assert_eq!((state, held), (GripState::NoPart, None));
    assert!(
        log.contains(
            "BOX-1 (4.00 kg) slipped out of the fingers: a grip of 30 N holds at most 3.06 kg"
        ),
        "{log}"
    );
    let (state, held, _) = grip(45.0);
    assert_eq!(
        (state, held.as_deref()),
        (GripState::Holding, Some("BOX-1"))
    );
    // Asking for more than the PR2's 100 N gives 100 N: enough for 4 kg.
    assert_eq!(grip(1.0e6).0, GripState::Holding);
    // Asking for less than its 10 N minimum gives 10 N, which 4 kg is too heavy for.
    let (_, _, log) = grip(0.0);
    assert!(log.contains("a grip of 10 N"), "{log}");
    let mut pr2 = SimRobot::new(Arc::new(Profile::shipped("pr2").unwrap()), &scenario, 4);
    assert!(matches!(
        pr2.close(Real::NAN),
        Err(PrimitiveError::InvalidArgument(_))
    ));
}

#[test]
fn detection_sees_only_what_is_in_view_and_range_with_bounded_seeded_noise() {
    let scenario = Scenario::shipped("logistics").unwrap();
    let lh = Arc::new(Profile::shipped("little-helper").unwrap());
    let pr2 = Arc::new(Profile::shipped("pr2").unwrap());
    let mut qr = SimRobot::new(lh.clone(), &scenario, 5);
    let seen: Vec<String> = qr
        .detect(None)
        .unwrap()
        .into_iter()
        .filter_map(|d| d.label)
        .collect();
    assert_eq!(seen.len(), 2, "{seen:?}");
    assert!(seen.contains(&"BOX-2".to_string()) && seen.contains(&"BOX-3".to_string()));
    // SHELF-2 is beyond the camera's range from the workstation.
    let shelf = scenario.world.fixture("SHELF-2").unwrap().surface();
    let region = Region {
        center: shelf,
        size: Vector::new(1.0, 1.0, 0.6),
    };
    assert!(qr.detect(Some(&region)).unwrap().is_empty());
    // The tabletop detector reports the object-database label, not the id.
    let mut tt = SimRobot::new(pr2, &scenario, 5);
    let labels: Vec<_> = tt
        .detect(None)
        .unwrap()
        .into_iter()
        .filter_map(|d| d.label)
        .collect();
    assert_eq!(labels, ["KLT3147", "KLT3147"]);
    // Noise: bounded by 3 sigma of the QR model, not zero, and a function of the seed.
    let truth = scenario
        .world
        .item("BOX-2")
        .unwrap()
        .pose
        .translation
        .vector;
    let sample = |seed: u64| -> Vec<Real> {
        let mut r = SimRobot::new(lh.clone(), &scenario, seed);
        (0..30)
            .map(|_| {
                let d = r
                    .detect(None)
                    .unwrap()
                    .into_iter()
                    .find(|d| d.label.as_deref() == Some("BOX-2"))
                    .unwrap();
                (d.pose.translation.vector - truth).norm()
            })
            .collect()
    };
    let a = sample(7);
    let start = SimRobot::new(lh.clone(), &scenario, 7).true_base();
    let camera =
        (start * Point::new(lh.sensor.mount[0], lh.sensor.mount[1], lh.sensor.mount[2])).coords;
    let bound = 3.0 * 0.002 * (truth - camera).norm().powi(2) * 3f64.sqrt();
    assert!(
        a.iter().all(|e| *e <= bound + 1e-12),
        "max error {:?} > {bound}",
        a.iter().cloned().fold(0.0, Real::max)
    );
    assert!(a.iter().any(|e| *e > 0.0));
    assert_eq!(a, sample(7));
    assert_ne!(a, sample(8));
}

#[test]
fn navigation_goes_around_fixtures_and_carries_localisation_error() {
    let scenario = Scenario::shipped("logistics").unwrap();
    let lh = Arc::new(Profile::shipped("little-helper").unwrap());
    let mut r = SimRobot::new(lh.clone(), &scenario, 9);
    let goal = scenario
        .world
        .fixture("SHELF-2")
        .unwrap()
        .approach(lh.base.footprint[0], skillhost_sim::scenario::APPROACH_GAP);
    let rep = r.navigate_to(&goal).unwrap();
    assert!(
        rep.duration > rep.distance / lh.base.max_lin_vel,
        "acceleration and turns take time"
    );
    let believed = r.base_pose();
    assert!((believed.translation.vector - goal.translation.vector).norm() <= lh.base.goal_tol_xy);
    let truth = r.true_base();
    let off = (truth.translation.vector - believed.translation.vector).norm();
    assert!(
        off <= 3.0 * lh.base.pose_noise_xy_sigma * 2f64.sqrt() + 1e-12,
        "{off}"
    );
    // Into a fixture: refused, and the base stays.
    let feeder = scenario.world.fixture("FEEDER").unwrap().pose;
    let e = r.navigate_to(&feeder).unwrap_err();
    assert!(
        matches!(&e, PrimitiveError::Unreachable(m) if m.contains("overlap FEEDER")),
        "{e}"
    );
    assert_eq!(r.base_pose(), believed);
}

#[test]
fn no_drive_strands_the_base_at_the_floors_edge() {
    let scenario = Scenario::shipped("logistics").unwrap();
    for profile in ["pr2", "little-helper"] {
        let p = Arc::new(Profile::shipped(profile).unwrap());
        let mut r = SimRobot::new(p.clone(), &scenario, 3);
        let before = r.true_base();
        // On the floor, but 2 cm from its edge: the footprint would hang over it.
        for goal in [
            math::planar(0.02, 2.0, 0.0),
            math::planar(2.0, scenario.world.floor[1] - 0.02, 1.0),
        ] {
            let e = r.navigate_to(&goal).unwrap_err();
            assert!(
                matches!(&e, PrimitiveError::Unreachable(m) if m.contains("footprint would leave the floor")),
                "{profile}: {e}"
            );
            assert_eq!(r.true_base(), before, "{profile}: the base stays");
        }
        // Velocity control stops at the edge with the whole footprint on the floor.
        let mut s = r.snapshot();
        s.base_true = math::planar(p.base.footprint[0], 2.0, std::f64::consts::PI);
        s.base_belief = s.base_true;
        r.restore(&s).unwrap();
        let back = BaseVelocity {
            forward: 0.3,
            ..Default::default()
        };
        let mut stopped = false;
        for _ in 0..100 {
            if let Err(PrimitiveError::Collision { with, .. }) = r.drive(&back, 0.1) {
                assert_eq!(with, "the edge of the floor");
                stopped = true;
                break;
            }
        }
        assert!(stopped, "{profile}: drove off the floor");
        // A base already over the edge (a state from before this check) drives back.
        let mut s = r.snapshot();
        s.base_true = math::planar(-0.03, 2.0, 0.0);
        s.base_belief = s.base_true;
        r.restore(&s).unwrap();
        let home = scenario.start_pose(&p);
        r.navigate_to(&home)
            .unwrap_or_else(|e| panic!("{profile}: stranded: {e}"));
        assert!((r.true_base().translation.vector - home.translation.vector).norm() < 0.2);
    }
}

#[test]
fn the_same_seed_gives_a_byte_identical_event_log_and_another_seed_does_not() {
    let run = |seed: u64| {
        let scenario = Scenario::shipped("logistics").unwrap();
        let lh = Arc::new(Profile::shipped("little-helper").unwrap());
        let mut r = SimRobot::new(lh.clone(), &scenario, seed);
        r.detect(None).unwrap();
        let goal = scenario
            .world
            .fixture("FEEDER")
            .unwrap()
            .approach(lh.base.footprint[0], skillhost_sim::scenario::APPROACH_GAP);
        r.navigate_to(&goal).unwrap();
        r.open(0.08).unwrap();
        r.detect(None).unwrap();
        r.close(20.0).unwrap();
        to_json_lines(r.events())
    };
    let a = run(42);
    assert_eq!(a, run(42));
    assert_ne!(a, run(43));
    assert!(a.lines().count() >= 6, "{a}");
}

#[test]
fn a_disturbance_while_driving_takes_the_held_item() {
    use skillhost_sim::disturbance::parse;
    let d = parse(
        "[[disturbance]]\nwhen = { while-driving = 1 }\naction = \"remove-held\"\n",
        Path::new("d.toml"),
    )
    .unwrap();
    let mut r = robot("little-helper", "TABLE", 6).with_disturbances(d);
    r.open(0.08).unwrap();
    let block = r.world().item("BLOCK").unwrap().pose.translation.vector;
    place_tool(&mut r, &pointing(down(), block.x, block.y, block.z + 0.01));
    assert_eq!(r.close(30.0).unwrap().state, GripState::Holding);
    let shelf = Scenario::parse(CELL, Path::new("c"))
        .unwrap()
        .world
        .fixture("SHELF")
        .unwrap()
        .approach(0.95, skillhost_sim::scenario::APPROACH_GAP);
    r.navigate_to(&shelf).unwrap();
    assert_eq!(r.gripper_status().state, GripState::NoPart);
    assert_eq!(r.held(), None);
    assert!(!r.world().item("BLOCK").unwrap().present);
    let bad = parse(
        "[[disturbance]]\nwhen = { sometime = 1 }\naction = \"remove-held\"\n",
        Path::new("d.toml"),
    )
    .unwrap_err();
    assert!(bad.to_string().contains("d.toml"), "{bad}");
}

#[test]
fn an_observation_says_what_it_covered_and_what_solid_parts_hide() {
    let scenario = Scenario::shipped("logistics").unwrap();
    for name in ["little-helper", "pr2"] {
        let profile = Arc::new(Profile::shipped(name).unwrap());
        let mut r = SimRobot::new(profile.clone(), &scenario, 5);
        let ws = scenario.world.fixture("WORKSTATION").unwrap();
        let box2 = scenario
            .world
            .item("BOX-2")
            .unwrap()
            .pose
            .translation
            .vector;
        let region = Region {
            center: ws.surface() * Isometry::translation(0.0, 0.0, 0.15),
            size: Vector::new(0.5, 0.4, 0.3),
        };
        // The workstation in front: fully covered, BOX-2's place visible.
        let shelf = scenario.world.fixture("SHELF-2").unwrap().surface();
        let far = Point::from(shelf.translation.vector + Vector::z() * 0.1);
        let o = r.observe(Some(&region), &[box2.into(), far]).unwrap();
        assert!(o.coverage > 0.9, "{name}: {}", o.coverage);
        assert_eq!(
            o.probes[1],
            Visibility::OutOfView,
            "{name}: outside the region"
        );
        assert!(o.view.in_view(&box2.into()), "{name}");
        assert_eq!(o.detections.len(), 2, "{name}");
        // Aimed at BOX-2: its place is visible with room for the localisation error.
        let aimed = Region {
            center: Isometry::translation(box2.x, box2.y, box2.z),
            size: Vector::repeat(0.4),
        };
        let o = r.observe(Some(&aimed), &[box2.into()]).unwrap();
        assert_eq!(o.probes, [Visibility::Visible], "{name}");
        // SHELF-2, 4+ m away: beyond both cameras' range, nothing covered.
        let o = r
            .observe(
                Some(&Region {
                    center: shelf,
                    size: Vector::new(0.8, 0.5, 0.3),
                }),
                &[far],
            )
            .unwrap();
        assert_eq!(o.coverage, 0.0, "{name}");
        assert_eq!(o.probes, [Visibility::OutOfView], "{name}");
        assert!(o.detections.is_empty(), "{name}");
        // A point behind the workstation's body, seen from in front of it: hidden.
        let behind = ws.pose * Point::new(0.0, ws.size.y / 2.0 + 0.05, 0.4);
        let o = r.observe(None, &[behind]).unwrap();
        let all_around = Region {
            center: Isometry::translation(behind.x, behind.y, behind.z),
            size: Vector::repeat(0.2),
        };
        let aimed = r.observe(Some(&all_around), &[behind]).unwrap();
        assert_eq!(aimed.probes, [Visibility::Occluded], "{name}");
        assert!(aimed.coverage < 0.5, "{name}: {}", aimed.coverage);
        assert_ne!(o.probes, [Visibility::Visible], "{name}");
        // Bounded and checked input.
        assert!(r.observe(None, &vec![behind; MAX_PROBES + 1]).is_err());
        assert!(r.observe(None, &[Point::new(f64::NAN, 0.0, 0.0)]).is_err());
    }
}

#[test]
fn velocity_control_keeps_to_the_base_limits_and_stops_short_of_a_fixture() {
    for profile in ["pr2", "little-helper"] {
        let mut r = robot(profile, "TABLE", 0);
        let spec = r.profile().base.clone();
        let start = r.true_base();
        let v = BaseVelocity {
            forward: -5.0,
            lateral: 5.0,
            turn: 0.0,
        };
        // Backing away from the table: the speed ramps up at the acceleration limit
        // and stays at the speed limit; a differential base does not move sideways.
        let dt = 0.1;
        for _ in 0..12 {
            r.drive(&v, dt).unwrap();
        }
        let moved = start.inverse() * r.true_base();
        let (t, a, top) = (1.2, spec.max_lin_acc, spec.max_lin_vel);
        let ramp = top / a;
        let want = if t <= ramp {
            0.5 * a * t * t
        } else {
            top * (t - ramp) + 0.5 * a * ramp * ramp
        };
        assert!(
            (moved.translation.x + want).abs() < 0.02 + spec.max_lin_acc * dt * dt,
            "{profile}: backed {:.3} m, want {want:.3}",
            -moved.translation.x
        );
        if spec.max_lat_vel == 0.0 {
            assert!(moved.translation.y.abs() < 1e-9, "{profile}: sideways");
        } else {
            assert!(moved.translation.y > 0.1, "{profile}: no sideways motion");
        }
        // The belief moved the same way (odometry); a cycle of dt ≤ 0 is refused.
        assert!(
            (r.base_pose().translation.vector - r.true_base().translation.vector).norm() < 0.05
        );
        assert!(matches!(
            r.drive(&v, 0.0),
            Err(PrimitiveError::InvalidArgument(_))
        ));
        // Forwards into the table: stopped where the footprint would touch it.
        let mut r = robot(profile, "TABLE", 0);
        let forward = BaseVelocity {
            forward: 0.3,
            ..Default::default()
        };
        let hit = (0..200).find_map(|_| r.drive(&forward, 0.05).err());
        assert!(
            matches!(&hit, Some(PrimitiveError::Collision { with, .. }) if with == "TABLE"),
            "{profile}: {hit:?}"
        );
        let before = r.true_base();
        // Pushing on gets no further than creeping up to the table from rest.
        let errors = (0..50).filter(|_| r.drive(&forward, 0.05).is_err()).count();
        let crept = (r.true_base().translation.vector - before.translation.vector).norm();
        assert!(
            errors > 0 && crept < 0.02,
            "{profile}: {errors} stops, crept {crept:.3} m"
        );
    }
}

#[test]
fn each_arm_reaches_as_far_as_its_robot_and_no_pose_it_can_reach_lies_beyond() {
    for profile in ["pr2", "little-helper"] {
        let r = robot(profile, "SHELF", 1);
        let reach = r.info().reach.expect("a simulated arm knows its reach");
        // Sourced arm lengths: the PR2's arm reaches about 0.8–0.9 m from the
        // shoulder, the Little-Helper's KUKA about 0.8–1.1 m.
        assert!((0.6..1.3).contains(&reach.radius), "{profile}: {reach:?}");
        // Every tool pose the arm can take lies within the circle.
        let base = r.base_pose();
        let mount = base * Point::new(reach.mount[0], reach.mount[1], 0.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let profile_data = Profile::shipped(profile).unwrap();
        for _ in 0..500 {
            let q = profile_data.chain.random(&mut rng);
            let tool = base * Point::from(profile_data.chain.tool(&q).translation.vector);
            let d = (tool.x - mount.x).hypot(tool.y - mount.y);
            assert!(d <= reach.radius + 0.02, "{profile}: {d} beyond {reach:?}");
        }
    }
}

#[test]
fn a_blind_arm_refuses_a_short_turn_of_its_load_past_the_wrist_limit_and_turns_the_other_way() {
    let mut r = robot("little-helper", "TABLE", 3);
    r.open(0.08).unwrap();
    let block = r.world().item("BLOCK").unwrap().pose.translation.vector;
    place_tool(&mut r, &pointing(down(), block.x, block.y, block.z + 0.01));
    assert_eq!(r.close(30.0).unwrap().state, GripState::Holding);
    // The load in the air, in the posture in which the clear-workstation task once met
    // it: the wrist's bend (a6) at its limit, its turn (a7) 0.28 rad from its own.
    let chain = r.profile().chain.clone();
    let q = [-1.0366, -0.9853, 2.0813, 1.3864, -0.9957, -2.0944, -2.6864];
    r.set_joints(&q).unwrap();
    let mut past = q.to_vec();
    past[6] -= 0.45;
    let turn = chain.tool(&q).inverse() * chain.tool(&past);
    let (before, load) = (r.joints().to_vec(), r.world().item("BLOCK").unwrap().pose);
    let err = r.move_to(&(r.tool_pose() * turn)).unwrap_err();
    assert!(
        matches!(&err, PrimitiveError::Unreachable(m) if m.contains("short way")),
        "{err}"
    );
    assert_eq!(r.joints(), before.as_slice(), "the arm moved");
    assert_eq!(
        r.world().item("BLOCK").unwrap().pose,
        load,
        "the load moved"
    );
    // The same turn the other way round is a linear motion.
    r.move_to(&(r.tool_pose() * turn.inverse())).unwrap();
    assert_eq!(r.held(), Some("BLOCK"));
    assert!(r.joints()[6] > q[6] + 0.3, "{:?}", r.joints());
}
