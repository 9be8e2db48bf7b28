//! The audit log: every state-changing request (every method but `GET`, `HEAD` and
//! `OPTIONS`) — who (token name or `anonymous-loopback`), what (method, path cut to
//! [`MAX_AUDIT_PATH`] bytes, skill and version or run), the answer's status — kept in the
//! state database with `--state`, else in memory (the newest [`AuditOptions::keep`]
//! records). `GET /audit` (admin only) reads it.
//!
//! Refused requests (any 4xx or 5xx answer) are not recorded one by one: per client
//! address and caller the first in a minute is, the others are counted and recorded as
//! one `refused N more` record at that client's next refusal after the minute; the
//! total refused for want of a (known) token is [`Audit::refused_unauthenticated`]
//! (`/health`). Accepted and refused records are kept apart — the newest
//! [`AuditOptions::keep`] of each — so that no flood of refusals, by a stranger or by
//! a caller hiding its own action, pushes accepted changes out of the log. Database
//! writes happen on a writer thread of their own (a bounded queue), never on the async
//! threads.

use crate::events::PRUNE_EVERY;
use parking_lot::{Condvar, Mutex};
use skillhost_state::{AuditRow, StateDb};
use std::collections::{HashMap, VecDeque};
use std::net::IpAddr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, mpsc};
use std::time::Duration;

/// Records kept unless configured otherwise.
pub const DEFAULT_AUDIT_KEEP: usize = 100_000;
/// The longest path (with its query) an audit record keeps [bytes]; longer ones are cut
/// (at a character boundary) and end in `…`.
pub const MAX_AUDIT_PATH: usize = 1024;
/// Records waiting for the database writer at most; beyond, they are counted unlogged.
const WRITER_QUEUE: usize = 4096;
/// The window of refused unauthenticated requests per client [s].
const REFUSED_WINDOW: u64 = 60;
/// Clients whose refusals are tracked at once; beyond, refusals are only counted.
const REFUSED_CLIENTS: usize = 4096;

/// What a request changed, when its path does not say (a response extension the
/// handlers set: `versioned 2.0.0`, `run 5`).
#[derive(Debug, Clone)]
pub struct Subject(pub String);

/// One audited request (the state database's row type: one shape in memory, on disk
/// and in `GET /audit`; its path is cut to [`MAX_AUDIT_PATH`] bytes when recorded).
pub type AuditRecord = AuditRow;

/// How much of the audit log is kept.
#[derive(Debug, Clone, Copy)]
pub struct AuditOptions {
    /// Newest records kept (in the database, or in memory).
    pub keep: usize,
}

impl Default for AuditOptions {
    fn default() -> Self {
        AuditOptions {
            keep: DEFAULT_AUDIT_KEEP,
        }
    }
}

/// Refused requests of one client and caller in its current window.
struct Window {
    /// When it began [Unix seconds].
    start: u64,
    /// Refusals in it not recorded.
    count: u64,
}

/// Records written by the database writer, and how many were handed to it.
#[derive(Default)]
struct Progress {
    sent: u64,
    done: u64,
}

/// The database writer thread's queue.
struct Writer {
    tx: mpsc::SyncSender<AuditRow>,
    progress: Arc<(Mutex<Progress>, Condvar)>,
}

/// The audit log of a host.
pub struct Audit {
    /// Without a state database: (accepted, refused) records, each oldest first.
    memory: Mutex<(VecDeque<AuditRecord>, VecDeque<AuditRecord>)>,
    state: Option<Arc<StateDb>>,
    writer: Option<Writer>,
    next: AtomicU64,
    options: AuditOptions,
    /// Records the database failed to keep (or its writer could not take).
    unlogged: Arc<AtomicU64>,
    /// Requests refused for want of a known token.
    refused_total: AtomicU64,
    refused: Mutex<HashMap<(Option<IpAddr>, String), Window>>,
}

/// Whether a record answers with a refusal (kept apart from accepted changes).
fn is_refusal(r: &AuditRecord) -> bool {
    r.status >= 400
}

/// Now [Unix seconds].
pub(crate) fn now() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// `path` cut to [`MAX_AUDIT_PATH`] bytes (at a character boundary, ending in `…`).
pub(crate) fn cut_path(mut path: String) -> String {
    if path.len() > MAX_AUDIT_PATH {
        let mut end = MAX_AUDIT_PATH - '…'.len_utf8();
        while !path.is_char_boundary(end) {
            end -= 1;
        }
        path.truncate(end);
        path.push('…');
    }
    path
}

/// The skill (and version) a `/skills/{name}[/...]` path names.
pub(crate) fn subject_of_path(path: &str) -> Option<String> {
    let mut parts = path.strip_prefix("/skills/")?.split('/');
    let name = parts.next().filter(|n| !n.is_empty())?;
    match parts.next() {
        Some(v) if !["activate", "rollback", "imports"].contains(&v) => Some(format!("{name} {v}")),
        _ => Some(name.to_string()),
    }
}

