//! The audit log: every state-changing request — who (token name or
//! `anonymous-loopback`), what (method, path, skill and version or run), the answer's
//! status — kept in the state database with `--state`, else in memory (the newest
//! [`AuditOptions::keep`] records). `GET /audit` (admin only) reads it.

use serde::Serialize;
use skillhost_state::{AuditRow, StateDb};
use std::collections::VecDeque;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// Records kept unless configured otherwise.
pub const DEFAULT_AUDIT_KEEP: usize = 100_000;

/// What a request changed, when its path does not say (a response extension the
/// handlers set: `versioned 2.0.0`, `run 5`).
#[derive(Debug, Clone)]
pub struct Subject(pub String);

/// One audited request.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AuditRecord {
    /// Its sequence number.
    pub seq: u64,
    /// When [Unix seconds].
    pub at: u64,
    /// The token's name, `anonymous-loopback`, or `unauthenticated` (refused).
    pub who: String,
    /// The caller's role, if it had a token.
    pub role: Option<String>,
    /// The HTTP method.
    pub method: String,
    /// The path with its query.
    pub path: String,
    /// The skill and version, or the run, it was about.
    pub subject: Option<String>,
    /// The answer's status.
    pub status: u16,
}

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

/// The audit log of a host.
pub struct Audit {
    memory: Mutex<VecDeque<AuditRecord>>,
    state: Option<Arc<StateDb>>,
    next: AtomicU64,
    options: AuditOptions,
    /// Records the database failed to keep.
    unlogged: AtomicU64,
}

/// Now [Unix seconds].
pub(crate) fn now() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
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

impl Audit {
    /// An audit log in `state` (if any) or in memory.
    pub fn new(state: Option<Arc<StateDb>>, options: AuditOptions) -> Audit {
        Audit {
            memory: Mutex::default(),
            state,
            next: AtomicU64::new(1),
            options,
            unlogged: AtomicU64::new(0),
        }
    }

    /// Keeps `r` (its `seq` is assigned here).
    pub fn record(&self, mut r: AuditRecord) {
        if let Some(state) = &self.state {
            let row = AuditRow {
                seq: 0,
                at: r.at,
                who: r.who,
                role: r.role,
                method: r.method,
                path: r.path,
                subject: r.subject,
                status: r.status,
            };
            match state.append_audit(&row) {
                Ok(seq) => {
                    // Pruned now and then, not at every write.
                    if seq % 256 == 0 {
                        let _ = state.prune_audit(self.options.keep as u64);
                    }
                }
                Err(_) => {
                    self.unlogged.fetch_add(1, Ordering::Relaxed);
                }
            }
            return;
        }
        r.seq = self.next.fetch_add(1, Ordering::Relaxed);
        let mut m = self.memory.lock().unwrap_or_else(|p| p.into_inner());
        m.push_back(r);
        while m.len() > self.options.keep {
            m.pop_front();
        }
    }

    /// Records after `after`, oldest first, at most `limit`.
    pub fn list(
        &self,
        after: u64,
        limit: usize,
    ) -> Result<Vec<AuditRecord>, skillhost_state::StateError> {
        if let Some(state) = &self.state {
            return Ok(state
                .audit(after, limit)?
                .into_iter()
                .map(|r| AuditRecord {
                    seq: r.seq,
                    at: r.at,
                    who: r.who,
                    role: r.role,
                    method: r.method,
                    path: r.path,
                    subject: r.subject,
                    status: r.status,
                })
                .collect());
        }
        let m = self.memory.lock().unwrap_or_else(|p| p.into_inner());
        Ok(m.iter()
            .filter(|r| r.seq > after)
            .take(limit)
            .cloned()
            .collect())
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
}
