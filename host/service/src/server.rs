//! The accept loop of `skillhost serve`: HTTP/1.1 over TCP or TLS, with a header read
//! timeout (a connection that sends no complete request head within it — at first or
//! between keep-alive requests — is closed), a TLS handshake timeout, and a cap on
//! open connections: at the cap, a new connection closes the oldest one that has no
//! request under way (half-open ones first), or is itself closed when every
//! connection is busy. So idle connections cannot keep `/health` from answering. One
//! client address may hold at most [`ServeOptions::max_connections_per_client`] of
//! them (at its own cap, a new connection of that client closes its oldest idle one,
//! or is closed), so one client cannot keep every slot busy. A refused request (401,
//! 403) holds its connection at most a second ([`crate::auth::access`]).

use crate::jsonerr::ParseErrorsAsJson;
use axum::Router;
use axum::body::Body;
use axum::extract::ConnectInfo;
use axum::http::Request;
use busy::Guarded;
use hyper::body::Incoming;
use hyper_util::rt::{TokioIo, TokioTimer};
use parking_lot::Mutex;
use std::collections::BTreeMap;
use std::convert::Infallible;
use std::future::Future;
use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;
use tokio::io::{AsyncRead, AsyncWrite};
use tokio::net::TcpListener;
use tokio::sync::Notify;

/// Open connections allowed unless configured otherwise.
pub const DEFAULT_MAX_CONNECTIONS: usize = 512;
/// Open connections one client address may have unless configured otherwise.
pub const DEFAULT_MAX_CONNECTIONS_PER_CLIENT: usize = 64;
/// Header read timeout unless configured otherwise. Browsers keep connections open
/// ahead of need; one the host closes just as the browser sends its first request on
/// it fails without a retry (browsers retry only on connections that served before),
/// and the console's fetch says "Failed to fetch". The longer the timeout, the rarer
/// that is (10 s made it happen in the console's tests); the console also tries a
/// failed read once more.
pub const DEFAULT_HEADER_TIMEOUT: Duration = Duration::from_secs(30);

/// How connections are served.
#[derive(Clone)]
pub struct ServeOptions {
    /// A request head must arrive within this (also between keep-alive requests); the
    /// TLS handshake too.
    pub header_timeout: Duration,
    /// Open connections at most.
    pub max_connections: usize,
    /// Open connections from one client (IP) address at most.
    pub max_connections_per_client: usize,
    /// Serve TLS with this configuration.
    pub tls: Option<Arc<tokio_rustls::rustls::ServerConfig>>,
}

impl Default for ServeOptions {
    fn default() -> Self {
        ServeOptions {
            header_timeout: DEFAULT_HEADER_TIMEOUT,
            max_connections: DEFAULT_MAX_CONNECTIONS,
            max_connections_per_client: DEFAULT_MAX_CONNECTIONS_PER_CLIENT,
            tls: None,
        }
    }
}

/// One open connection.
struct Slot {
    /// The client's address.
    ip: IpAddr,
    /// Requests (and response bodies) under way.
    busy: AtomicUsize,
    /// Whether it has sent a request.
    served: AtomicBool,
    /// Told to close.
    close: Notify,
}

/// The open connections, oldest first.
struct Connections {
    max: usize,
    per_client: usize,
    open: Mutex<(u64, BTreeMap<u64, Arc<Slot>>)>,
}

/// Removes its connection from the open ones when dropped.
struct Admitted {
    id: u64,
    slot: Arc<Slot>,
    all: Arc<Connections>,
}

impl Drop for Admitted {
    fn drop(&mut self) {
        let mut open = self.all.open.lock();
        open.1.remove(&self.id);
    }
}

impl Connections {
    /// Admits a new connection from `ip`: at the client's own cap it closes that
    /// client's oldest idle connection, at the overall cap the oldest idle one of any
    /// client (never-used ones first); `None` when there is none to close.
    fn admit(self: &Arc<Self>, ip: IpAddr) -> Option<Admitted> {
        let mut open = self.open.lock();
        let idle = |s: &Slot, served: bool| {
            s.busy.load(Ordering::Relaxed) == 0 && s.served.load(Ordering::Relaxed) == served
        };
        let victim = |open: &BTreeMap<u64, Arc<Slot>>, own: bool| {
            let candidates = || open.iter().filter(move |(_, s)| !own || s.ip == ip);
            candidates()
                .find(|(_, s)| idle(s, false))
                .or_else(|| candidates().find(|(_, s)| idle(s, true)))
                .map(|(id, _)| *id)
        };
        let mine = open.1.values().filter(|s| s.ip == ip).count();
        let close = if mine >= self.per_client {
            Some(victim(&open.1, true)?)
        } else if open.1.len() >= self.max {
            Some(victim(&open.1, false)?)
        } else {
            None
        };
        if let Some(s) = close.and_then(|id| open.1.remove(&id)) {
            s.close.notify_one();
        }
        open.0 += 1;
        let id = open.0;
        let slot = Arc::new(Slot {
            ip,
            busy: AtomicUsize::new(0),
            served: AtomicBool::new(false),
            close: Notify::new(),
        });
        open.1.insert(id, slot.clone());
        Some(Admitted {
            id,
            slot,
            all: self.clone(),
        })
    }
}

