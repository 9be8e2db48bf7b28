//! Generated bindings for the `skillhost:skill@0.1.2` WIT package, and conversions
//! between its types and the host's own. Generated types stop at this module.

wasmtime::component::bindgen!({
    path: "../../wit",
    world: "skill-plugin",
    // Every import may stop the guest: budget, cancellation and limits are checked
    // in host code too (see `budget`).
    imports: { default: trappable },
    // Traces record every value crossing the boundary (`trace`).
    additional_derives: [serde::Serialize, serde::Deserialize],
});

use skillhost::skill::types as wit;
use skillhost_robot as robot;
use skillhost_world as world;

/// The WIT package version every name below carries.
pub const PACKAGE: &str = "skillhost:skill";
/// The version of the WIT package this host implements. Components built against an
/// earlier version with the same major and minor (0.1.0) load unchanged: the linker
/// matches names by semver, and minor versions only add (docs/wit-versions.md).
pub const PACKAGE_VERSION: &str = "0.1.2";

/// Whether a component built against `version` of the WIT package can run on this
/// host: the same `0.MINOR` (or `MAJOR` from 1.0) and not newer than this host.
pub fn compatible_version(version: &str) -> bool {
    // A release only: a pre-release or build tag is no version a package is published at.
    let release = |v: &str| {
        semver::Version::parse(v)
            .ok()
            .filter(|v| v.pre.is_empty() && v.build.is_empty())
    };
    let (Some(c), Some(h)) = (release(version), release(PACKAGE_VERSION)) else {
        return false;
    };
    let same_line = if h.major == 0 {
        c.major == 0 && c.minor == h.minor
    } else {
        c.major == h.major
    };
    same_line && c <= h
}

/// Largest deviation of a quaternion's norm from 1 that the host renormalises: the
/// world model's own rule, so a pose the boundary accepts the model accepts too.
const QUAT_TOLERANCE: f64 = world::ROTATION_TOLERANCE;

/// Largest coordinate a guest pose may have [m]: the world model's bound, well outside
/// every robot cell, so a move by a pose within it keeps every carried pose finite.
const MAX_COORDINATE: f64 = world::MAX_COORDINATE;

/// Checks and converts a guest pose. Every guest-controlled number passes here before
/// a robot or the world model sees it.
impl TryFrom<&wit::Pose> for robot::Isometry {
    type Error = String;

    fn try_from(p: &wit::Pose) -> Result<robot::Isometry, String> {
        let t = robot::Vector::new(p.position.x, p.position.y, p.position.z);
        let q = &p.orientation;
        let raw = nalgebra::Quaternion::new(q.w, q.x, q.y, q.z);
        if !t.iter().all(|v| v.is_finite()) {
            return Err(format!(
                "pose position ({}, {}, {}) is not finite",
                t.x, t.y, t.z
            ));
        }
        if ![q.x, q.y, q.z, q.w].iter().all(|v| v.is_finite()) {
            return Err(format!(
                "pose orientation ({}, {}, {}, {}) is not finite",
                q.x, q.y, q.z, q.w
            ));
        }
        if t.iter().any(|v| v.abs() > MAX_COORDINATE) {
            return Err(format!(
                "pose position ({:e}, {:e}, {:e}) is farther than {MAX_COORDINATE} m from the origin along an axis",
                t.x, t.y, t.z
            ));
        }
        let norm = raw.norm();
        if (norm - 1.0).abs() > QUAT_TOLERANCE {
            return Err(format!(
                "pose orientation is not a unit quaternion (norm {norm:.6})"
            ));
        }
        Ok(robot::Isometry::from_parts(
            t.into(),
            nalgebra::UnitQuaternion::new_normalize(raw),
        ))
    }
}

impl From<&robot::Isometry> for wit::Pose {
    fn from(p: &robot::Isometry) -> wit::Pose {
        let t = p.translation.vector;
        let q = p.rotation.coords;
        wit::Pose {
            position: wit::Vec3 {
                x: t.x,
                y: t.y,
                z: t.z,
            },
            orientation: wit::Quat {
                x: q.x,
                y: q.y,
                z: q.z,
                w: q.w,
            },
        }
    }
}

/// Checks and converts a guest vector; `what` names it in the error.
pub(crate) fn vec_in(v: &wit::Vec3, what: &str) -> Result<robot::Vector, String> {
    let out = robot::Vector::new(v.x, v.y, v.z);
    if out.iter().all(|c| c.is_finite()) {
        Ok(out)
    } else {
        Err(format!("{what} ({}, {}, {}) is not finite", v.x, v.y, v.z))
    }
}