/// Starts the thread that writes the records to `state` (and prunes it now and then).
fn writer(state: Arc<StateDb>, keep: usize, unlogged: Arc<AtomicU64>) -> Writer {
    let (tx, rx) = mpsc::sync_channel::<AuditRow>(WRITER_QUEUE);
    let progress: Arc<(Mutex<Progress>, Condvar)> = Arc::default();
    let done = progress.clone();
    // Without a thread every send fails (the receiver is gone): counted unlogged.
    let _ = std::thread::Builder::new()
        .name("skillhost-audit".into())
        .spawn(move || {
            for row in rx {
                match state.append_audit(&row) {
                    // Pruned now and then, not at every write.
                    Ok(seq) if seq % PRUNE_EVERY == 0 => {
                        let _ = state.prune_audit(keep as u64);
                    }
                    Ok(_) => {}
                    Err(_) => {
                        unlogged.fetch_add(1, Ordering::Relaxed);
                    }
                }
                let (m, cv) = &*done;
                m.lock().done += 1;
                cv.notify_all();
            }
        });
    Writer { tx, progress }
}

impl Audit {
    /// An audit log in `state` (if any; written by a thread of its own) or in memory.
    pub fn new(state: Option<Arc<StateDb>>, options: AuditOptions) -> Audit {
        let unlogged = Arc::new(AtomicU64::new(0));
        let writer = state
            .as_ref()
            .map(|s| writer(s.clone(), options.keep, unlogged.clone()));
        Audit {
            memory: Mutex::default(),
            state,
            writer,
            next: AtomicU64::new(1),
            options,
            unlogged,
            refused_total: AtomicU64::new(0),
            refused: Mutex::default(),
        }
    }

    /// Keeps `r` (its `seq` is assigned here; its path is cut to [`MAX_AUDIT_PATH`]).
    /// Never blocks on the database: a record its writer cannot take is counted unlogged.
    pub fn record(&self, mut r: AuditRecord) {
        r.path = cut_path(r.path);
        if let Some(w) = &self.writer {
            // The database assigns the sequence number.
            let row = AuditRow { seq: 0, ..r };
            let (m, _) = &*w.progress;
            let mut p = m.lock();
            match w.tx.try_send(row) {
                Ok(()) => p.sent += 1,
                Err(_) => {
                    self.unlogged.fetch_add(1, Ordering::Relaxed);
                }
            }
            return;
        }
        r.seq = self.next.fetch_add(1, Ordering::Relaxed);
        let mut m = self.memory.lock();
        let log = if is_refusal(&r) { &mut m.1 } else { &mut m.0 };
        log.push_back(r);
        while log.len() > self.options.keep {
            log.pop_front();
        }
    }

    /// Notes a request from `client` refused for want of a (known) token: recorded if it
    /// is the client's first in its window of a minute, else only counted (and the
    /// count recorded as `refused N more` at the client's next refusal after the window).
    pub fn refused(&self, client: Option<IpAddr>, method: &axum::http::Method, path: &str) {
        self.refused_total.fetch_add(1, Ordering::Relaxed);
        let from = client.map_or_else(|| "an unknown address".into(), |ip| ip.to_string());
        self.record_refusal(
            client,
            AuditRecord {
                seq: 0,
                at: now(),
                who: "unauthenticated".into(),
                role: None,
                method: method.to_string(),
                path: path.to_string(),
                subject: Some(format!("client {from}")),
                status: 401,
            },
        );
    }

    /// Keeps refusal `r` of a request from `client` if it is the first of its client
    /// and caller (`r.who`) in their window of a minute; else only counts it, and
    /// records the count as `refused N more` at their next refusal after the window.
    pub fn record_refusal(&self, client: Option<IpAddr>, r: AuditRecord) {
        let now = r.at;
        let key = (client, r.who.clone());
        let summary = {
            let mut map = self.refused.lock();
            match map.get_mut(&key) {
                Some(w) if now < w.start.saturating_add(REFUSED_WINDOW) => {
                    w.count += 1;
                    return;
                }
                Some(w) => {
                    let n = std::mem::replace(
                        w,
                        Window {
                            start: now,
                            count: 0,
                        },
                    );
                    (n.count > 0).then_some(n)
                }
                None => {
                    if map.len() >= REFUSED_CLIENTS {
                        map.retain(|_, w| now < w.start.saturating_add(REFUSED_WINDOW));
                    }
                    if map.len() >= REFUSED_CLIENTS {
                        // Too many clients at once: counted only.
                        return;
                    }
                    map.insert(
                        key,
                        Window {
                            start: now,
                            count: 0,
                        },
                    );
                    None
                }
            }
        };
        if let Some(w) = summary {
            let from = client.map_or_else(|| "an unknown address".into(), |ip| ip.to_string());
            self.record(AuditRecord {
                method: "*".into(),
                path: "*".into(),
                subject: Some(format!(
                    "refused {} more from {} at {from} in the minute from {}",
                    w.count, r.who, w.start
                )),
                ..r.clone()
            });
        }
        self.record(r);
    }