/// A response body that keeps its connection counted busy until it is dropped
/// (an event stream stays busy while it streams).
mod busy {
    use axum::body::{Body, Bytes};
    use http_body::{Frame, SizeHint};
    use std::pin::Pin;
    use std::sync::Arc;
    use std::sync::atomic::Ordering;
    use std::task::{Context, Poll};

    /// One request (or its response body) under way on a connection: counts the
    /// connection busy from [`Busy::new`] until it is dropped, so the connection cap
    /// never closes it for an idle one.
    pub(super) struct Busy(pub(super) Arc<super::Slot>);

    impl Busy {
        /// Counts `slot` busy (and as having served a request).
        pub(super) fn new(slot: Arc<super::Slot>) -> Busy {
            slot.busy.fetch_add(1, Ordering::Relaxed);
            slot.served.store(true, Ordering::Relaxed);
            Busy(slot)
        }
    }

    impl Drop for Busy {
        fn drop(&mut self) {
            self.0.busy.fetch_sub(1, Ordering::Relaxed);
        }
    }

    /// A response body with the [`Busy`] of its request: the connection stays counted
    /// busy until the body is sent (or dropped) — an event stream as long as it streams.
    pub(super) struct Guarded {
        /// The response body itself; every frame is passed through.
        pub(super) inner: Body,
        /// Dropped with the body.
        pub(super) _busy: Busy,
    }

    impl http_body::Body for Guarded {
        type Data = Bytes;
        type Error = axum::Error;

        fn poll_frame(
            mut self: Pin<&mut Self>,
            cx: &mut Context<'_>,
        ) -> Poll<Option<Result<Frame<Bytes>, axum::Error>>> {
            Pin::new(&mut self.inner).poll_frame(cx)
        }

        fn is_end_stream(&self) -> bool {
            self.inner.is_end_stream()
        }

        fn size_hint(&self) -> SizeHint {
            self.inner.size_hint()
        }
    }
}

/// Serves `app` on `listener` until `shutdown` completes.
pub async fn serve(
    listener: TcpListener,
    app: Router,
    options: ServeOptions,
    shutdown: impl Future<Output = ()>,
) -> std::io::Result<()> {
    let all = Arc::new(Connections {
        max: options.max_connections.max(1),
        per_client: options.max_connections_per_client.max(1),
        open: Mutex::default(),
    });
    let tls = options.tls.clone().map(tokio_rustls::TlsAcceptor::from);
    tokio::pin!(shutdown);
    loop {
        let (stream, peer) = tokio::select! {
            () = &mut shutdown => return Ok(()),
            accepted = listener.accept() => match accepted {
                Ok(a) => a,
                // Out of file descriptors and the like: wait a moment, go on.
                Err(_) => {
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
        };
        // Every connection busy: this one is closed at once.
        let Some(admitted) = all.admit(peer.ip()) else {
            drop(stream);
            continue;
        };
        let _ = stream.set_nodelay(true);
        let (app, tls, timeout) = (app.clone(), tls.clone(), options.header_timeout);
        tokio::spawn(async move {
            let slot = admitted.slot.clone();
            let guard = admitted.slot.clone();
            let close = guard.close.notified();
            tokio::pin!(close);
            // Registered before anything can tell it to close.
            close.as_mut().enable();
            let served = async {
                match tls {
                    None => connection(stream, peer, app, slot, timeout).await,
                    Some(acceptor) => {
                        let Ok(Ok(stream)) =
                            tokio::time::timeout(timeout, acceptor.accept(stream)).await
                        else {
                            return;
                        };
                        connection(stream, peer, app, slot, timeout).await
                    }
                }
            };
            tokio::select! {
                () = served => {}
                () = close.as_mut() => {}
            }
            drop(admitted);
        });
    }
}

/// Serves one connection (its stream plain or TLS) until it closes.
async fn connection<IO>(io: IO, peer: SocketAddr, app: Router, slot: Arc<Slot>, timeout: Duration)
where
    IO: AsyncRead + AsyncWrite + Unpin + Send + 'static,
{
    let service = hyper::service::service_fn(move |mut req: Request<Incoming>| {
        req.extensions_mut().insert(ConnectInfo(peer));
        let busy = busy::Busy::new(slot.clone());
        let mut app = app.clone();
        async move {
            let response = tower::Service::call(&mut app, req.map(Body::new))
                .await
                .unwrap_or_else(|e: Infallible| match e {});
            Ok::<_, Infallible>(response.map(|inner| Body::new(Guarded { inner, _busy: busy })))
        }
    });
    let _ = hyper::server::conn::http1::Builder::new()
        .timer(TokioTimer::new())
        .header_read_timeout(timeout)
        .keep_alive(true)
        .serve_connection(TokioIo::new(ParseErrorsAsJson::new(io)), service)
        .await;
}
