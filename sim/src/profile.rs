//! Robot profiles as data: a URDF for the arm's kinematic chain plus a TOML file for
//! everything URDF does not say (base, gripper, sensor, rack, capabilities).

use crate::error::{Error, Result};
use crate::kinematics::Chain;
use serde::Deserialize;
use skillhost_robot::Capability;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// How the arm's controller moves to a pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MotionKind {
    /// Collision-free planning around fixtures (PR2).
    Planned,
    /// IK + joint interpolation with no collision checks (KUKA KRC).
    Blind,
}

/// Base kinematics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BaseKind {
    /// Moves in any direction while turning.
    Holonomic,
    /// Turns on the spot, then drives forward.
    Differential,
}

/// Which detector the robot carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SensorKind {
    /// Objects on a surface, recognised from an object database, RGB-D depth noise.
    Tabletop,
    /// QR codes on items and stations, pose error of a few mm.
    Qr,
}

/// `[arm]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// Controller behaviour.
    pub motion: MotionKind,
    /// Fraction of the joint velocity limits used.
    pub velocity_scale: f64,
    /// Speed of guarded straight-line motion [m/s], if the arm has it.
    #[serde(default)]
    pub guarded_speed: Option<f64>,
    /// Capsule radius of each link (joint i to joint i+1, the last to the tool) [m].
    pub link_radius: Vec<f64>,
    /// Joint values at start-up [rad].
    pub home: Vec<f64>,
}

/// `[gripper]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GripperSpec {
    /// Widest opening [m].
    pub max_width: f64,
    /// Finger speed [m/s].
    pub speed: f64,
    /// Force range [N].
    pub min_force: f64,
    /// Force range [N].
    pub max_force: f64,
    /// Finger length along the tool x axis [m].
    pub finger_length: f64,
    /// Palm box extents (along tool x, y, z) [m].
    pub palm: [f64; 3],
}

/// `[base]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseSpec {
    /// Kinematics.
    pub kind: BaseKind,
    /// Footprint length (x) and width (y) [m].
    pub footprint: [f64; 2],
    /// Forward speed [m/s].
    pub max_lin_vel: f64,
    /// Sideways speed [m/s] (0 for differential drive).
    pub max_lat_vel: f64,
    /// Turn rate [rad/s].
    pub max_ang_vel: f64,
    /// Linear acceleration [m/s²].
    pub max_lin_acc: f64,
    /// Angular acceleration [rad/s²].
    pub max_ang_acc: f64,
    /// Position tolerance at the goal [m].
    pub goal_tol_xy: f64,
    /// Heading tolerance at the goal [rad].
    pub goal_tol_yaw: f64,
    /// Localisation noise σ [m].
    pub pose_noise_xy_sigma: f64,
    /// Localisation noise σ [rad].
    pub pose_noise_yaw_sigma: f64,
}

/// `[sensor]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Detector.
    pub kind: SensorKind,
    /// Camera position in the base frame [m]; it pans and tilts towards the region.
    pub mount: [f64; 3],
    /// Horizontal field of view [°].
    pub hfov_deg: f64,
    /// Vertical field of view [°].
    pub vfov_deg: f64,
    /// Nearest range [m].
    pub min_range: f64,
    /// Farthest range [m].
    pub max_range: f64,
    /// Depth noise σ = k z² [m] (tabletop).
    #[serde(default)]
    pub depth_sigma_k: f64,
    /// Lateral noise σ [m] (tabletop).
    #[serde(default)]
    pub lateral_sigma: f64,
    /// Position noise σ at 1 m, scaled with distance² [m] (QR).
    #[serde(default)]
    pub qr_sigma: f64,
    /// Time per detection [s].
    pub duration: f64,
}

/// `[rack]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RackSpec {
    /// Number of box slots.
    pub slots: u32,
    /// Centre of the rack floor in the base frame [m].
    pub pose: [f64; 3],
    /// Width (x), depth (y), clear height [m].
    pub size: [f64; 3],
}

/// The profile file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProfileFile {
    name: String,
    model_of: String,
    urdf: PathBuf,
    base_link: String,
    tool_link: String,
    capabilities: Vec<Capability>,
    #[serde(default)]
    fixed_joints: BTreeMap<String, f64>,
    arm: ArmSpec,
    gripper: GripperSpec,
    base: BaseSpec,
    sensor: SensorSpec,
    #[serde(default)]
    rack: Option<RackSpec>,
    /// The ROS 2 interfaces, read by the ROS 2 backend (skillhost-ros2), not by the
    /// simulator.
    #[serde(default)]
    ros2: Option<toml::Table>,
}