    /// Requests refused for want of a (known) token, recorded or not.
    pub fn refused_unauthenticated(&self) -> u64 {
        self.refused_total.load(Ordering::Relaxed)
    }

    /// Records after `after`, oldest first, at most `limit` — including every record
    /// made before the call (it waits, up to 2 s, for the database writer). Blocking:
    /// call it off the async threads.
    pub fn list(
        &self,
        after: u64,
        limit: usize,
    ) -> Result<Vec<AuditRecord>, skillhost_state::StateError> {
        if let (Some(state), Some(w)) = (&self.state, &self.writer) {
            let (m, cv) = &*w.progress;
            let mut p = m.lock();
            let sent = p.sent;
            cv.wait_while_for(&mut p, |p| p.done < sent, Duration::from_secs(2));
            drop(p);
            return state.audit(after, limit);
        }
        let m = self.memory.lock();
        // Both logs are in `seq` order: merged, oldest first.
        let mut all: Vec<&AuditRecord> = m.0.iter().chain(&m.1).filter(|r| r.seq > after).collect();
        all.sort_by_key(|r| r.seq);
        Ok(all.into_iter().take(limit).cloned().collect())
    }

    /// Records the database failed to keep.
    pub fn unlogged(&self) -> u64 {
        self.unlogged.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(path: &str) -> AuditRecord {
        AuditRecord {
            seq: 0,
            at: 1,
            who: "w".into(),
            role: None,
            method: "POST".into(),
            path: path.into(),
            subject: None,
            status: 200,
        }
    }

    #[test]
    fn the_memory_log_keeps_the_newest_records() {
        let a = Audit::new(None, AuditOptions { keep: 3 });
        for i in 0..5 {
            a.record(rec(&format!("/{i}")));
        }
        let l = a.list(0, 100).unwrap();
        assert_eq!(
            l.iter().map(|r| r.path.as_str()).collect::<Vec<_>>(),
            ["/2", "/3", "/4"]
        );
        assert_eq!(a.list(4, 100).unwrap().len(), 1);
    }

    #[test]
    fn paths_name_their_skill_and_version() {
        assert_eq!(
            subject_of_path("/skills/a/1.0.0").as_deref(),
            Some("a 1.0.0")
        );
        assert_eq!(subject_of_path("/skills/a/activate").as_deref(), Some("a"));
        assert_eq!(subject_of_path("/goals"), None);
    }

    #[test]
    fn long_paths_are_cut_and_refusals_are_counted_per_client() {
        let a = Audit::new(None, AuditOptions { keep: 100 });
        let long = format!("/skills?{}", "é".repeat(40_000));
        a.record(rec(&long));
        let path = &a.list(0, 10).unwrap()[0].path;
        assert!(
            path.len() <= MAX_AUDIT_PATH && path.ends_with('…'),
            "{}",
            path.len()
        );
        let ip = Some(IpAddr::from([10, 0, 0, 1]));
        let other = Some(IpAddr::from([10, 0, 0, 2]));
        for _ in 0..10_000 {
            a.refused(ip, &axum::http::Method::POST, &long);
        }
        a.refused(other, &axum::http::Method::POST, "/goals");
        assert_eq!(a.refused_unauthenticated(), 10_001);
        // One record per client in its minute (plus the first record above).
        let l = a.list(0, 100).unwrap();
        assert_eq!(l.len(), 3, "{l:?}");
        assert_eq!(l[1].subject.as_deref(), Some("client 10.0.0.1"));
        assert!(l[1].path.len() <= MAX_AUDIT_PATH);
        assert_eq!((l[2].path.as_str(), l[2].status), ("/goals", 401));
    }

    #[test]
    fn refusals_never_push_accepted_changes_out_of_the_log() {
        let a = Audit::new(None, AuditOptions { keep: 3 });
        a.record(rec("/skills/a/activate"));
        // A caller refused from many addresses (each its first in its minute), and the
        // same caller refused again and again from one: counted, not recorded.
        for i in 0..50u8 {
            let mut r = rec("/skills/b/unload");
            r.status = 403;
            a.record_refusal(Some(IpAddr::from([10, 0, 0, i])), r);
        }
        for _ in 0..1000 {
            let mut r = rec("/audit");
            r.status = 403;
            a.record_refusal(Some(IpAddr::from([10, 0, 1, 1])), r);
        }
        let l = a.list(0, 100).unwrap();
        assert_eq!(l[0].path, "/skills/a/activate", "{l:?}");
        assert_eq!(l.len(), 1 + 3, "the newest 3 refusals beside it: {l:?}");
    }
}
