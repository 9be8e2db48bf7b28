//! The simulated ground truth: fixtures on the floor and movable items, as parry3d
//! shapes with nalgebra poses.

use parry3d_f64::shape::SharedShape;
use skillhost_robot::{Isometry, Point, Real, Rotation, Vector};

/// Wall thickness of a small load carrier (incl. its rim) [m]. G: VDA KLT walls are a few
/// mm, the rim lip makes the graspable edge thicker.
pub const BOX_WALL: Real = 0.012;

/// Slack used when deciding what rests on what [m].
pub const REST_SLACK: Real = 0.01;

/// A fixed thing on the floor: table, shelf, workstation, feeder, press table, ...
#[derive(Debug, Clone, PartialEq)]
pub struct Fixture {
    /// Id, e.g. `SHELF-1`.
    pub id: String,
    /// Kind (a world-model kind: `shelf`, `workstation`, `feeder`, `table`, ...).
    pub kind: String,
    /// Centre of the footprint on the floor; x along the width, y along the depth, the
    /// front is the −y side.
    pub pose: Isometry,
    /// Width, depth, surface height [m].
    pub size: Vector,
    /// Clear height above the surface where items can stand [m].
    pub clear: Real,
    /// Extra solid parts (e.g. a shelf's upper board): pose in the fixture frame and full
    /// extents.
    pub parts: Vec<(Isometry, Vector)>,
    /// `full` or `empty`: which boxes this location stores.
    pub accepts: Option<String>,
    /// Payload of the QR marker on the station, if it has one.
    pub marker: Option<String>,
    /// Where along its width (x, from the centre) a robot stands to work at it [m].
    pub approach_offset: Real,
    /// Whether the fixture has received contents (feeders).
    pub full: bool,
    /// A push button on its surface (machines).
    pub button: Option<Button>,
    /// Whether its button has been pressed (the machine runs).
    pub activated: bool,
}

/// A push button: a cylindrical cap on a solid pedestal. The cap yields to whatever
/// pushes it, up to its travel, and switches at `actuation`; below the travel it is as
/// solid as the pedestal.
#[derive(Debug, Clone, PartialEq)]
pub struct Button {
    /// Centre of the cap's top at rest, in the fixture frame [m].
    pub top: Point,
    /// Cap radius [m].
    pub radius: Real,
    /// Cap travel [m].
    pub travel: Real,
    /// Depth at which it switches [m].
    pub actuation: Real,
    /// Spring force at the actuation depth [N].
    pub force: Real,
}

impl Button {
    /// Spring stiffness of the cap [N/m].
    pub fn stiffness(&self) -> Real {
        self.force / self.actuation
    }
}

impl Fixture {
    /// Pose of the centre of the top surface.
    pub fn surface(&self) -> Isometry {
        self.pose * Isometry::translation(0.0, 0.0, self.size.z)
    }

    /// Solid body: a block from the floor to the surface, the extra parts and a button's
    /// pedestal, in the fixture frame.
    pub fn shape(&self) -> SharedShape {
        let mut parts = vec![(
            Isometry::translation(0.0, 0.0, self.size.z / 2.0),
            SharedShape::cuboid(self.size.x / 2.0, self.size.y / 2.0, self.size.z / 2.0),
        )];
        for (pose, size) in &self.parts {
            parts.push((
                *pose,
                SharedShape::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0),
            ));
        }
        if let Some(b) = &self.button {
            // The pedestal, from the surface up to the cap's lowest position.
            let h = (b.top.z - b.travel - self.size.z).max(1e-3);
            parts.push((
                Isometry::translation(b.top.x, b.top.y, self.size.z + h / 2.0),
                SharedShape::cylinder(h / 2.0, b.radius),
            ));
        }
        SharedShape::compound(parts)
    }

    /// The button's cap pushed `depth` [m] down, as a world pose and shape.
    pub fn button_cap(&self, depth: Real) -> Option<(Isometry, SharedShape)> {
        let b = self.button.as_ref()?;
        let centre = b.top - Vector::z() * (depth + b.travel / 2.0);
        Some((
            self.pose * Isometry::translation(centre.x, centre.y, centre.z),
            SharedShape::cylinder(b.travel / 2.0, b.radius),
        ))
    }

    /// Where a robot with base footprint length `robot_length` stands to work at this
    /// fixture: in front of it (at its working position along the width), facing it,
    /// `gap` [m] from its front edge.
    pub fn approach(&self, robot_length: Real, gap: Real) -> Isometry {
        let back = self.size.y / 2.0 + gap + robot_length / 2.0;
        // Facing +y of the fixture frame: base x along fixture +y.
        self.pose
            * Isometry::new(
                Vector::new(self.approach_offset, -back, 0.0),
                Vector::z() * std::f64::consts::FRAC_PI_2,
            )
    }

    /// Whether a world point lies over the surface footprint (x, y only).
    pub fn over(&self, p: &Point) -> bool {
        let l = self.pose.inverse_transform_point(p);
        l.x.abs() <= self.size.x / 2.0 && l.y.abs() <= self.size.y / 2.0
    }
}

