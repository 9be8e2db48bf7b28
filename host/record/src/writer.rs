//! [`Recorder`]: one MCAP file, its channels, and the clock its messages are stamped by.

use crate::error::RecordError;
use crate::schema::schema_text;
use parking_lot::Mutex;
use ros2_client::dds::rustdds::CDRSerializerAdapter;
use ros2_client::dds::rustdds::no_key::SerializerAdapter;
use serde::Serialize;
use skillhost_robot::{Detection, Isometry, Robot};
use skillhost_ros2::Frames;
use skillhost_ros2::convert::detection_msg;
use skillhost_ros2::msgs::builtin::Time;
use skillhost_ros2::msgs::geometry_msgs::{PoseStamped, TransformStamped};
use skillhost_ros2::msgs::sensor_msgs::JointState;
use skillhost_ros2::msgs::std_msgs::{self, Header};
use skillhost_ros2::msgs::tf2_msgs::TFMessage;
use skillhost_ros2::msgs::vision_msgs::Detection3DArray;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The topics a recording has, each with its ROS 2 type.
pub mod topics {
    /// `sensor_msgs/msg/JointState`: arm and gripper joints, before and after every
    /// primitive.
    pub const JOINT_STATES: &str = "/joint_states";
    /// `tf2_msgs/msg/TFMessage`: map → base → tool with every robot sample, and map →
    /// entity for every world-model entity a commit placed.
    pub const TF: &str = "/tf";
    /// `geometry_msgs/msg/PoseStamped`: the base's localised pose in the map.
    pub const BASE_POSE: &str = "/base_pose";
    /// `vision_msgs/msg/Detection3DArray`: what each look detected, in the map.
    pub const DETECTIONS: &str = "/detections";
    /// `std_msgs/msg/String`: each world-model commit as JSON (revision and changes).
    pub const WORLD: &str = "/skillhost/world_changes";
    /// `std_msgs/msg/String`: the host's events as JSON (primitives, steps, runs).
    pub const EVENTS: &str = "/skillhost/events";
}

/// What a recording's messages are stamped by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeBase {
    /// A simulated robot: `start` plus the robot's simulated clock, so that a run
    /// replays at the pace the robot would have moved.
    Simulated {
        /// The recording's start [ns since the Unix epoch].
        start: u64,
    },
    /// A real robot: the wall clock.
    Wall,
}

impl TimeBase {
    /// Simulated time from now on.
    pub fn simulated_from_now() -> TimeBase {
        TimeBase::Simulated { start: wall_ns() }
    }
}

/// The wall clock [ns since the Unix epoch].
fn wall_ns() -> u64 {
    u64::try_from(Time::now().as_nanos()).unwrap_or(0)
}

/// How many messages each topic got, when a recording is finished.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Summary {
    /// The file.
    pub path: PathBuf,
    /// Messages by topic.
    pub messages: BTreeMap<String, u64>,
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let total: u64 = self.messages.values().sum();
        let each: Vec<String> = self
            .messages
            .iter()
            .map(|(t, n)| format!("{t} {n}"))
            .collect();
        write!(
            f,
            "recorded {total} messages to {}: {}",
            self.path.display(),
            each.join(", ")
        )
    }
}

struct Channel {
    id: u16,
    sequence: u32,
}

struct Inner {
    writer: Option<mcap::Writer<BufWriter<File>>>,
    channels: BTreeMap<&'static str, Channel>,
    counts: BTreeMap<String, u64>,
    /// The newest stamp written [ns]: events and commits, which have no robot at hand,
    /// take it (with a simulated clock), and no stamp goes back in time.
    last: u64,
    /// The first write error; the recording stops there and [`Recorder::finish`] says so.
    failed: Option<String>,
}

/// An MCAP recording being written. Cheap to clone: every clone writes to the same file.
/// A write error never fails what is being recorded: the recording stops, and
/// [`Recorder::finish`] returns the error.
#[derive(Clone)]
pub struct Recorder {
    inner: Arc<Mutex<Inner>>,
    path: PathBuf,
    frames: Arc<Frames>,
    time: TimeBase,
}

/// The topics and their types, in the order the channels are made.
const CHANNELS: [(&str, &str); 6] = [
    (topics::JOINT_STATES, "sensor_msgs/msg/JointState"),
    (topics::TF, "tf2_msgs/msg/TFMessage"),
    (topics::BASE_POSE, "geometry_msgs/msg/PoseStamped"),
    (topics::DETECTIONS, "vision_msgs/msg/Detection3DArray"),
    (topics::WORLD, "std_msgs/msg/String"),
    (topics::EVENTS, "std_msgs/msg/String"),
];

