//! The robot's URDF from its `/robot_description` topic (`std_msgs/msg/String`,
//! transient local, as `robot_state_publisher` latches it), for a profile whose
//! `[ros2] urdf-source` is `topic`.

use super::state::subscription;
use crate::msgs::std_msgs::String as Text;
use crate::node::{NodeError, latched};
use ros2_client::Node;
use std::time::Duration;

/// The first description published on `name`, waited for within `budget` on
/// `runtime`; `None` if none came.
pub(super) fn fetch(
    runtime: &tokio::runtime::Runtime,
    node: &mut Node,
    name: &str,
    budget: Duration,
) -> Result<Option<String>, NodeError> {
    let sub = {
        let _enter = runtime.enter();
        subscription::<Text>(node, name, latched())?
    };
    Ok(runtime.block_on(async {
        use futures_util::StreamExt as _;
        let stream = sub.async_stream();
        futures_util::pin_mut!(stream);
        let deadline = tokio::time::Instant::now() + budget;
        loop {
            match tokio::time::timeout_at(deadline, stream.next()).await {
                Ok(Some(Ok((text, _)))) => return Some(text.data),
                // A sample that did not decode: wait for another.
                Ok(Some(Err(_))) => continue,
                Ok(None) | Err(_) => return None,
            }
        }
    }))
}
