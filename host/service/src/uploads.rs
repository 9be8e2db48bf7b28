//! Fair turns for uploads: compiling and describing a component holds one of the
//! runtime's few load slots for as long as the component takes (a describe may sleep
//! for its whole budget), so each client — a named token, or an address for
//! anonymous callers — has at most one upload in the runtime at a time. A client
//! that sends many therefore holds at most one slot, and another client's upload
//! finds the other free instead of waiting behind it.

use crate::error::ApiError;
use axum::http::StatusCode;
use parking_lot::Mutex;
use std::collections::HashMap;
use std::sync::Arc;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

/// Uploads one client may have waiting for its turn (beside the one it has in the
/// runtime); more are refused with 429 `busy`.
pub const UPLOADS_WAITING_PER_CLIENT: usize = 4;

/// Clients with an upload in the runtime or waiting, at most; a new client beyond them
/// is refused with 429 `busy` (the connection cap keeps it far below this anyway).
const MAX_CLIENTS: usize = 1024;

/// One client's turn and queue.
struct Client {
    turn: Arc<Semaphore>,
    /// Its uploads waiting or in the runtime.
    pending: usize,
}

/// Per-client turns for uploads.
#[derive(Default)]
pub(crate) struct UploadTurns {
    clients: Arc<Mutex<HashMap<String, Client>>>,
}

/// A client's turn, given back (and the client forgotten when it has nothing else
/// pending) when dropped — also when the request is dropped while it waits.
pub(crate) struct Turn {
    clients: Arc<Mutex<HashMap<String, Client>>>,
    client: String,
    _permit: Option<OwnedSemaphorePermit>,
}

impl Drop for Turn {
    fn drop(&mut self) {
        let mut clients = self.clients.lock();
        if let Some(c) = clients.get_mut(&self.client) {
            c.pending -= 1;
            if c.pending == 0 {
                clients.remove(&self.client);
            }
        }
    }
}

impl UploadTurns {
    /// Waits until `client` has no other upload in the runtime; 429 `busy` when it
    /// already has [`UPLOADS_WAITING_PER_CLIENT`] waiting.
    pub(crate) async fn enter(&self, client: &str) -> Result<Turn, ApiError> {
        let busy = |why: String| ApiError::new(StatusCode::TOO_MANY_REQUESTS, "busy", why);
        let semaphore = {
            let mut clients = self.clients.lock();
            if !clients.contains_key(client) && clients.len() >= MAX_CLIENTS {
                return Err(busy(format!(
                    "{MAX_CLIENTS} clients are uploading: try again when they are done"
                )));
            }
            let c = clients.entry(client.to_string()).or_insert_with(|| Client {
                turn: Arc::new(Semaphore::new(1)),
                pending: 0,
            });
            if c.pending > UPLOADS_WAITING_PER_CLIENT {
                return Err(busy(format!(
                    "{client} has an upload being checked and {UPLOADS_WAITING_PER_CLIENT} \
                     waiting: try again when they are done"
                )));
            }
            c.pending += 1;
            c.turn.clone()
        };
        let mut turn = Turn {
            clients: self.clients.clone(),
            client: client.to_string(),
            _permit: None,
        };
        let permit = semaphore
            .acquire_owned()
            .await
            .map_err(|e| ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "busy", e.to_string()))?;
        turn._permit = Some(permit);
        Ok(turn)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn one_client_waits_for_its_own_turn_and_another_does_not() {
        let turns = UploadTurns::default();
        let first = turns.enter("token a").await.unwrap();
        // The same client's next upload waits; another client's goes in at once.
        let second = turns.enter("token a");
        tokio::pin!(second);
        assert!(
            futures_poll_once(second.as_mut()).await.is_none(),
            "a client's second upload waits for its first"
        );
        let other = turns.enter("10.0.0.2").await;
        assert!(other.is_ok(), "another client's upload does not wait");
        drop(first);
        assert!(
            second.await.is_ok(),
            "the turn passes on when the first is done"
        );
    }

    #[tokio::test]
    async fn a_client_with_a_full_queue_is_refused_and_forgotten_when_done() {
        let turns = UploadTurns::default();
        let running = turns.enter("x").await.unwrap();
        let mut waiting = Vec::new();
        for _ in 0..UPLOADS_WAITING_PER_CLIENT {
            let mut f = Box::pin(turns.enter("x"));
            assert!(futures_poll_once(f.as_mut()).await.is_none());
            waiting.push(f);
        }
        let refused = turns.enter("x").await.err().expect("refused");
        assert_eq!(refused.status, 429);
        drop(waiting);
        drop(running);
        assert!(
            turns.clients.lock().is_empty(),
            "nothing is kept for a client that is done"
        );
    }

    /// Polls `f` once: its output if it is ready, `None` if it would wait.
    async fn futures_poll_once<F: std::future::Future + Unpin>(f: F) -> Option<F::Output> {
        let mut f = f;
        std::future::poll_fn(|cx| {
            std::task::Poll::Ready(match std::pin::Pin::new(&mut f).poll(cx) {
                std::task::Poll::Ready(v) => Some(v),
                std::task::Poll::Pending => None,
            })
        })
        .await
    }
}