impl Recorder {
    /// Creates (or truncates) the MCAP file `path`, with one channel per topic of
    /// [`topics`]; robot frames are named by `frames`.
    pub fn create(path: &Path, frames: Frames, time: TimeBase) -> Result<Recorder, RecordError> {
        let io = |e: std::io::Error| RecordError::Io {
            path: path.to_path_buf(),
            source: e,
        };
        let mcap_err = |e: mcap::McapError| RecordError::Mcap {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let file = File::create(path).map_err(io)?;
        let mut writer = mcap::WriteOptions::new()
            .compression(None)
            .profile("ros2")
            .library(concat!("skillhost ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(mcap_err)?;
        let mut channels = BTreeMap::new();
        let mut schemas = BTreeMap::new();
        for (topic, ty) in CHANNELS {
            let schema = match schemas.get(ty) {
                Some(id) => *id,
                None => {
                    let id = writer
                        .add_schema(ty, "ros2msg", schema_text(ty).as_bytes())
                        .map_err(mcap_err)?;
                    schemas.insert(ty, id);
                    id
                }
            };
            let id = writer
                .add_channel(schema, topic, "cdr", &BTreeMap::new())
                .map_err(mcap_err)?;
            channels.insert(topic, Channel { id, sequence: 0 });
        }
        Ok(Recorder {
            inner: Arc::new(Mutex::new(Inner {
                writer: Some(writer),
                channels,
                counts: BTreeMap::new(),
                last: 0,
                failed: None,
            })),
            path: path.to_path_buf(),
            frames: Arc::new(frames),
            time,
        })
    }

    /// The stamp of a robot sample [ns]: from the robot's clock, or the wall's.
    fn robot_time(&self, robot: &dyn Robot) -> u64 {
        match self.time {
            TimeBase::Simulated { start } => {
                start.saturating_add((robot.clock().max(0.0) * 1e9) as u64)
            }
            TimeBase::Wall => wall_ns(),
        }
    }

    /// The stamp of what has no robot at hand [ns].
    fn host_time(&self) -> u64 {
        match self.time {
            TimeBase::Simulated { .. } => self.inner.lock().last,
            TimeBase::Wall => wall_ns(),
        }
    }

    /// Writes `message` on `topic` at `t` [ns] (or later, if something newer was
    /// written), as CDR with its encapsulation header.
    fn write<M: Serialize>(&self, topic: &'static str, t: u64, message: &M) {
        let mut inner = self.inner.lock();
        if inner.failed.is_some() {
            return;
        }
        let t = t.max(inner.last);
        inner.last = t;
        // Little-endian CDR, as a ROS 2 publisher puts it in its RTPS payload.
        let body = match <CDRSerializerAdapter<M> as SerializerAdapter<M>>::to_bytes(message) {
            Ok(b) => b,
            Err(e) => {
                inner.failed = Some(format!("encoding a message on {topic}: {e}"));
                return;
            }
        };
        let mut data = Vec::with_capacity(body.len() + 4);
        data.extend_from_slice(&[0, 1, 0, 0]);
        data.extend_from_slice(&body);
        let Some(channel) = inner.channels.get_mut(topic) else {
            return;
        };
        let header = mcap::records::MessageHeader {
            channel_id: channel.id,
            sequence: channel.sequence,
            log_time: t,
            publish_time: t,
        };
        channel.sequence += 1;
        let result = match inner.writer.as_mut() {
            Some(w) => w.write_to_known_channel(&header, &data),
            None => return,
        };
        match result {
            Ok(()) => *inner.counts.entry(topic.to_string()).or_insert(0) += 1,
            Err(e) => inner.failed = Some(format!("writing {topic}: {e}")),
        }
    }

    /// A header stamped `t` [ns] in `frame`.
    fn header(t: u64, frame: &str) -> Header {
        Header::new(Time::from_nanos(t as i64), frame)
    }

    /// Records what `robot` reports of itself now: its joint states (if it gives
    /// them), map → base → tool on tf, and the base's pose.
    pub fn sample(&self, robot: &dyn Robot) {
        let t = self.robot_time(robot);
        let f = &self.frames;
        if let Some(j) = robot.joint_state() {
            let msg = JointState {
                header: Self::header(t, ""),
                name: j.names,
                position: j.positions,
                ..Default::default()
            };
            self.write(topics::JOINT_STATES, t, &msg);
        }
        let base = robot.base_pose();
        let tool = base.inverse() * robot.tool_pose();
        let tf = TFMessage {
            transforms: vec![
                transform(t, &f.map, &f.base, base),
                transform(t, &f.base, &f.tool, tool),
            ],
        };
        self.write(topics::TF, t, &tf);
        let pose = PoseStamped {
            header: Self::header(t, &f.map),
            pose: base.into(),
        };
        self.write(topics::BASE_POSE, t, &pose);
    }

    /// Records what one look of `robot` detected (poses in the map frame).
    pub fn detections(&self, robot: &dyn Robot, seen: &[Detection]) {
        let t = self.robot_time(robot);
        let header = Self::header(t, &self.frames.map);
        let msg = Detection3DArray {
            detections: seen
                .iter()
                .map(|d| detection_msg(d, d.pose, header.clone()))
                .collect(),
            header,
        };
        self.write(topics::DETECTIONS, t, &msg);
    }

    /// Records one world-model commit: its revision and changes as JSON, and the new
    /// pose of every entity it placed as map → entity on tf.
    pub fn world_commit(&self, revision: u64, changes: &[skillhost_world::Change]) {
        let t = self.host_time();
        let text = serde_json::json!({ "revision": revision, "changes": changes });
        self.write(
            topics::WORLD,
            t,
            &std_msgs::String {
                data: text.to_string(),
            },
        );
        let placed: Vec<TransformStamped> = changes
            .iter()
            .filter_map(|c| match c {
                skillhost_world::Change::SetPose { id, pose } => Some((id, *pose)),
                skillhost_world::Change::AddEntity { entity } => Some((&entity.id, entity.pose)),
                _ => None,
            })
            .map(|(id, pose)| transform(t, &self.frames.map, id, pose))
            .collect();
        if !placed.is_empty() {
            self.write(topics::TF, t, &TFMessage { transforms: placed });
        }
    }

    /// Records one of the host's events (a JSON object: primitive, step, run ...).
    pub fn event(&self, event: &serde_json::Value) {
        let t = self.host_time();
        self.write(
            topics::EVENTS,
            t,
            &std_msgs::String {
                data: event.to_string(),
            },
        );
    }

    /// Records `robot`'s primitive `name` (e.g. `arm.move-to`) and how it ended.
    pub fn primitive(&self, robot: &dyn Robot, name: &str, error: Option<String>) {
        let t = self.robot_time(robot);
        {
            let mut inner = self.inner.lock();
            inner.last = inner.last.max(t);
        }
        let mut e = serde_json::json!({ "type": "primitive", "name": name, "ok": error.is_none() });
        if let Some(error) = error {
            e["error"] = error.into();
        }
        self.event(&e);
    }

    /// Writes the file's index and footer. Later writes are dropped. The error of the
    /// first write that failed, if one did.
    pub fn finish(&self) -> Result<Summary, RecordError> {
        let mut inner = self.inner.lock();
        let writer = inner.writer.take();
        if let Some(message) = inner.failed.clone() {
            return Err(RecordError::Mcap {
                path: self.path.clone(),
                message,
            });
        }
        if let Some(mut w) = writer {
            w.finish().map_err(|e| RecordError::Mcap {
                path: self.path.clone(),
                message: e.to_string(),
            })?;
        }
        let mut messages = inner.counts.clone();
        for (topic, _) in CHANNELS {
            messages.entry(topic.to_string()).or_insert(0);
        }
        Ok(Summary {
            path: self.path.clone(),
            messages,
        })
    }
}

/// `child`'s pose in `parent` at `t` [ns], as tf has it.
fn transform(t: u64, parent: &str, child: &str, pose: Isometry) -> TransformStamped {
    TransformStamped {
        header: Recorder::header(t, parent),
        child_frame_id: child.to_string(),
        transform: pose.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use skillhost_ros2::RosType;

    fn full<T: RosType>() -> String {
        format!("{}/msg/{}", T::PACKAGE, T::NAME)
    }

    #[test]
    fn the_channels_carry_the_types_that_are_written() {
        let written = [
            full::<JointState>(),
            full::<TFMessage>(),
            full::<PoseStamped>(),
            full::<Detection3DArray>(),
            full::<std_msgs::String>(),
            full::<std_msgs::String>(),
        ];
        let declared: Vec<String> = CHANNELS.iter().map(|(_, t)| t.to_string()).collect();
        assert_eq!(declared, written);
    }
}