/// A loaded robot profile.
#[derive(Debug, Clone)]
pub struct Profile {
    /// Profile name, e.g. `pr2`.
    pub name: String,
    /// What it models.
    pub model_of: String,
    /// Capabilities.
    pub capabilities: Vec<Capability>,
    /// The arm's kinematic chain, base frame to tool frame.
    pub chain: Chain,
    /// Arm controller.
    pub arm: ArmSpec,
    /// Gripper.
    pub gripper: GripperSpec,
    /// Base.
    pub base: BaseSpec,
    /// Sensor.
    pub sensor: SensorSpec,
    /// Rack, if any.
    pub rack: Option<RackSpec>,
    /// Where the arm reaches, seen from above ([`arm_reach`]), computed at load.
    pub reach: skillhost_robot::ArmReach,
    /// The robot's URDF as its file has it (what a ROS 2 robot publishes on
    /// `/robot_description`).
    pub urdf_text: String,
}

/// Directory of the profiles shipped with the simulator.
pub fn shipped_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles")
}

impl ProfileFile {
    /// The first number that is not finite or outside the range its field allows.
    fn out_of_range(&self) -> Option<(&'static str, &'static str)> {
        const POSITIVE: &str = "must be finite and > 0";
        const NON_NEGATIVE: &str = "must be finite and >= 0";
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let non_negative = |v: f64| v.is_finite() && v >= 0.0;
        let (a, g, b, s) = (&self.arm, &self.gripper, &self.base, &self.sensor);
        let checks: [(&'static str, bool, &'static str); 23] = [
            (
                "arm.guarded_speed",
                a.guarded_speed.is_none_or(positive),
                POSITIVE,
            ),
            (
                "arm.link_radius",
                a.link_radius.iter().all(|r| non_negative(*r)),
                NON_NEGATIVE,
            ),
            ("gripper.max_width", positive(g.max_width), POSITIVE),
            ("gripper.speed", positive(g.speed), POSITIVE),
            ("gripper.min_force", non_negative(g.min_force), NON_NEGATIVE),
            (
                "gripper.max_force",
                g.max_force.is_finite() && g.max_force >= g.min_force && g.max_force > 0.0,
                "must be finite, > 0 and >= min_force",
            ),
            ("gripper.finger_length", positive(g.finger_length), POSITIVE),
            (
                "gripper.palm",
                g.palm.iter().all(|v| positive(*v)),
                POSITIVE,
            ),
            (
                "base.footprint",
                b.footprint.iter().all(|v| positive(*v)),
                POSITIVE,
            ),
            ("base.max_lin_vel", positive(b.max_lin_vel), POSITIVE),
            (
                "base.max_lat_vel",
                non_negative(b.max_lat_vel),
                NON_NEGATIVE,
            ),
            ("base.max_ang_vel", positive(b.max_ang_vel), POSITIVE),
            ("base.max_lin_acc", positive(b.max_lin_acc), POSITIVE),
            ("base.max_ang_acc", positive(b.max_ang_acc), POSITIVE),
            ("base.goal_tol_xy", positive(b.goal_tol_xy), POSITIVE),
            ("base.goal_tol_yaw", positive(b.goal_tol_yaw), POSITIVE),
            (
                "base.pose_noise_xy_sigma",
                non_negative(b.pose_noise_xy_sigma),
                NON_NEGATIVE,
            ),
            (
                "base.pose_noise_yaw_sigma",
                non_negative(b.pose_noise_yaw_sigma),
                NON_NEGATIVE,
            ),
            (
                "sensor.mount",
                s.mount.iter().all(|v| v.is_finite()),
                "must be finite",
            ),
            (
                "sensor.hfov_deg",
                [s.hfov_deg, s.vfov_deg]
                    .iter()
                    .all(|v| positive(*v) && *v < 180.0),
                "fields of view must be in (0, 180) degrees",
            ),
            (
                "sensor.max_range",
                non_negative(s.min_range) && s.max_range.is_finite() && s.max_range > s.min_range,
                "ranges must be finite, min_range >= 0 and max_range > min_range",
            ),
            (
                "sensor.duration",
                positive(s.duration)
                    && [s.depth_sigma_k, s.lateral_sigma, s.qr_sigma]
                        .iter()
                        .all(|v| non_negative(*v)),
                "duration must be > 0 and the noise sigmas >= 0, all finite",
            ),
            (
                "rack",
                self.rack.as_ref().is_none_or(|r| {
                    r.slots > 0
                        && r.pose.iter().all(|v| v.is_finite())
                        && r.size.iter().all(|v| positive(*v))
                }),
                "needs at least one slot, a finite pose and sizes > 0",
            ),
        ];
        checks
            .into_iter()
            .find(|(_, ok, _)| !ok)
            .map(|(field, _, message)| (field, message))
    }
}

