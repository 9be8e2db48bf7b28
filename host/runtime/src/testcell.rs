//! The built-in test cell: a table in front of the in-memory test robot with one box on
//! it, both as the world model believes it and as the robot's ground truth. Used by the
//! host tests and by `skillhost exec` until a simulated scenario is given.

use skillhost_contract as contract;
use skillhost_robot::testbot::{Body, TestBot};
use skillhost_robot::{Point, Vector};
use skillhost_world::{Entity, WorldModel, math::Isometry};

/// Height of the table top [m].
pub const TABLE_TOP: f64 = 0.8;

/// The cell's world model and the robot's ground truth: `TABLE` (0.6 × 0.8 m, top at
/// 0.8 m) 0.6 m in front of the robot, with its approach pose where the robot stands
/// (the origin, facing it), and `BOX-1` (0.3 × 0.2 × 0.15 m, full) on it.
pub fn test_cell() -> (WorldModel, TestBot) {
    let mut world = WorldModel::new();
    let entities = [
        Entity::new("TABLE", "table")
            .at(Isometry::translation(0.6, 0.0, TABLE_TOP))
            .sized(0.6, 0.8, 0.5)
            .with(contract::APPROACH_X, 0.0)
            .with(contract::APPROACH_Y, 0.0)
            .with(contract::APPROACH_YAW, 0.0),
        Entity::new("BOX-1", "box")
            .at(Isometry::translation(0.6, 0.0, TABLE_TOP + 0.075))
            .sized(0.3, 0.2, 0.15)
            .with(contract::FULL, true),
        Entity::new("robot", "robot"),
    ];
    for e in entities {
        world.insert(e).expect("the test cell is well-formed");
    }
    let bot = TestBot::new()
        .with_body(Body::table(
            "TABLE",
            Point::new(0.6, 0.0, TABLE_TOP),
            Vector::new(0.6, 0.8, 0.8),
        ))
        .with_body(Body::item(
            "BOX-1",
            "box",
            Point::new(0.6, 0.0, TABLE_TOP),
            Vector::new(0.3, 0.2, 0.15),
        ));
    (world, bot)
}
