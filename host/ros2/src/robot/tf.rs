//! A small tf2 buffer: the newest transform to each child frame from `/tf` (moving) and
//! `/tf_static` (fixed), and lookups along the tree. Only the newest sample of each
//! moving transform is kept — the backend asks where things are now, or requires a
//! sample newer than a given time ([`TfBuffer::lookup`]'s `since`), never the past.

use crate::msgs::tf2_msgs::TFMessage;
use parking_lot::Mutex;
use skillhost_robot::Isometry;
use std::collections::HashMap;
use std::sync::Arc;

/// Longest chain of frames a lookup follows (a loop in a broken tree ends there).
const MAX_DEPTH: usize = 64;

/// One edge of the tree: a child's pose in its parent.
#[derive(Debug, Clone)]
struct Link {
    parent: String,
    pose: Isometry,
    /// The sample's stamp [s].
    stamp: f64,
    fixed: bool,
}

/// The newest transforms; shared with the subscriptions' tasks.
#[derive(Clone, Default)]
pub struct TfBuffer {
    links: Arc<Mutex<HashMap<String, Link>>>,
}

/// Why a lookup failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TfError {
    /// No transform reaches the frame.
    #[error("no transform to frame `{0}` on tf")]
    Unknown(String),
    /// The two frames are in different trees.
    #[error("frames `{0}` and `{1}` are not connected on tf")]
    Disconnected(String, String),
    /// A moving transform on the way is older than asked.
    #[error("the transform {parent} → {child} is stale: stamped {age:.3} s before it was needed")]
    Stale {
        /// The parent frame.
        parent: String,
        /// The child frame.
        child: String,
        /// How much older than asked [s].
        age: f64,
    },
    /// The tree has a loop, or is deeper than [`MAX_DEPTH`].
    #[error("the tf tree above `{0}` loops or is deeper than {MAX_DEPTH} frames")]
    Loop(String),
}

impl TfBuffer {
    /// Takes in the transforms of one message; a transform that is not rigid (NaNs, a
    /// quaternion that is no rotation) is dropped, as tf2 drops it.
    pub fn insert(&self, message: &TFMessage, fixed: bool) {
        let mut links = self.links.lock();
        for t in &message.transforms {
            let Ok(pose) = Isometry::try_from(t.transform) else {
                continue;
            };
            if t.child_frame_id.is_empty() || t.child_frame_id == t.header.frame_id {
                continue;
            }
            links.insert(
                t.child_frame_id.clone(),
                Link {
                    parent: t.header.frame_id.clone(),
                    pose,
                    stamp: t.header.stamp.as_secs_f64(),
                    fixed,
                },
            );
        }
    }

    /// The pose of `frame` in `target`. With `since` [s], every moving transform on the
    /// way must be stamped at or after it.
    pub fn lookup(
        &self,
        target: &str,
        frame: &str,
        since: Option<f64>,
    ) -> Result<Isometry, TfError> {
        let links = self.links.lock();
        let (root_a, a) = to_root(&links, frame, since)?;
        let (root_b, b) = to_root(&links, target, since)?;
        if root_a != root_b {
            return Err(TfError::Disconnected(target.into(), frame.into()));
        }
        Ok(b.inverse() * a)
    }
}

/// The root above `frame` and `frame`'s pose in it.
fn to_root(
    links: &HashMap<String, Link>,
    frame: &str,
    since: Option<f64>,
) -> Result<(String, Isometry), TfError> {
    let mut pose = Isometry::identity();
    let mut at = frame.to_string();
    if !links.contains_key(frame) && !links.values().any(|l| l.parent == frame) {
        return Err(TfError::Unknown(frame.into()));
    }
    for _ in 0..MAX_DEPTH {
        let Some(link) = links.get(&at) else {
            return Ok((at, pose));
        };
        if let Some(since) = since
            && !link.fixed
            && link.stamp < since
        {
            return Err(TfError::Stale {
                parent: link.parent.clone(),
                child: at,
                age: since - link.stamp,
            });
        }
        pose = link.pose * pose;
        at = link.parent.clone();
    }
    Err(TfError::Loop(frame.into()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msgs::builtin::Time;
    use crate::msgs::geometry_msgs::TransformStamped;
    use crate::msgs::std_msgs::Header;

    fn link(parent: &str, child: &str, x: f64, stamp: f64) -> TransformStamped {
        TransformStamped {
            header: Header::new(Time::from_secs_f64(stamp), parent),
            child_frame_id: child.into(),
            transform: Isometry::translation(x, 0.0, 0.0).into(),
        }
    }

    #[test]
    fn lookups_compose_along_the_tree_and_refuse_stale_links() {
        let tf = TfBuffer::default();
        tf.insert(
            &TFMessage {
                transforms: vec![
                    link("map", "base", 1.0, 10.0),
                    link("base", "cam", 0.5, 10.0),
                ],
            },
            false,
        );
        tf.insert(
            &TFMessage {
                transforms: vec![link("cam", "optical", 0.25, 0.0)],
            },
            true,
        );
        let p = tf.lookup("map", "optical", None).unwrap();
        assert!((p.translation.vector.x - 1.75).abs() < 1e-12);
        let back = tf.lookup("optical", "map", None).unwrap();
        assert!((back.translation.vector.x + 1.75).abs() < 1e-12);
        let within = tf.lookup("base", "optical", None).unwrap();
        assert!((within.translation.vector.x - 0.75).abs() < 1e-12);
        // The static link is never stale; the moving ones are, after their stamp.
        assert!(tf.lookup("map", "optical", Some(10.0)).is_ok());
        let stale = tf.lookup("map", "optical", Some(11.0)).unwrap_err();
        assert!(matches!(stale, TfError::Stale { .. }), "{stale}");
        assert_eq!(
            tf.lookup("map", "nowhere", None).unwrap_err(),
            TfError::Unknown("nowhere".into())
        );
        tf.insert(
            &TFMessage {
                transforms: vec![link("odom", "other", 1.0, 10.0)],
            },
            false,
        );
        assert!(matches!(
            tf.lookup("map", "other", None).unwrap_err(),
            TfError::Disconnected(..)
        ));
    }
}
