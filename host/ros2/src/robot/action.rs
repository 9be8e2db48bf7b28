//! The action clients, and one call of a goal: sent, accepted or refused, and its result
//! awaited — each within a budget, so a server that is gone or silent is an error that
//! says what it waited for, never a hang.

use crate::Interfaces;
use crate::msgs::RosAction;
use crate::msgs::control_msgs::{
    FollowJointTrajectoryAction, GripperCommandAction, PointHeadAction,
};
use crate::msgs::nav2_msgs::NavigateToPoseAction;
use crate::node::{NodeError, action_client_qos, topic_name};
use ros2_client::Node;
use ros2_client::action::ActionClient;
use ros2_client::action_msgs::GoalStatusEnum;
use skillhost_robot::PrimitiveError;
use std::time::Duration;

/// An action's name and its client.
pub(crate) type Client<A> = (
    String,
    ActionClient<<A as RosAction>::Goal, <A as RosAction>::Result, <A as RosAction>::Feedback>,
);

/// One client per action the backend calls.
pub(crate) struct Clients {
    pub(crate) arm: Client<FollowJointTrajectoryAction>,
    pub(crate) gripper: Client<GripperCommandAction>,
    pub(crate) navigation: Client<NavigateToPoseAction>,
    pub(crate) head: Client<PointHeadAction>,
}

fn client<A: RosAction>(
    node: &mut Node,
    name: &str,
    interfaces: &Interfaces,
) -> Result<Client<A>, NodeError> {
    let c = node
        .create_action_client::<A::Goal, A::Result, A::Feedback>(
            interfaces.service_mapping.into(),
            &topic_name(name)?,
            &A::action_type_name(),
            action_client_qos(),
        )
        .map_err(|e| super::state::create(&format!("action client {name}"), e))?;
    Ok((name.to_string(), c))
}

impl Clients {
    pub(crate) fn new(node: &mut Node, i: &Interfaces) -> Result<Clients, NodeError> {
        Ok(Clients {
            arm: client::<FollowJointTrajectoryAction>(node, &i.follow_joint_trajectory, i)?,
            gripper: client::<GripperCommandAction>(node, &i.gripper_command, i)?,
            navigation: client::<NavigateToPoseAction>(node, &i.navigate_to_pose, i)?,
            head: client::<PointHeadAction>(node, &i.point_head, i)?,
        })
    }
}

/// How a goal ended.
pub(crate) enum Ended<R> {
    /// Succeeded, with its result.
    Succeeded(R),
    /// Aborted or cancelled by the server, with its result.
    Failed(GoalStatusEnum, R),
}

/// Sends `goal` to `client` (named `name`): accepted within `accept`, its result within
/// `finish`. A refusal or a silence is a [`PrimitiveError`] naming the action.
pub(crate) async fn call<A: RosAction>(
    (name, client): &Client<A>,
    goal: A::Goal,
    accept: Duration,
    finish: Duration,
) -> Result<Ended<A::Result>, PrimitiveError> {
    let sent = tokio::time::timeout(accept, client.async_send_goal(goal)).await;
    let (id, response) = match sent {
        Err(_) => {
            return Err(PrimitiveError::Failed(format!(
                "{name}: no answer to the goal within {accept:?} (is the action server running?)"
            )));
        }
        Ok(Err(e)) => return Err(PrimitiveError::Failed(format!("{name}: {e}"))),
        Ok(Ok(r)) => r,
    };
    if !response.accepted {
        return Err(PrimitiveError::InvalidArgument(format!(
            "{name}: the robot rejected the goal"
        )));
    }
    match tokio::time::timeout(finish, client.async_request_result(id)).await {
        Err(_) => Err(PrimitiveError::Failed(format!(
            "{name}: no result within {finish:?}"
        ))),
        Ok(Err(e)) => Err(PrimitiveError::Failed(format!("{name}: {e}"))),
        Ok(Ok((GoalStatusEnum::Succeeded, r))) => Ok(Ended::Succeeded(r)),
        Ok(Ok((status, r))) => Ok(Ended::Failed(status, r)),
    }
}