/// Shape of a movable item.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ItemShape {
    /// An open box (small load carrier) with walls of [`BOX_WALL`].
    Box,
    /// A solid block.
    Block,
    /// An upright cylinder of the item's x extent as diameter.
    Cylinder,
}

/// A movable item.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    /// Id, e.g. `BOX-1`.
    pub id: String,
    /// World-model kind (`box`, `part`).
    pub kind: String,
    /// Object-database label, e.g. `KLT3147` (what a tabletop detector reports).
    pub model: String,
    /// Shape.
    pub shape: ItemShape,
    /// Full extents [m].
    pub size: Vector,
    /// Pose of the item's centre.
    pub pose: Isometry,
    /// Whether it has contents.
    pub full: bool,
    /// Mass with its contents [kg]: what the grip must hold.
    pub mass: Real,
    /// QR code payload, if it carries one.
    pub code: Option<String>,
    /// Whether it is still in the world (a disturbance can take it away).
    pub present: bool,
}

impl Item {
    /// Collision shape in the item frame.
    pub fn shape(&self) -> SharedShape {
        let (hx, hy, hz) = (self.size.x / 2.0, self.size.y / 2.0, self.size.z / 2.0);
        match self.shape {
            ItemShape::Block => SharedShape::cuboid(hx, hy, hz),
            ItemShape::Cylinder => SharedShape::cylinder(hz, hx),
            ItemShape::Box => {
                let t = BOX_WALL / 2.0;
                SharedShape::compound(vec![
                    (
                        Isometry::translation(0.0, 0.0, -hz + t),
                        SharedShape::cuboid(hx, hy, t),
                    ),
                    (
                        Isometry::translation(hx - t, 0.0, 0.0),
                        SharedShape::cuboid(t, hy, hz),
                    ),
                    (
                        Isometry::translation(-hx + t, 0.0, 0.0),
                        SharedShape::cuboid(t, hy, hz),
                    ),
                    (
                        Isometry::translation(0.0, hy - t, 0.0),
                        SharedShape::cuboid(hx, t, hz),
                    ),
                    (
                        Isometry::translation(0.0, -hy + t, 0.0),
                        SharedShape::cuboid(hx, t, hz),
                    ),
                ])
            }
        }
    }

    /// The parts a parallel gripper can close on, as (pose in the item frame, full
    /// extents): the whole item, and for a box each of its four walls' top rims.
    pub fn grasp_features(&self) -> Vec<(Isometry, Vector)> {
        let mut f = vec![(Isometry::identity(), self.size)];
        if self.shape == ItemShape::Box {
            let (hx, hy, hz) = (self.size.x / 2.0, self.size.y / 2.0, self.size.z / 2.0);
            let rim = 0.04_f64.min(self.size.z);
            let z = hz - rim / 2.0;
            let t = BOX_WALL;
            f.push((
                Isometry::translation(hx - t / 2.0, 0.0, z),
                Vector::new(t, self.size.y, rim),
            ));
            f.push((
                Isometry::translation(-hx + t / 2.0, 0.0, z),
                Vector::new(t, self.size.y, rim),
            ));
            f.push((
                Isometry::translation(0.0, hy - t / 2.0, z),
                Vector::new(self.size.x, t, rim),
            ));
            f.push((
                Isometry::translation(0.0, -hy + t / 2.0, z),
                Vector::new(self.size.x, t, rim),
            ));
        }
        f
    }

    /// The item's bottom centre.
    pub fn bottom(&self) -> Point {
        self.pose * Point::new(0.0, 0.0, -self.size.z / 2.0)
    }
}

/// An item standing at `bottom` with `yaw`, as a pose of its centre.
pub fn standing(bottom: Point, yaw: Real, size: &Vector) -> Isometry {
    Isometry::from_parts(
        (bottom.coords + Vector::z() * (size.z / 2.0)).into(),
        Rotation::from_axis_angle(&Vector::z_axis(), yaw),
    )
}

/// The whole simulated world.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// Floor extent: x in `[0, floor[0]]`, y in `[0, floor[1]]` [m].
    pub floor: [Real; 2],
    /// Fixtures.
    pub fixtures: Vec<Fixture>,
    /// Movable items.
    pub items: Vec<Item>,
}

impl World {
    /// The fixture with this id.
    pub fn fixture(&self, id: &str) -> Option<&Fixture> {
        self.fixtures.iter().find(|f| f.id == id)
    }

    /// The item with this id.
    pub fn item(&self, id: &str) -> Option<&Item> {
        self.items.iter().find(|i| i.id == id)
    }

    /// Index of the item with this id.
    pub fn item_index(&self, id: &str) -> Option<usize> {
        self.items.iter().position(|i| i.id == id)
    }

    /// The fixture whose surface item `i` rests on, if any.
    pub fn resting_on(&self, i: usize) -> Option<&Fixture> {
        let item = &self.items[i];
        let b = item.bottom();
        if !item.present {
            return None;
        }
        self.fixtures
            .iter()
            .find(|f| f.over(&b) && (b.z - f.surface().translation.z).abs() <= REST_SLACK)
    }
}
