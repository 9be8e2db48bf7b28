//! Scenario files (TOML): a factory layout — floor, fixtures, items, where the robot
//! starts — and its conversion to the simulator's ground truth and to the robot's
//! initial world model.

use crate::error::{Error, Result};
use crate::profile::Profile;
use crate::world::{BOX_WALL, Fixture, Item, ItemShape, World, standing};
use serde::Deserialize;
use skillhost_contract as contract;
use skillhost_robot::{Isometry, Point, Real, Vector};
use skillhost_world::{Entity, Kinds, Relation, WorldModel};
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Gap between a fixture's front edge and the robot's footprint at the approach pose [m].
pub const APPROACH_GAP: Real = 0.10;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: String,
    #[serde(default)]
    description: String,
    /// Floor size [m].
    floor: [Real; 2],
    #[serde(default, rename = "fixture")]
    fixtures: Vec<FixtureSpec>,
    #[serde(default, rename = "item")]
    items: Vec<ItemSpec>,
    robot: RobotSpec,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FixtureSpec {
    id: Spanned<String>,
    kind: Spanned<String>,
    /// x, y [m] of the footprint centre, yaw [°].
    pose: [Real; 3],
    /// Width, depth, surface height [m].
    size: Spanned<[Real; 3]>,
    #[serde(default = "default_clear")]
    clear: Real,
    #[serde(default)]
    accepts: Option<Spanned<String>>,
    #[serde(default)]
    marker: Option<String>,
    /// Where along its width a robot stands to work at it, from the centre [m].
    #[serde(default)]
    approach_offset: Real,
    /// A push button on the surface.
    #[serde(default)]
    button: Option<Spanned<ButtonSpec>>,
    /// How far the fixture really stands from its surveyed `pose`: dx, dy [m] in its
    /// frame, dyaw [°]. The robot's world model has the surveyed pose; calibration finds
    /// the difference.
    #[serde(default)]
    moved: Option<Spanned<[Real; 3]>>,
    #[serde(default, rename = "part")]
    parts: Vec<PartSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ButtonSpec {
    /// x, y on the surface from its centre [m].
    at: [Real; 2],
    /// Height of the cap's top above the surface [m].
    #[serde(default = "default_button_height")]
    height: Real,
}

fn default_button_height() -> Real {
    0.04
}

/// Cap radius of a machine push button [m]. G: a 40 mm mushroom head.
pub const BUTTON_RADIUS: Real = 0.02;
/// Cap travel [m]. G: industrial push buttons travel 4–10 mm.
pub const BUTTON_TRAVEL: Real = 0.008;
/// Depth at which a button switches [m]. G.
pub const BUTTON_ACTUATION: Real = 0.005;
/// Spring force at the switching depth [N]. G: 5–10 N is usual.
pub const BUTTON_FORCE: Real = 6.0;

fn default_clear() -> Real {
    0.4
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PartSpec {
    /// Centre in the fixture frame [m].
    center: [Real; 3],
    /// Full extents [m].
    size: [Real; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ItemSpec {
    id: Spanned<String>,
    #[serde(default = "default_item_kind")]
    kind: String,
    /// An object-database model: `KLT3147`, `KLT4147`, `cylinder`, ... (gives the size).
    model: Spanned<String>,
    /// Overrides the model's size [m].
    #[serde(default)]
    size: Option<[Real; 3]>,
    /// Fixture whose surface it stands on.
    on: Spanned<String>,
    /// Position on the surface relative to its centre [m].
    #[serde(default)]
    at: [Real; 2],
    #[serde(default)]
    yaw_deg: Real,
    #[serde(default)]
    full: bool,
    /// Overrides the model's mass (with contents, if full) [kg].
    #[serde(default)]
    mass: Option<Real>,
    /// QR payload; defaults to the id for boxes.
    #[serde(default)]
    code: Option<String>,
    /// Whether the robot's initial world model knows it (false: only perception can
    /// find it).
    #[serde(default = "yes")]
    modelled: bool,
}

fn yes() -> bool {
    true
}

fn default_item_kind() -> String {
    "box".into()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotSpec {
    /// Fixture whose approach pose the robot starts at.
    start_at: Spanned<String>,
}

/// Empty mass of each model [kg]: VDA KLT small load carriers (G, after manufacturers'
/// data sheets: 0.4 / 0.7 / 1.4 kg), household objects (G).
fn tare(model: &str) -> Real {
    match model {
        "KLT4147" => 0.7,
        "KLT6147" => 1.4,
        "cylinder" => 0.25,
        "block" => 0.1,
        _ => 0.4,
    }
}

/// Mass of a full box's contents per square metre of its footprint [kg/m²]. G: about
/// 1.2 kg of small parts in a KLT 3147 (0.297 × 0.198 m).
const CONTENTS_PER_AREA: Real = 20.0;

/// The default mass of an item of `model` and `size` [kg].
pub fn default_mass(model: &str, size: &Vector, full: bool) -> Real {
    let contents = if full {
        CONTENTS_PER_AREA * size.x * size.y
    } else {
        0.0
    };
    tare(model) + contents
}

/// The models the object database knows: shape and size (VDA KLT sizes, S).
fn model(name: &str) -> Option<(ItemShape, Vector)> {
    Some(match name {
        "KLT3147" => (ItemShape::Box, Vector::new(0.297, 0.198, 0.147)),
        "KLT4147" => (ItemShape::Box, Vector::new(0.396, 0.297, 0.147)),
        "KLT6147" => (ItemShape::Box, Vector::new(0.594, 0.396, 0.147)),
        "rotor-cap-box" => (ItemShape::Box, Vector::new(0.297, 0.198, 0.147)),
        "cylinder" => (ItemShape::Cylinder, Vector::new(0.07, 0.07, 0.12)),
        "block" => (ItemShape::Block, Vector::new(0.05, 0.05, 0.05)),
        _ => return None,
    })
}

/// A loaded, checked scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// What it is for.
    pub description: String,
    /// The ground truth at the start.
    pub world: World,
    /// Fixture the robot starts in front of.
    pub start_at: String,
    /// Items that are there but not in the robot's initial world model.
    pub unmodelled: Vec<String>,
    /// Fixtures that stand elsewhere than surveyed: id and the surveyed pose, which is
    /// what the robot's world model holds.
    pub surveyed: Vec<(String, Isometry)>,
    /// Where the file came from.
    pub path: PathBuf,
}

/// Directory of the shipped scenarios.
pub fn shipped_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    (
        before.matches('\n').count() + 1,
        before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1,
    )
}

impl Scenario {
    /// Loads and checks a scenario file.
    pub fn load(path: &Path) -> Result<Scenario> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Scenario::parse(&text, path)
    }

    /// Parses scenario text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Scenario> {
        let file: File = toml::from_str(text).map_err(|e| Error::toml(path, e))?;
        let invalid = |field: String, span: Option<std::ops::Range<usize>>, message: String| {
            let field = match span {
                Some(s) => {
                    let (l, c) = line_col(text, s.start);
                    format!("{field} (line {l}, column {c})")
                }
                None => field,
            };
            Error::Invalid {
                path: path.to_path_buf(),
                field,
                message,
            }
        };
        let kinds = Kinds::default();
        if !file.floor.iter().all(|v| v.is_finite() && *v > 0.0) {
            return Err(invalid(
                "floor".into(),
                None,
                "both sides must be finite and > 0".into(),
            ));
        }
        let mut fixtures: Vec<Fixture> = Vec::new();
        let mut surveyed_poses: Vec<(String, Isometry)> = Vec::new();
        for (i, f) in file.fixtures.iter().enumerate() {
            let field = |name: &str| format!("fixture[{i}].{name}");
            skillhost_world::validate_id(f.id.get_ref())
                .map_err(|e| invalid(field("id"), Some(f.id.span()), e.to_string()))?;
            if fixtures.iter().any(|g| g.id == *f.id.get_ref()) {
                return Err(invalid(
                    field("id"),
                    Some(f.id.span()),
                    format!("`{}` is defined twice", f.id.get_ref()),
                ));
            }
            if !kinds.is_a(f.kind.get_ref(), "location") && !kinds.is_a(f.kind.get_ref(), "machine")
            {
                return Err(invalid(
                    field("kind"),
                    Some(f.kind.span()),
                    format!("`{}` is not a location or machine kind", f.kind.get_ref()),
                ));
            }
            let s = f.size.get_ref();
            // The world model's bounds: a scenario the model would refuse is refused here,
            // with the field, rather than later.
            let finite = s
                .iter()
                .all(|v| v.is_finite() && *v > 0.0 && *v <= skillhost_world::MAX_EXTENT)
                && f.pose.iter().all(|v| v.is_finite())
                && f.pose[..2]
                    .iter()
                    .all(|v| v.abs() <= skillhost_world::MAX_COORDINATE)
                && f.clear.is_finite()
                && f.clear >= 0.0;
            if !finite {
                return Err(invalid(
                    field("size"),
                    Some(f.size.span()),
                    format!(
                        "pose, size and clear must be finite, sizes in (0, {}] m, positions \
                         within {} m of the origin",
                        skillhost_world::MAX_EXTENT,
                        skillhost_world::MAX_COORDINATE
                    ),
                ));
            }
            if !(f.approach_offset.is_finite() && f.approach_offset.abs() <= s[0] / 2.0) {
                return Err(invalid(
                    field("approach_offset"),
                    Some(f.id.span()),
                    format!(
                        "{} is not within the fixture's half width {}",
                        f.approach_offset,
                        s[0] / 2.0
                    ),
                ));
            }
            if let Some(a) = &f.accepts
                && !matches!(
                    a.get_ref().as_str(),
                    contract::ACCEPTS_FULL | contract::ACCEPTS_EMPTY
                )
            {
                return Err(invalid(
                    field(contract::ACCEPTS),
                    Some(a.span()),
                    format!("`{}`: expected \"full\" or \"empty\"", a.get_ref()),
                ));
            }
            let button = match &f.button {
                None => None,
                Some(b) => {
                    let spec = b.get_ref();
                    let inside = spec.at[0].abs() + BUTTON_RADIUS <= s[0] / 2.0
                        && spec.at[1].abs() + BUTTON_RADIUS <= s[1] / 2.0;
                    if !(spec.height.is_finite() && spec.height > BUTTON_TRAVEL + 0.005 && inside) {
                        return Err(invalid(
                            field("button"),
                            Some(b.span()),
                            format!(
                                "the button must stand on the surface and be more than {} m high",
                                BUTTON_TRAVEL + 0.005
                            ),
                        ));
                    }
                    Some(crate::world::Button {
                        top: Point::new(spec.at[0], spec.at[1], s[2] + spec.height),
                        radius: BUTTON_RADIUS,
                        travel: BUTTON_TRAVEL,
                        actuation: BUTTON_ACTUATION,
                        force: BUTTON_FORCE,
                    })
                }
            };
            let surveyed =
                skillhost_robot::math::planar(f.pose[0], f.pose[1], f.pose[2].to_radians());
            let pose = match &f.moved {
                None => surveyed,
                Some(m) => {
                    let d = m.get_ref();
                    if !d.iter().all(|v| v.is_finite() && v.abs() <= 1.0e3) {
                        return Err(invalid(
                            field("moved"),
                            Some(m.span()),
                            "dx, dy and dyaw must be finite and within 1000 (m, degrees)".into(),
                        ));
                    }
                    surveyed_poses.push((f.id.get_ref().clone(), surveyed));
                    surveyed * skillhost_robot::math::planar(d[0], d[1], d[2].to_radians())
                }
            };
            fixtures.push(Fixture {
                id: f.id.get_ref().clone(),
                kind: f.kind.get_ref().clone(),
                pose,
                size: Vector::new(s[0], s[1], s[2]),
                clear: f.clear,
                parts: f
                    .parts
                    .iter()
                    .map(|p| {
                        (
                            Isometry::translation(p.center[0], p.center[1], p.center[2]),
                            Vector::from(p.size),
                        )
                    })
                    .collect(),
                accepts: f.accepts.as_ref().map(|a| a.get_ref().clone()),
                marker: f.marker.clone(),
                approach_offset: f.approach_offset,
                full: false,
                button,
                activated: false,
            });
        }
        let mut items: Vec<Item> = Vec::new();
        for (i, it) in file.items.iter().enumerate() {
            let field = |name: &str| format!("item[{i}].{name}");
            let id = it.id.get_ref();
            skillhost_world::validate_id(id)
                .map_err(|e| invalid(field("id"), Some(it.id.span()), e.to_string()))?;
            if items.iter().any(|j| j.id == *id) || fixtures.iter().any(|f| f.id == *id) {
                return Err(invalid(
                    field("id"),
                    Some(it.id.span()),
                    format!("`{id}` is defined twice"),
                ));
            }
            if !kinds.is_a(&it.kind, "item") {
                return Err(invalid(
                    field("kind"),
                    None,
                    format!("`{}` is not an item kind", it.kind),
                ));
            }
            let (shape, mut size) = model(it.model.get_ref()).ok_or_else(|| {
                invalid(field(contract::MODEL), Some(it.model.span()), format!("unknown model `{}` (known: KLT3147, KLT4147, KLT6147, rotor-cap-box, cylinder, block)", it.model.get_ref()))
            })?;
            if let Some(s) = it.size {
                if !s.iter().all(|v| v.is_finite() && *v > 2.0 * BOX_WALL) {
                    return Err(invalid(
                        field("size"),
                        None,
                        "sizes must be finite and thicker than the walls".into(),
                    ));
                }
                size = Vector::from(s);
            }
            let on = fixtures
                .iter()
                .find(|f| f.id == *it.on.get_ref())
                .ok_or_else(|| {
                    invalid(
                        field("on"),
                        Some(it.on.span()),
                        format!("no fixture `{}`", it.on.get_ref()),
                    )
                })?;
            let surface = on.surface();
            let bottom = surface * Point::new(it.at[0], it.at[1], 0.0);
            if !on.over(&bottom) {
                return Err(invalid(
                    field("at"),
                    Some(it.on.span()),
                    format!(
                        "({}, {}) is off the surface of `{}`",
                        it.at[0], it.at[1], on.id
                    ),
                ));
            }
            let mass = match it.mass {
                Some(m) if m.is_finite() && m > 0.0 && m <= 1.0e3 => m,
                Some(m) => {
                    return Err(invalid(
                        field("mass"),
                        None,
                        format!("{m} kg: must be finite and in (0, 1000]"),
                    ));
                }
                None => default_mass(it.model.get_ref(), &size, it.full),
            };
            let pose = standing(
                bottom,
                skillhost_robot::math::yaw(&on.pose) + it.yaw_deg.to_radians(),
                &size,
            );
            items.push(Item {
                id: id.clone(),
                kind: it.kind.clone(),
                model: it.model.get_ref().clone(),
                shape,
                size,
                pose,
                full: it.full,
                mass,
                code: it
                    .code
                    .clone()
                    .or_else(|| (shape == ItemShape::Box).then(|| id.clone())),
                present: true,
            });
        }
        if !fixtures
            .iter()
            .any(|f| f.id == *file.robot.start_at.get_ref())
        {
            return Err(invalid(
                "robot.start_at".into(),
                Some(file.robot.start_at.span()),
                format!("no fixture `{}`", file.robot.start_at.get_ref()),
            ));
        }
        Ok(Scenario {
            name: file.name,
            description: file.description,
            world: World {
                floor: file.floor,
                fixtures,
                items,
            },
            start_at: file.robot.start_at.into_inner(),
            surveyed: surveyed_poses,
            unmodelled: file
                .items
                .iter()
                .filter(|i| !i.modelled)
                .map(|i| i.id.get_ref().clone())
                .collect(),
            path: path.to_path_buf(),
        })
    }

    /// A shipped scenario by name (`logistics`, `rotor-caps`).
    /// A scenario file (a name with an extension, or an existing path), else a shipped
    /// scenario by name.
    pub fn named(name: &str) -> Result<Scenario> {
        let path = Path::new(name);
        if path.extension().is_some() || path.exists() {
            Scenario::load(path)
        } else {
            Scenario::shipped(name)
        }
    }

    /// A shipped scenario by name.
    pub fn shipped(name: &str) -> Result<Scenario> {
        Scenario::load(&shipped_dir().join(format!("{name}.toml")))
    }

    /// Where the robot with `profile` starts.
    pub fn start_pose(&self, profile: &Profile) -> Isometry {
        let f = self.world.fixture(&self.start_at).expect("checked at load");
        f.approach(profile.base.footprint[0], APPROACH_GAP)
    }

    /// The robot's initial world model: what it knows at the start — the truth, except
    /// that a moved fixture is where it was surveyed (with what stands on it) and items
    /// marked `modelled = false` are left out (disturbances and noise make model and
    /// truth drift apart later). Locations carry their approach pose for this profile as
    /// `approach-x`, `approach-y`, `approach-yaw`; the rack is a location attached to the
    /// robot.
    pub fn world_model(&self, profile: &Profile) -> WorldModel {
        let mut wm = WorldModel::new();
        let robot_pose = self.start_pose(profile);
        let insert = |wm: &mut WorldModel, e: Entity| {
            wm.insert(e).expect("scenario entities are checked at load")
        };
        for f in &self.world.fixtures {
            // A moved fixture is where it was surveyed, as far as the robot knows.
            let surveyed = self.surveyed.iter().find(|(id, _)| id == &f.id);
            let f = &match surveyed {
                Some((_, pose)) => Fixture {
                    pose: *pose,
                    ..f.clone()
                },
                None => f.clone(),
            };
            let a = f.approach(profile.base.footprint[0], APPROACH_GAP);
            let mut e = Entity::new(&f.id, &f.kind)
                .at(f.surface())
                .sized(f.size.x, f.size.y, f.clear)
                .with(contract::APPROACH_X, a.translation.x)
                .with(contract::APPROACH_Y, a.translation.y)
                .with(contract::APPROACH_YAW, skillhost_robot::math::yaw(&a));
            if let Some(acc) = &f.accepts {
                e = e.with(contract::ACCEPTS, acc.as_str());
            }
            if let Some(m) = &f.marker {
                // The marker sits at the middle of the surface's front edge.
                e = e
                    .with(contract::CODE, m.as_str())
                    .with(contract::MARKER_X, 0.0)
                    .with(contract::MARKER_Y, -f.size.y / 2.0)
                    .with(contract::MARKER_Z, 0.0);
            }
            if let Some(b) = &f.button {
                e = e
                    .with(contract::BUTTON_X, b.top.x)
                    .with(contract::BUTTON_Y, b.top.y)
                    .with(contract::BUTTON_Z, b.top.z - f.size.z)
                    .with(contract::LAMP_X, b.top.x)
                    .with(contract::LAMP_Y, b.top.y)
                    .with(
                        contract::LAMP_Z,
                        b.top.z - f.size.z + crate::robot::LAMP_HEIGHT,
                    )
                    .with(contract::ACTIVATED, f.activated);
            }
            if f.kind == "feeder" {
                // A feeder takes a box's contents, not boxes.
                e = e
                    .with(contract::FULL, f.full)
                    .with(contract::CAPACITY, 0_i64);
            }
            insert(&mut wm, e);
        }
        for (i, it) in self.world.items.iter().enumerate() {
            if self.unmodelled.contains(&it.id) {
                continue;
            }
            // On a moved fixture: where it stood when the fixture was surveyed.
            let pose = match self.world.resting_on(i).and_then(|f| {
                let (_, surveyed) = self.surveyed.iter().find(|(id, _)| id == &f.id)?;
                Some(surveyed * f.pose.inverse())
            }) {
                Some(shift) => shift * it.pose,
                None => it.pose,
            };
            let mut e = Entity::new(&it.id, &it.kind)
                .at(pose)
                .sized(it.size.x, it.size.y, it.size.z)
                .with(contract::FULL, it.full)
                .with(contract::MODEL, it.model.as_str());
            if let Some(c) = &it.code {
                e = e.with(contract::CODE, c.as_str());
            }
            if it.shape == ItemShape::Box {
                e = e.with("wall", BOX_WALL);
            }
            insert(&mut wm, e);
        }
        insert(
            &mut wm,
            Entity::new("robot", "robot").at(robot_pose).sized(
                profile.base.footprint[0],
                profile.base.footprint[1],
                1.0,
            ),
        );
        if let Some(rack) = &profile.rack {
            let pose = robot_pose * Isometry::translation(rack.pose[0], rack.pose[1], rack.pose[2]);
            insert(
                &mut wm,
                Entity::new("RACK", "rack")
                    .at(pose)
                    .sized(rack.size[0], rack.size[1], rack.size[2])
                    .with(contract::CAPACITY, rack.slots as i64),
            );
            wm.relate(Relation::new(contract::ATTACHED, "RACK", "robot"))
                .expect("both exist");
        }
        wm
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use skillhost_world::{Query, View};

    fn parse(text: &str) -> Result<Scenario> {
        Scenario::parse(text, Path::new("test.toml"))
    }

    const MINIMAL: &str = r#"
name = "t"
floor = [4.0, 4.0]
[robot]
start_at = "T"
[[fixture]]
id = "T"
kind = "table"
pose = [2.0, 2.0, 0.0]
size = [0.6, 0.6, 0.8]
[[item]]
id = "B"
model = "KLT3147"
on = "T"
"#;

    #[test]
    fn shipped_scenarios_load_and_match_the_reference_state() {
        let s = Scenario::shipped("logistics").unwrap();
        let lh = Profile::shipped("little-helper").unwrap();
        let wm = s.world_model(&lh);
        let at = |loc: &str| -> Vec<String> {
            wm.find(&Query::kind("box").at(loc))
                .unwrap()
                .into_iter()
                .map(|e| e.id.clone())
                .collect()
        };
        assert_eq!(at("SHELF-2"), ["BOX-1"]);
        assert_eq!(at("WORKSTATION"), ["BOX-2", "BOX-3"]);
        assert_eq!(at("SHELF-1"), ["BOX-4"]);
        assert_eq!(at("RACK"), Vec::<String>::new());
        assert_eq!(
            wm.get("BOX-1").unwrap().attribute("full"),
            Some(&false.into())
        );
        assert_eq!(
            wm.get("FEEDER").unwrap().attribute("full"),
            Some(&false.into())
        );
        assert_eq!(
            wm.get("SHELF-1").unwrap().attribute("accepts"),
            Some(&"empty".into())
        );
        // The PR2-like profile has no rack.
        let pr2 = Profile::shipped("pr2").unwrap();
        assert!(s.world_model(&pr2).get("RACK").is_none());
        assert!(Scenario::shipped("rotor-caps").is_ok());
    }

    #[test]
    fn items_rest_on_their_fixture() {
        let s = parse(MINIMAL).unwrap();
        let on = s.world.resting_on(0).map(|f| f.id.as_str());
        assert_eq!(on, Some("T"));
        assert!((s.world.items[0].pose.translation.z - (0.8 + 0.147 / 2.0)).abs() < 1e-12);
    }

    #[test]
    fn malformed_scenarios_name_the_file_the_field_and_the_line() {
        let err = |text: &str| parse(text).unwrap_err().to_string();
        let e = err(&MINIMAL.replace("on = \"T\"", "on = \"NOPE\""));
        assert!(
            e.starts_with("test.toml: item[0].on (line 14, column 6): no fixture `NOPE`"),
            "{e}"
        );
        let e = err(&MINIMAL.replace("model = \"KLT3147\"", "model = \"KLT9999\""));
        assert!(
            e.contains("item[0].model") && e.contains("unknown model `KLT9999`"),
            "{e}"
        );
        let e = err(&MINIMAL.replace("kind = \"table\"", "kind = \"box\""));
        assert!(
            e.contains("fixture[0].kind") && e.contains("not a location"),
            "{e}"
        );
        let e = err(&MINIMAL.replace("size = [0.6, 0.6, 0.8]", "size = [0.6, 0.6]"));
        assert!(e.contains("test.toml") && e.contains("line 10"), "{e}");
        let e = err(&MINIMAL.replace("floor = [4.0, 4.0]", "floor = [4.0, 4.0]\ncolour = \"red\""));
        assert!(
            e.contains("unknown field `colour`") && e.contains("line 4"),
            "{e}"
        );
        let e = err(&MINIMAL.replace("start_at = \"T\"", "start_at = \"X\""));
        assert!(
            e.contains("robot.start_at") && e.contains("no fixture `X`"),
            "{e}"
        );
        // Beyond the world model's bounds: refused at load, not a panic later.
        let e = err(&MINIMAL.replace("pose = [2.0, 2.0, 0.0]", "pose = [1.0e5, 2.0, 0.0]"));
        assert!(
            e.contains("fixture[0].size") && e.contains("within 10000 m of the origin"),
            "{e}"
        );
        let e = err(&MINIMAL.replace("size = [0.6, 0.6, 0.8]", "size = [0.6, 1.0e300, 0.8]"));
        assert!(e.contains("sizes in (0, 20000] m"), "{e}");
        let e = err(&(MINIMAL.to_string() + "at = [5.0, 0.0]\n"));
        assert!(e.contains("off the surface of `T`"), "{e}");
        let e = err(&format!(
            "{MINIMAL}[[item]]\nid = \"B\"\nmodel = \"block\"\non = \"T\"\n"
        ));
        assert!(
            e.contains("item[1].id") && e.contains("defined twice"),
            "{e}"
        );
    }

    /// The toml crate's parser stops at 80 levels of arrays, inline tables and dotted
    /// keys: 10^5 levels anywhere in a scenario are an error naming the file.
    #[test]
    fn deeply_nested_scenarios_are_errors_not_crashes() {
        const DEEP: usize = 100_000;
        let arrays = "[".repeat(DEEP) + &"]".repeat(DEEP);
        let tables = "{a = ".repeat(DEEP) + "1" + &"}".repeat(DEEP);
        let dotted = vec!["a"; DEEP].join(".");
        for text in [
            MINIMAL.replace("pose = [2.0, 2.0, 0.0]", &format!("pose = {arrays}")),
            MINIMAL.replace("pose = [2.0, 2.0, 0.0]", &format!("pose = {tables}")),
            format!("{MINIMAL}\n{dotted} = 1\n"),
            format!("[{dotted}]\n{MINIMAL}"),
        ] {
            let e = parse(&text).unwrap_err().to_string();
            assert!(
                e.contains("test.toml"),
                "{}",
                e.chars().take(200).collect::<String>()
            );
        }
    }
}