impl From<&robot::Vector> for wit::Vec3 {
    fn from(v: &robot::Vector) -> wit::Vec3 {
        wit::Vec3 {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<wit::Value> for world::Value {
    fn from(v: wit::Value) -> world::Value {
        match v {
            wit::Value::Boolean(b) => world::Value::Bool(b),
            wit::Value::Integer(i) => world::Value::Int(i),
            wit::Value::Number(n) => world::Value::Number(n),
            wit::Value::Text(t) => world::Value::Text(t),
        }
    }
}

impl From<&world::Value> for wit::Value {
    fn from(v: &world::Value) -> wit::Value {
        match v {
            world::Value::Bool(b) => wit::Value::Boolean(*b),
            world::Value::Int(i) => wit::Value::Integer(*i),
            world::Value::Number(n) => wit::Value::Number(*n),
            world::Value::Text(t) => wit::Value::Text(t.clone()),
        }
    }
}

impl From<wit::Capability> for robot::Capability {
    fn from(c: wit::Capability) -> robot::Capability {
        use robot::Capability as C;
        match c {
            wit::Capability::Arm => C::Arm,
            wit::Capability::Gripper => C::Gripper,
            wit::Capability::MobileBase => C::MobileBase,
            wit::Capability::PlannedMotion => C::PlannedMotion,
            wit::Capability::GuardedMotion => C::GuardedMotion,
            wit::Capability::HolonomicBase => C::HolonomicBase,
            wit::Capability::Rack => C::Rack,
            wit::Capability::ObjectDetection => C::ObjectDetection,
            wit::Capability::CodeDetection => C::CodeDetection,
        }
    }
}

impl From<robot::Capability> for wit::Capability {
    fn from(c: robot::Capability) -> wit::Capability {
        use robot::Capability as C;
        match c {
            C::Arm => wit::Capability::Arm,
            C::Gripper => wit::Capability::Gripper,
            C::MobileBase => wit::Capability::MobileBase,
            C::PlannedMotion => wit::Capability::PlannedMotion,
            C::GuardedMotion => wit::Capability::GuardedMotion,
            C::HolonomicBase => wit::Capability::HolonomicBase,
            C::Rack => wit::Capability::Rack,
            C::ObjectDetection => wit::Capability::ObjectDetection,
            C::CodeDetection => wit::Capability::CodeDetection,
        }
    }
}

impl From<robot::PrimitiveError> for wit::PrimitiveError {
    fn from(e: robot::PrimitiveError) -> wit::PrimitiveError {
        use robot::PrimitiveError as E;
        match e {
            E::Unsupported(m) => wit::PrimitiveError::Unsupported(m),
            E::InvalidArgument(m) => wit::PrimitiveError::InvalidArgument(m),
            E::Unreachable(m) => wit::PrimitiveError::Unreachable(m),
            E::Collision { with, at } => wit::PrimitiveError::Collision(wit::Collision {
                obstacle: with,
                at: (&at).into(),
            }),
            E::Failed(m) => wit::PrimitiveError::Failed(m),
            other => wit::PrimitiveError::Failed(other.to_string()),
        }
    }
}

/// A guest's report of why a step failed: a collision pose the guest made up that is not
/// a valid pose reads as the origin (the obstacle's name is what the monitor uses).
impl From<&wit::PrimitiveError> for robot::PrimitiveError {
    fn from(e: &wit::PrimitiveError) -> robot::PrimitiveError {
        use robot::PrimitiveError as E;
        match e {
            wit::PrimitiveError::Unsupported(m) => E::Unsupported(m.clone()),
            wit::PrimitiveError::InvalidArgument(m) => E::InvalidArgument(m.clone()),
            wit::PrimitiveError::Unreachable(m) => E::Unreachable(m.clone()),
            wit::PrimitiveError::Collision(c) => E::Collision {
                with: c.obstacle.clone(),
                at: robot::Isometry::try_from(&c.at)
                    .unwrap_or_else(|_| robot::Isometry::identity()),
            },
            wit::PrimitiveError::Failed(m) => E::Failed(m.clone()),
        }
    }
}

impl From<world::WorldError> for wit::WorldError {
    fn from(e: world::WorldError) -> wit::WorldError {
        match e {
            world::WorldError::NotFound(id) => wit::WorldError::NotFound(id),
            world::WorldError::AlreadyExists(id) => wit::WorldError::AlreadyExists(id),
            other => wit::WorldError::InvalidArgument(other.to_string()),
        }
    }
}

impl From<&world::Entity> for skillhost::skill::world_model::Entity {
    fn from(e: &world::Entity) -> skillhost::skill::world_model::Entity {
        skillhost::skill::world_model::Entity {
            id: e.id.clone(),
            kind: e.kind.clone(),
            pose: (&e.pose).into(),
            size: (&e.size).into(),
            attributes: e
                .attributes
                .iter()
                .map(|(name, v)| wit::Attribute {
                    name: name.clone(),
                    value: v.into(),
                })
                .collect(),
        }
    }
}

impl From<skillhost::skill::world_model::Relation> for world::Relation {
    fn from(r: skillhost::skill::world_model::Relation) -> world::Relation {
        world::Relation {
            name: r.name,
            subject: r.subject,
            object: r.object,
        }
    }
}

impl From<robot::GripperStatus> for skillhost::skill::gripper::GripperStatus {
    fn from(s: robot::GripperStatus) -> skillhost::skill::gripper::GripperStatus {
        use skillhost::skill::gripper::GripState as G;
        skillhost::skill::gripper::GripperStatus {
            width: s.width,
            state: match s.state {
                robot::GripState::Open => G::Open,
                robot::GripState::Holding => G::Holding,
                robot::GripState::NoPart => G::NoPart,
            },
        }
    }
}

/// Checks and converts a guest region: a finite pose and a size > 0 along every axis.
impl TryFrom<&skillhost::skill::perception::Region> for robot::Region {
    type Error = String;

    fn try_from(r: &skillhost::skill::perception::Region) -> Result<robot::Region, String> {
        let size = vec_in(&r.size, "region size")?;
        if size.iter().any(|v| *v <= 0.0) {
            return Err("region size must be > 0 along every axis".into());
        }
        Ok(robot::Region {
            center: (&r.center).try_into()?,
            size,
        })
    }
}

impl From<robot::Detection> for skillhost::skill::perception::Detection {
    fn from(d: robot::Detection) -> skillhost::skill::perception::Detection {
        skillhost::skill::perception::Detection {
            kind: d.kind,
            label: d.label,
            pose: (&d.pose).into(),
            size: (&d.size).into(),
        }
    }
}
