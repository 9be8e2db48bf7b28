//! A robot profile as the ROS 2 backend reads it: the same file as the simulator's
//! profiles (sim/profiles/*.toml), of which it takes what a real robot's profile says —
//! its name, capabilities, the arm's URDF chain, the gripper's stroke, whether it has a
//! rack, the range its detector works in — and its `[ros2]` table ([`Interfaces`]). The
//! simulator's own fields (noise, speeds, the sensor's model) are not read.

use crate::Interfaces;
use serde::Deserialize;
use skillhost_kinematics::Chain;
use skillhost_robot::Capability;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Why a profile could not be loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ProfileError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a profile.
    #[error("{path}: {reason}")]
    Invalid {
        /// The file.
        path: String,
        /// What is wrong, with line and column where the TOML parser gives them.
        reason: String,
    },
}

#[derive(Deserialize)]
struct GripperPart {
    max_width: f64,
}

#[derive(Deserialize)]
struct SensorPart {
    min_range: f64,
    max_range: f64,
}

#[derive(Deserialize)]
struct ArmPart {
    #[serde(default)]
    home: Vec<f64>,
}

/// The parts of a profile file the backend reads (others are the simulator's).
#[derive(Deserialize)]
struct ProfileFile {
    name: String,
    urdf: PathBuf,
    base_link: String,
    tool_link: String,
    capabilities: Vec<Capability>,
    #[serde(default)]
    fixed_joints: BTreeMap<String, f64>,
    gripper: GripperPart,
    #[serde(default)]
    arm: Option<ArmPart>,
    #[serde(default)]
    rack: Option<toml::Value>,
    #[serde(default)]
    sensor: Option<SensorPart>,
    #[serde(default)]
    ros2: Interfaces,
}

/// A robot as the ROS 2 backend drives it.
#[derive(Debug, Clone)]
pub struct Ros2Profile {
    /// Profile name, e.g. `pr2`.
    pub name: String,
    /// What the profile says the robot can do.
    pub capabilities: Vec<Capability>,
    /// The arm's kinematic chain, base frame to tool frame, from the URDF.
    pub chain: Chain,
    /// The arm's joint names, in the chain's order.
    pub joints: Vec<String>,
    /// Widest gripper opening [m].
    pub gripper_max_width: f64,
    /// Whether the robot has a rack (the world model's `RACK`).
    pub rack: bool,
    /// The arm's rest configuration, if given.
    pub home: Vec<f64>,
    /// The distances the detector works within [m], nearest and farthest (`[sensor]`
    /// `min_range`, `max_range`): what a camera's calibration does not say.
    pub sensor_range: Option<(f64, f64)>,
    /// Which topics, actions and frames it uses.
    pub interfaces: Interfaces,
    /// The links and fixed joints the chain is cut from, for a URDF the robot gives.
    links: ChainLinks,
}

/// What of a URDF makes the arm's chain: its base and tool links, and the joints held
/// fixed.
#[derive(Debug, Clone)]
struct ChainLinks {
    base: String,
    tool: String,
    fixed: BTreeMap<String, f64>,
}

impl Ros2Profile {
    /// Loads a profile file; its `urdf` path is relative to the file.
    pub fn load(path: &Path) -> Result<Ros2Profile, ProfileError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ProfileError::Io {
            path: shown.clone(),
            source,
        })?;
        let invalid = |reason: String| ProfileError::Invalid {
            path: shown.clone(),
            reason,
        };
        let file: ProfileFile = toml::from_str(&text).map_err(|e| invalid(e.to_string()))?;
        file.ros2.check().map_err(|e| invalid(e.to_string()))?;
        let urdf_path = path.parent().unwrap_or(Path::new(".")).join(&file.urdf);
        let urdf = urdf_rs::read_file(&urdf_path).map_err(|e| ProfileError::Invalid {
            path: urdf_path.display().to_string(),
            reason: e.to_string(),
        })?;
        let sensor_range = match file.sensor {
            Some(SensorPart {
                min_range,
                max_range,
            }) if min_range.is_finite() && min_range >= 0.0 && max_range > min_range => {
                Some((min_range, max_range))
            }
            Some(s) => {
                return Err(invalid(format!(
                    "[sensor] min_range {} and max_range {}: need 0 <= min_range < max_range",
                    s.min_range, s.max_range
                )));
            }
            None => None,
        };
        let detects = file
            .capabilities
            .iter()
            .any(|c| matches!(c, Capability::ObjectDetection | Capability::CodeDetection));
        if detects && sensor_range.is_none() {
            return Err(invalid(
                "a robot that detects needs its detector's range: [sensor] min_range, max_range"
                    .into(),
            ));
        }
        let chain = Chain::from_urdf(&urdf, &file.base_link, &file.tool_link, &file.fixed_joints)
            .map_err(|e| invalid(format!("the arm's chain: {e}")))?;
        let links = ChainLinks {
            base: file.base_link,
            tool: file.tool_link,
            fixed: file.fixed_joints,
        };
        Ok(Ros2Profile {
            name: file.name,
            capabilities: file.capabilities,
            joints: chain.joints().iter().map(|j| j.name.clone()).collect(),
            chain,
            gripper_max_width: file.gripper.max_width,
            rack: file.rack.is_some(),
            home: file.arm.map(|a| a.home).unwrap_or_default(),
            sensor_range,
            interfaces: file.ros2,
            links,
        })
    }

    /// Takes the arm's chain from the URDF `text` (what the robot publishes on
    /// `/robot_description`) instead of the file's, cut at the same links. On error
    /// the profile is unchanged.
    pub fn use_urdf(&mut self, text: &str) -> Result<(), String> {
        let urdf = urdf_rs::read_from_string(text).map_err(|e| e.to_string())?;
        let l = &self.links;
        let chain = Chain::from_urdf(&urdf, &l.base, &l.tool, &l.fixed)?;
        self.joints = chain.joints().iter().map(|j| j.name.clone()).collect();
        self.chain = chain;
        Ok(())
    }
}
