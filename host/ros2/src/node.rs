//! Nodes, names and the quality-of-service profiles ROS 2 uses by default, so that our
//! publishers, subscriptions, action servers and clients match those of any ROS 2 node
//! (a reliable subscriber does not match a best-effort writer; a transient-local reader
//! does not match a volatile one).

use ros2_client::action::{ActionClientQosPolicies, ActionServerQosPolicies};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, ContextOptions, Name, Node, NodeName, NodeOptions, QosProfile};

/// Why a node could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum NodeError {
    /// A name ROS 2 would not accept.
    #[error("ROS 2 name `{name}`: {reason}")]
    Name {
        /// The name.
        name: String,
        /// Why.
        reason: String,
    },
    /// DDS could not create something (a participant, topic, reader or writer).
    #[error("creating {what}: {reason}")]
    Create {
        /// What.
        what: String,
        /// DDS's reason.
        reason: String,
    },
}

/// An absolute ROS 2 name (`/arm_controller/follow_joint_trajectory`) split as
/// `ros2_client` wants it, or why it is not one.
pub fn name(full: &str) -> Result<Name, String> {
    let Some(rest) = full.strip_prefix('/') else {
        return Err("must be absolute (start with `/`)".into());
    };
    let (ns, base) = match rest.rsplit_once('/') {
        Some((ns, base)) => (format!("/{ns}"), base),
        None => ("/".to_string(), rest),
    };
    Name::new(&ns, base).map_err(|e| format!("{e:?}"))
}

/// [`name`], as a [`NodeError`].
pub fn topic_name(full: &str) -> Result<Name, NodeError> {
    name(full).map_err(|reason| NodeError::Name {
        name: full.into(),
        reason,
    })
}

/// A node `base` in namespace `/` on DDS domain `domain_id`, with parameter services
/// and `/rosout` as any ROS 2 node has. Run its spinner (`node.spinner()`) on an
/// executor.
pub fn node(domain_id: u16, base: &str) -> Result<Node, NodeError> {
    let create = |what: &str, e: String| NodeError::Create {
        what: what.into(),
        reason: e,
    };
    let ctx = Context::with_options(ContextOptions::new().domain_id(domain_id))
        .map_err(|e| create("the DDS participant", format!("{e:?}")))?;
    let name = NodeName::new("/", base).map_err(|e| NodeError::Name {
        name: base.into(),
        reason: format!("{e:?}"),
    })?;
    ctx.new_node(name, NodeOptions::new().enable_rosout(true))
        .map_err(|e| create("the node", format!("{e:?}")))
}

/// A reliable, volatile publisher keeping the last `depth` samples (rclcpp's default).
pub fn reliable(depth: usize) -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(std::time::Duration::from_millis(100)))
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// `/tf_static`: reliable and transient local, so a late subscriber gets the fixed frames.
pub fn latched() -> QosProfile {
    reliable(1)
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

/// ROS 2's default action QoS, server side: services and feedback reliable and
/// volatile, the status topic transient local.
pub fn action_server_qos() -> ActionServerQosPolicies {
    let service = reliable(10);
    ActionServerQosPolicies {
        goal_service: service.clone(),
        result_service: service.clone(),
        cancel_service: service.clone(),
        feedback_publisher: service,
        status_publisher: latched(),
    }
}

/// ROS 2's default action QoS, client side.
pub fn action_client_qos() -> ActionClientQosPolicies {
    let service = reliable(10);
    ActionClientQosPolicies {
        goal_service: service.clone(),
        result_service: service.clone(),
        cancel_service: service.clone(),
        feedback_subscription: service,
        status_subscription: latched(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_must_be_absolute_and_valid() {
        assert!(name("/joint_states").is_ok());
        assert!(name("/arm_controller/follow_joint_trajectory").is_ok());
        assert!(name("joint_states").unwrap_err().contains("absolute"));
        assert!(name("/bad name").is_err());
    }
}
