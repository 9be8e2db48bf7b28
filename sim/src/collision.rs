//! Collision geometry of the arm, the gripper and what it holds, checked against the
//! world with parry3d.

use crate::profile::Profile;
use crate::world::World;
use parry3d_f64::query::{self, ShapeCastOptions};
use parry3d_f64::shape::SharedShape;
use skillhost_robot::{Isometry, Point, Real, Vector};

/// Half thickness of a finger pad across the closing direction [m].
pub const PAD_HALF: Real = 0.005;
/// Half height of a finger pad [m].
pub const PAD_HALF_HEIGHT: Real = 0.012;

/// Which moving part a shape belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// An arm link capsule.
    Link,
    /// The gripper palm.
    Palm,
    /// A finger pad.
    Pad,
    /// The held item.
    Held,
}

/// A shape of the robot in world coordinates.
#[derive(Clone)]
pub struct Moving {
    /// What it is.
    pub part: Part,
    /// World pose.
    pub pose: Isometry,
    /// Shape.
    pub shape: SharedShape,
}

/// The robot's moving shapes for joint values `q`, the base at `base`, fingers `width`
/// apart, holding item `held` (index and tool-to-item transform).
pub fn robot_shapes(
    profile: &Profile,
    world: &World,
    base: &Isometry,
    q: &[Real],
    width: Real,
    held: Option<(usize, Isometry)>,
) -> Vec<Moving> {
    let frames = profile.chain.frames(q);
    let mut out = Vec::with_capacity(12);
    for (i, r) in profile.arm.link_radius.iter().enumerate() {
        let a: Point = (base * frames[i]).translation.vector.into();
        let b: Point = (base * frames[i + 1]).translation.vector.into();
        if *r > 0.0 && (b - a).norm() > 1e-6 {
            out.push(Moving {
                part: Part::Link,
                pose: Isometry::identity(),
                shape: SharedShape::capsule(a, b, *r),
            });
        }
    }
    let tool = base * frames[frames.len() - 1];
    let g = &profile.gripper;
    out.push(Moving {
        part: Part::Palm,
        pose: tool * Isometry::translation(-(g.finger_length + g.palm[0] / 2.0), 0.0, 0.0),
        shape: SharedShape::cuboid(g.palm[0] / 2.0, g.palm[1] / 2.0, g.palm[2] / 2.0),
    });
    for side in [-1.0, 1.0] {
        out.push(Moving {
            part: Part::Pad,
            pose: tool
                * Isometry::translation(
                    -g.finger_length / 2.0,
                    side * (width / 2.0 + PAD_HALF),
                    0.0,
                ),
            shape: SharedShape::cuboid(g.finger_length / 2.0, PAD_HALF, PAD_HALF_HEIGHT),
        });
    }
    if let Some((i, offset)) = held {
        out.push(Moving {
            part: Part::Held,
            pose: tool * offset,
            shape: world.items[i].shape(),
        });
    }
    out
}

/// A fixed obstacle: a fixture or an item not being held.
#[derive(Clone)]
pub struct Obstacle {
    /// Entity id.
    pub id: String,
    /// Whether it is an item (the grasp target may be touched by the fingers).
    pub item: bool,
    /// World pose.
    pub pose: Isometry,
    /// Shape.
    pub shape: SharedShape,
}

/// Every obstacle in the world except the held item.
pub fn obstacles(world: &World, held: Option<usize>) -> Vec<Obstacle> {
    let mut out: Vec<Obstacle> = world
        .fixtures
        .iter()
        .map(|f| Obstacle {
            id: f.id.clone(),
            item: false,
            pose: f.pose,
            shape: f.shape(),
        })
        .collect();
    for (i, it) in world.items.iter().enumerate() {
        if Some(i) != held && it.present {
            out.push(Obstacle {
                id: it.id.clone(),
                item: true,
                pose: it.pose,
                shape: it.shape(),
            });
        }
    }
    out
}

/// Whether a moving part and an obstacle are checked against each other: fingers may
/// touch items (that is how they grasp), everything else must stay clear.
fn checked(m: &Moving, o: &Obstacle) -> bool {
    !(o.item && m.part == Part::Pad)
}

/// The first obstacle any moving shape intersects.
pub fn first_collision<'o>(moving: &[Moving], obstacles: &'o [Obstacle]) -> Option<&'o Obstacle> {
    obstacles.iter().find(|o| {
        moving.iter().any(|m| {
            checked(m, o)
                && query::intersection_test(&m.pose, m.shape.as_ref(), &o.pose, o.shape.as_ref())
                    .unwrap_or(false)
        })
    })
}

/// How far the gripper (pads, palm) and the held item can travel along the unit
/// `direction` before touching an obstacle, and which one; `None` if nothing is hit
/// within `max`.
pub fn contact_distance(
    moving: &[Moving],
    obstacles: &[Obstacle],
    direction: &Vector,
    max: Real,
) -> Option<(Real, String)> {
    let mut best: Option<(Real, String)> = None;
    for m in moving.iter().filter(|m| m.part != Part::Link) {
        for o in obstacles {
            let opts = ShapeCastOptions {
                max_time_of_impact: max,
                ..ShapeCastOptions::default()
            };
            if let Ok(Some(hit)) = query::cast_shapes(
                &m.pose,
                direction,
                m.shape.as_ref(),
                &o.pose,
                &Vector::zeros(),
                o.shape.as_ref(),
                opts,
            ) && best.as_ref().is_none_or(|(d, _)| hit.time_of_impact < *d)
            {
                best = Some((hit.time_of_impact, o.id.clone()));
            }
        }
    }
    best
}
