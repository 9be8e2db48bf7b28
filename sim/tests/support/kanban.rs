//! The kanban box exchange (the published kanban scenario) written directly against the
//! primitives, the way the skills will do it: drive to the workstation, pick a full box,
//! drive to the warehouse shelf, place it, pick up an empty box, drive back, place it on
//! the workstation. Boxes are taken by the rim of a long side wall, which both grippers
//! can close on. Where the robot has guarded motion the approach and the
//! placing descent use it; otherwise plain moves.

use skillhost_robot::*;
use skillhost_sim::SimRobot;
use skillhost_sim::world::BOX_WALL;

/// Height of the pre-grasp pose above the grasp [m].
const CLEARANCE: Real = 0.10;
/// Height a held box is lifted to and carried at: clear of the boxes beside it [m].
const LIFT: Real = 0.18;
const OPENING: Real = 0.05;

fn down(yaw: Real) -> Rotation {
    Rotation::from_axis_angle(&Vector::z_axis(), yaw)
        * Rotation::from_axis_angle(&Vector::y_axis(), std::f64::consts::FRAC_PI_2)
}

fn up(p: &Isometry, dz: Real) -> Isometry {
    Isometry::from_parts((p.translation.vector + Vector::z() * dz).into(), p.rotation)
}

/// Where to stand at a fixture: its approach pose for this robot.
pub fn approach(r: &SimRobot, fixture: &str) -> Isometry {
    r.world().fixture(fixture).expect("fixture").approach(
        r.profile().base.footprint[0],
        skillhost_sim::scenario::APPROACH_GAP,
    )
}

fn guarded(r: &SimRobot) -> bool {
    r.profile().has(Capability::GuardedMotion)
}

/// Finds `item` by sensing and picks it by the rim of a side wall.
pub fn pick(r: &mut SimRobot, item: &str) -> Result<()> {
    let base = r.base_pose();
    // Look where the box is known to be (what the world model would say), in the
    // robot's own frame. QR robots read the id; tabletop robots see models and take the
    // box detected nearest to that place.
    let known =
        (r.true_base() * base.inverse()).inverse() * r.world().item(item).expect("item").pose;
    let region = Region {
        center: known,
        size: Vector::new(0.4, 0.4, 0.3),
    };
    let seen = r.detect(Some(&region))?;
    let dist = |p: &Isometry| (p.translation.vector - known.translation.vector).norm();
    let d = if r.profile().has(Capability::CodeDetection) {
        seen.iter().find(|d| d.label.as_deref() == Some(item))
    } else {
        seen.iter()
            .filter(|d| d.kind == "box")
            .min_by(|a, b| dist(&a.pose).total_cmp(&dist(&b.pose)))
    }
    .ok_or_else(|| PrimitiveError::Failed(format!("{item} not seen")))?
    .clone();
    let size = d.size;
    // A long side wall, the one nearer the robot's centre line: the tool stays as far
    // out as the box's centre, which both arms reach comfortably.
    let toward = (base.translation.vector - d.pose.translation.vector).normalize();
    let ay = d.pose.rotation * Vector::y();
    let sign = if ay.dot(&toward) > 0.0 { 1.0 } else { -1.0 };
    let rim = d.pose
        * Point::new(
            0.0,
            sign * (size.y / 2.0 - BOX_WALL / 2.0),
            size.z / 2.0 - 0.02,
        );
    let normal = ay * sign;
    let grasp = Isometry::from_parts(
        rim.coords.into(),
        down(normal.y.atan2(normal.x) - std::f64::consts::FRAC_PI_2),
    );
    r.open(OPENING)?;
    r.move_to(&up(&grasp, CLEARANCE))?;
    if guarded(r) {
        r.move_guarded(
            &-Vector::z(),
            &Guard {
                max_distance: CLEARANCE,
                stop_on_contact: true,
                max_force: None,
            },
        )?;
    } else {
        r.move_to(&grasp)?;
    }
    if r.close(30.0)?.state != GripState::Holding {
        return Err(PrimitiveError::Failed("closed on nothing".into()));
    }
    let held = r.tool_pose();
    r.move_to(&up(&held, LIFT))?;
    Ok(())
}

