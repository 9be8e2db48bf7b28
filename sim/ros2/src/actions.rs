//! One loop for every action server: goals are checked (rejected when malformed),
//! executed one at a time on a blocking thread (the simulator's primitives compute, and
//! may keep to a pace), and answered with their result; cancel requests are answered
//! with nothing cancelling, since a simulated motion is atomic.

use crate::create_error;
use ros2_client::action::{AsyncActionServer, GoalEndStatus};
use ros2_client::{Message, Node};
use skillhost_ros2::node::{NodeError, action_server_qos, topic_name};
use skillhost_ros2::{Interfaces, RosAction};
use std::sync::Arc;
use std::time::Duration;

/// When after a result the state is published at once: soon after (on loopback the
/// result has arrived by then), and again later for a client that got it later (a
/// loaded machine). The first is below tokio's timer resolution of 1 ms: slept on a
/// blocking thread.
const AFTER_RESULT: [Duration; 2] = [Duration::from_micros(400), Duration::from_millis(3)];

/// How long a finished goal's result waits for the client to ask for it.
const RESULT_WAIT: Duration = Duration::from_secs(30);

/// What to do with a goal.
pub(crate) trait Handler<G, R>: Send + Sync + 'static {
    /// `Err(why)` rejects the goal before it is accepted.
    fn check(&self, goal: &G) -> Result<(), String>;
    /// Executes an accepted goal: how it ended and its result.
    fn execute(&self, goal: G) -> (GoalEndStatus, R);
}

/// Serves action `A` on `node` under the absolute `name` with `handler`, until the
/// runtime stops; after each result, the robot's state is published at once
/// (`published`), so that a client waiting for the state after the motion has it.
pub(crate) fn serve<A, H>(
    node: &mut Node,
    name: &str,
    interfaces: &Interfaces,
    published: &crate::state::PublishNow,
    handler: H,
) -> Result<(), NodeError>
where
    A: RosAction,
    A::Goal: Send + Sync,
    A::Result: Send + Sync,
    A::Feedback: Send + Sync,
    H: Handler<A::Goal, A::Result>,
{
    let server = node
        .create_action_server::<A::Goal, A::Result, A::Feedback>(
            interfaces.service_mapping.into(),
            &topic_name(name)?,
            &A::action_type_name(),
            action_server_qos(),
        )
        .map_err(|e| create_error(&format!("action server {name}"), e))?;
    spawn(AsyncActionServer::new(server), handler, published.clone());
    Ok(())
}

/// Serves `server` with `handler` until the runtime stops.
fn spawn<G, R, F, H>(
    server: AsyncActionServer<G, R, F>,
    handler: H,
    published: crate::state::PublishNow,
) where
    G: Message + Clone + Send + Sync + 'static,
    R: Message + Clone + Send + Sync + 'static,
    F: Message + Send + Sync + 'static,
    H: Handler<G, R>,
{
    let server = Arc::new(server);
    let handler = Arc::new(handler);
    let cancels = server.clone();
    tokio::spawn(async move {
        loop {
            if let Ok(c) = cancels.receive_cancel_request().await {
                let _ = cancels
                    .respond_to_cancel_requests(&c, std::iter::empty())
                    .await;
            }
        }
    });
    tokio::spawn(async move {
        loop {
            let Ok(new) = server.receive_new_goal().await else {
                continue;
            };
            let Some(goal) = server.get_new_goal(new.clone()) else {
                continue;
            };
            if handler.check(&goal).is_err() {
                let _ = server.reject_goal(new).await;
                continue;
            }
            let Ok(accepted) = server.accept_goal(new).await else {
                continue;
            };
            let Ok(executing) = server.start_executing_goal(accepted).await else {
                continue;
            };
            let h = handler.clone();
            let done = tokio::task::spawn_blocking(move || h.execute(goal)).await;
            let (status, result) = match done {
                Ok(r) => r,
                Err(_) => continue,
            };
            let server = server.clone();
            let published = published.clone();
            // The result waits for the client's request without holding up the next goal.
            tokio::spawn(async move {
                let _ = tokio::time::timeout(
                    RESULT_WAIT,
                    server.send_result_response(executing, status, result),
                )
                .await;
                // The state after the motion, stamped after the client has the result
                // (a client waits for a sample stamped after it).
                let _ = tokio::task::spawn_blocking(|| std::thread::sleep(AFTER_RESULT[0])).await;
                published.now();
                tokio::time::sleep(AFTER_RESULT[1] - AFTER_RESULT[0]).await;
                published.now();
            });
        }
    });
}