/// Where an arm reaches, seen from above, in its base frame: its first joint's
/// position (at `home`) and the farthest the tool gets from it horizontally over 4096
/// configurations drawn within the joint limits (the same draw every time).
pub fn arm_reach(chain: &Chain, home: &[f64]) -> skillhost_robot::ArmReach {
    use rand::SeedableRng as _;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eac);
    let mount = chain.frames(home)[0].translation.vector;
    let radius = (0..4096)
        .map(|_| {
            let tool = chain.tool(&chain.random(&mut rng)).translation.vector;
            (tool.x - mount.x).hypot(tool.y - mount.y)
        })
        .fold(0.0, f64::max);
    skillhost_robot::ArmReach {
        mount: [mount.x, mount.y],
        radius,
    }
}

impl Profile {
    /// A profile file (a name with an extension, or an existing path), else a shipped
    /// profile by name.
    pub fn named(name: &str) -> Result<Profile> {
        Profile::load(&Profile::path_of(name)?)
    }

    /// The file [`Profile::named`] reads for `name`.
    pub fn path_of(name: &str) -> Result<PathBuf> {
        let path = Path::new(name);
        if path.extension().is_some() || path.exists() {
            return Ok(path.to_path_buf());
        }
        let shipped = shipped_dir().join(format!("{name}.toml"));
        if !shipped.exists() {
            return Err(Error::UnknownProfile {
                name: name.into(),
                known: "pr2, little-helper".into(),
            });
        }
        Ok(shipped)
    }

    /// Loads `<name>.toml` (and the URDF it names) from the shipped profiles.
    pub fn shipped(name: &str) -> Result<Profile> {
        let path = shipped_dir().join(format!("{name}.toml"));
        if !path.exists() {
            return Err(Error::UnknownProfile {
                name: name.into(),
                known: "pr2, little-helper".into(),
            });
        }
        Profile::load(&path)
    }

    /// Loads a profile file; its `urdf` path is relative to the file.
    pub fn load(path: &Path) -> Result<Profile> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let file: ProfileFile = toml::from_str(&text).map_err(|e| Error::toml(path, e))?;
        let urdf_path = path.parent().unwrap_or(Path::new(".")).join(&file.urdf);
        let urdf_text =
            std::fs::read_to_string(&urdf_path).map_err(|e| Error::io(&urdf_path, e))?;
        let urdf = urdf_rs::read_from_string(&urdf_text).map_err(|e| Error::Urdf {
            path: urdf_path.clone(),
            message: e.to_string(),
        })?;
        let chain = Chain::from_urdf(&urdf, &file.base_link, &file.tool_link, &file.fixed_joints)
            .map_err(|message| Error::Urdf {
            path: urdf_path.clone(),
            message,
        })?;
        let bad = |field: &str, message: String| Error::Invalid {
            path: path.to_path_buf(),
            field: field.into(),
            message,
        };
        if file.arm.link_radius.len() != chain.dof() {
            return Err(bad(
                "arm.link_radius",
                format!(
                    "has {} entries; the chain has {} joints",
                    file.arm.link_radius.len(),
                    chain.dof()
                ),
            ));
        }
        if file.arm.home.len() != chain.dof() {
            return Err(bad(
                "arm.home",
                format!(
                    "has {} entries; the chain has {} joints",
                    file.arm.home.len(),
                    chain.dof()
                ),
            ));
        }
        if let Some(j) = chain
            .joints()
            .iter()
            .zip(&file.arm.home)
            .position(|(j, q)| !j.within(*q))
        {
            return Err(bad(
                "arm.home",
                format!(
                    "value {} is outside the limits of `{}`",
                    file.arm.home[j],
                    chain.joints()[j].name
                ),
            ));
        }
        if !(file.arm.velocity_scale > 0.0 && file.arm.velocity_scale <= 1.0) {
            return Err(bad("arm.velocity_scale", "must be in (0, 1]".into()));
        }
        if let Some((field, message)) = file.out_of_range() {
            return Err(bad(field, message.into()));
        }
        Ok(Profile {
            name: file.name,
            model_of: file.model_of,
            capabilities: file.capabilities,
            reach: arm_reach(&chain, &file.arm.home),
            chain,
            arm: file.arm,
            gripper: file.gripper,
            base: file.base,
            sensor: file.sensor,
            rack: file.rack,
            urdf_text,
        })
    }

    /// Whether the profile has `capability`.
    pub fn has(&self, capability: Capability) -> bool {
        self.capabilities.contains(&capability)
    }
}