/// Places the held box on `fixture` at `at` (surface coordinates from its centre).
pub fn place(r: &mut SimRobot, fixture: &str, at: [Real; 2], item: &str) -> Result<()> {
    let f = r.world().fixture(fixture).expect("fixture").clone();
    let spot = f.surface() * Point::new(at[0], at[1], 0.0);
    place_at(r, &Isometry::translation(spot.x, spot.y, spot.z), item)
}

/// Places the held box with its bottom centre at `bottom` (believed frame), keeping
/// its orientation: over the spot, down (guarded where the robot can), open, away.
pub fn place_at(r: &mut SimRobot, bottom: &Isometry, item: &str) -> Result<()> {
    let it = r.world().item(item).expect("item").clone();
    // Item pose relative to the tool stays as grasped.
    let tool = r.tool_pose();
    let offset = tool.inverse() * (r.true_base() * r.base_pose().inverse()).inverse() * it.pose;
    let spot = bottom.translation.vector + Vector::z() * (it.size.z / 2.0 + 0.01);
    let box_goal = Isometry::from_parts(spot.into(), it.pose.rotation);
    let tool_goal = box_goal * offset.inverse();
    let pre = up(&tool_goal, LIFT);
    let ahead = r
        .base_pose()
        .inverse_transform_point(&pre.translation.vector.into())
        .x
        > 0.3;
    if !guarded(r) && ahead {
        // A blind arm, onto a fixture ahead: across at the current height in short
        // steps, so that the load does not swing through the boxes beside the place.
        let from = r.tool_pose();
        let over = up(&pre, (from.translation.z - pre.translation.z).max(0.0));
        let n = ((over.translation.vector - from.translation.vector).norm() / 0.05).ceil() as usize;
        for k in 1..=n {
            r.move_to(&from.lerp_slerp(&over, k as Real / n as Real))?;
        }
    }
    r.move_to(&pre)?;
    if guarded(r) {
        r.move_guarded(
            &-Vector::z(),
            &Guard {
                max_distance: LIFT + 0.03,
                stop_on_contact: true,
                max_force: None,
            },
        )?;
    } else {
        r.move_to(&tool_goal)?;
    }
    r.open(OPENING)?;
    let now = r.tool_pose();
    r.move_to(&up(&now, CLEARANCE))?;
    Ok(())
}

/// Drives to `goal`, first raising a held box straight up to the carry height above
/// everything on the work surfaces (the base checks only its own footprint on the way).
pub fn drive(r: &mut SimRobot, goal: &Isometry) -> Result<()> {
    if r.held().is_some() {
        // The carry height, or as near it as the arm reaches straight up.
        let tool = r.tool_pose();
        let lift = (0..=10)
            .map(|k| CARRY_HEIGHT - k as Real * 0.02 - tool.translation.z)
            .find(|l| *l <= 0.0 || r.can_reach(&up(&tool, *l)))
            .unwrap_or(0.0);
        if lift > 0.0 {
            r.move_to(&up(&tool, lift))?;
        }
    }
    r.navigate_to(goal).map(|_| ())
}

/// Tool height while carrying [m].
const CARRY_HEIGHT: Real = 1.2;

/// The seven steps. Returns the simulated time.
pub fn exchange(r: &mut SimRobot) -> Result<Real> {
    let ws = approach(r, "WORKSTATION");
    drive(r, &ws)?;
    pick(r, "BOX-3")?;
    let shelf = approach(r, "SHELF-2");
    drive(r, &shelf)?;
    place(r, "SHELF-2", [0.2, -0.08], "BOX-3")?;
    pick(r, "BOX-1")?;
    drive(r, &ws)?;
    place(r, "WORKSTATION", [0.2, -0.08], "BOX-1")?;
    Ok(r.clock())
}
