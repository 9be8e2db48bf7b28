//! The per-execution sandbox: time and memory budgets, captured and capped output, and
//! a WASI context with nothing in it (no files, network, environment or arguments;
//! fixed clocks and seeded randomness so runs are reproducible).

use parking_lot::Mutex;
use std::sync::Arc;
use std::time::Duration;
use wasmtime_wasi::p2::{OutputStream, Pollable, StreamResult};
use wasmtime_wasi::{WasiCtx, WasiCtxBuilder};

/// Budgets every execution runs under. Each one is checked by the host, whatever the
/// guest does: exceeding one stops the call with an [`Abort`](crate::Abort) naming it,
/// and the call's world-model writes are discarded.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Wall-clock budget of one exported call (including time spent in primitives and
    /// in the host; a guest sleep returns at the deadline).
    pub call_time: Duration,
    /// Memory an instance may use in all: every linear memory and table it declares or
    /// grows, added up [bytes].
    pub memory: usize,
    /// Bytes of stdout + stderr kept per execution; the rest is counted and dropped.
    pub output: usize,
    /// Bytes of `log` messages kept per execution.
    pub log: usize,
    /// Longest single log line kept [bytes]; longer ones are cut.
    pub log_line: usize,
    /// Most bytes a guest may pass to the host in one import call.
    pub hostcall_data: usize,
    /// Primitive calls (arm, gripper, base, perception) per execution.
    pub primitive_calls: usize,
    /// Host calls per execution — world-model reads and writes, gripper status, robot
    /// facts, refused calls and primitives alike (not `log`, bounded by
    /// [`Limits::log`]): a guest that spins on cheap calls is stopped like one that
    /// spins on primitives.
    pub host_calls: usize,
    /// Calls one execution's trace keeps (when traces are recorded); later ones are
    /// counted in the trace's truncation marker, not kept.
    pub trace_events: usize,
    /// Bytes (as JSON) one execution's trace keeps; see [`Limits::trace_events`].
    pub trace_bytes: usize,
    /// World-model changes one exported call may record.
    pub changes: usize,
    /// Entities one execution may add to the world model.
    pub new_entities: usize,
    /// Entities the world model may hold after a commit.
    pub world_entities: usize,
    /// Bytes one entity may hold (its id, kind and attributes, texts counted exactly):
    /// a write that would make one bigger is stopped.
    pub entity_bytes: usize,
    /// Bytes the whole world model may hold ([`Limits::entity_bytes`] summed): a write
    /// that would make it bigger is stopped.
    pub world_bytes: usize,
    /// Longest text a guest may hand the host: an id, a kind, an attribute's name or
    /// text value, a report string [bytes].
    pub text: usize,
    /// Bytes of a call's result (summary, values, failures) kept; longer texts are cut
    /// and extra items dropped, with a note.
    pub report: usize,
    /// Largest single function body of a component's core code, checked before
    /// compiling [bytes]: a compile bomb is refused in microseconds, not minutes.
    pub function_body: usize,
    /// Components compiled or described at once; further loads wait their turn.
    pub concurrent_loads: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            call_time: Duration::from_secs(5),
            memory: 64 << 20,
            output: 64 << 10,
            log: 64 << 10,
            log_line: 4 << 10,
            hostcall_data: 4 << 20,
            primitive_calls: 10_000,
            host_calls: 100_000,
            trace_events: 10_000,
            trace_bytes: 2 << 20,
            changes: 10_000,
            new_entities: 1_000,
            world_entities: 50_000,
            entity_bytes: 1 << 20,
            world_bytes: 64 << 20,
            text: 64 << 10,
            report: 64 << 10,
            function_body: 1 << 20,
            concurrent_loads: 2,
        }
    }
}

/// Bytes one table element is counted as (a function reference and its metadata).
const TABLE_ELEMENT_BYTES: usize = 16;

/// Enforces the memory budget over every memory and table of one store, and
/// remembers whether it had to.
#[derive(Debug)]
pub(crate) struct Limiter {
    /// The budget [bytes].
    pub memory: usize,
    /// Bytes reserved so far by every memory and table.
    pub used: usize,
    /// The total a refused growth asked for, if one was refused.
    pub refused: Option<usize>,
}

impl Limiter {
    /// A limiter with a budget of `memory` bytes, nothing used yet.
    pub fn new(memory: usize) -> Limiter {
        Limiter {
            memory,
            used: 0,
            refused: None,
        }
    }

    /// Accounts for one memory or table growing from `current` to `desired` bytes.
    fn grow(&mut self, current: usize, desired: usize) -> wasmtime::Result<bool> {
        let total = self.used.saturating_sub(current).saturating_add(desired);
        if total > self.memory {
            self.refused = Some(total);
            // Trap rather than fail the grow: a Rust guest would abort anyway, and a
            // trap carries our reason.
            return Err(wasmtime::Error::new(MemoryRefused {
                desired: total,
                limit: self.memory,
            }));
        }
        self.used = total;
        Ok(true)
    }
}

/// The error a refused memory growth traps with.
#[derive(Debug, thiserror::Error)]
#[error("memory limit exceeded: growth to {desired} bytes in all refused (limit {limit} bytes)")]
pub(crate) struct MemoryRefused {
    pub desired: usize,
    pub limit: usize,
}

impl wasmtime::ResourceLimiter for Limiter {
    fn memory_growing(
        &mut self,
        current: usize,
        desired: usize,
        _max: Option<usize>,
    ) -> wasmtime::Result<bool> {
        self.grow(current, desired)
    }

    fn table_growing(
        &mut self,
        current: usize,
        desired: usize,
        _max: Option<usize>,
    ) -> wasmtime::Result<bool> {
        self.grow(
            current.saturating_mul(TABLE_ELEMENT_BYTES),
            desired.saturating_mul(TABLE_ELEMENT_BYTES),
        )
    }

    // Counts, not bytes: the memory budget above bounds what they hold. A Rust
    // component has a handful of core instances; a Python one (componentize-py: the
    // interpreter, libc and their adapters linked at run time) about 20.
    fn instances(&self) -> usize {
        64
    }
    fn tables(&self) -> usize {
        64
    }
    fn memories(&self) -> usize {
        16
    }
}

/// Output captured from a guest's stdout and stderr (shared by both streams).
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Captured {
    /// The bytes kept, in order.
    pub bytes: Vec<u8>,
    /// Bytes written beyond the cap and dropped.
    pub dropped: u64,
}

impl Captured {
    /// The kept output as text (lossy).
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.bytes).into_owned()
    }
}

/// A stdout/stderr stream that keeps up to `cap` bytes and never blocks or traps the
/// guest (wasmtime's `MemoryOutputPipe` traps when full).
#[derive(Clone)]
pub(crate) struct CappedPipe {
    pub inner: Arc<Mutex<Captured>>,
    pub cap: usize,
}

impl CappedPipe {
    fn push(&self, bytes: &[u8]) {
        let mut c = self.inner.lock();
        let room = self.cap.saturating_sub(c.bytes.len());
        let keep = room.min(bytes.len());
        c.bytes.extend_from_slice(&bytes[..keep]);
        c.dropped += (bytes.len() - keep) as u64;
    }
}

#[wasmtime_wasi::async_trait]
impl Pollable for CappedPipe {
    async fn ready(&mut self) {}
}

impl OutputStream for CappedPipe {
    fn write(&mut self, bytes: bytes::Bytes) -> StreamResult<()> {
        self.push(&bytes);
        Ok(())
    }
    fn flush(&mut self) -> StreamResult<()> {
        Ok(())
    }
    fn check_write(&mut self) -> StreamResult<usize> {
        Ok(64 << 10)
    }
}

impl wasmtime_wasi::cli::IsTerminal for CappedPipe {
    fn is_terminal(&self) -> bool {
        false
    }
}

impl wasmtime_wasi::cli::StdoutStream for CappedPipe {
    fn p2_stream(&self) -> Box<dyn OutputStream> {
        Box::new(self.clone())
    }
    fn async_stream(&self) -> Box<dyn tokio::io::AsyncWrite + Send + Sync> {
        Box::new(self.clone())
    }
}

impl tokio::io::AsyncWrite for CappedPipe {
    fn poll_write(
        self: std::pin::Pin<&mut Self>,
        _cx: &mut std::task::Context<'_>,
        buf: &[u8],
    ) -> std::task::Poll<std::io::Result<usize>> {
        self.push(buf);
        std::task::Poll::Ready(Ok(buf.len()))
    }
    fn poll_flush(
        self: std::pin::Pin<&mut Self>,
        _cx: &mut std::task::Context<'_>,
    ) -> std::task::Poll<std::io::Result<()>> {
        std::task::Poll::Ready(Ok(()))
    }
    fn poll_shutdown(
        self: std::pin::Pin<&mut Self>,
        _cx: &mut std::task::Context<'_>,
    ) -> std::task::Poll<std::io::Result<()>> {
        std::task::Poll::Ready(Ok(()))
    }
}

/// A clock that always reads the same instant: guests get no timing side channel and
/// runs stay reproducible.
struct FixedClock;

impl wasmtime_wasi::HostWallClock for FixedClock {
    fn resolution(&self) -> Duration {
        Duration::from_secs(1)
    }
    fn now(&self) -> Duration {
        Duration::ZERO
    }
}

impl wasmtime_wasi::HostMonotonicClock for FixedClock {
    fn resolution(&self) -> u64 {
        1_000_000_000
    }
    fn now(&self) -> u64 {
        0
    }
}

/// The WASI context of one execution: nothing but the captured output.
pub(crate) fn wasi_ctx(pipe: &CappedPipe) -> WasiCtx {
    WasiCtxBuilder::new()
        .stdout(pipe.clone())
        .stderr(pipe.clone())
        .wall_clock(FixedClock)
        .monotonic_clock(FixedClock)
        .secure_random(wasmtime_wasi::Deterministic::new(vec![
            0x5a, 0x17, 0xc3, 0x88,
        ]))
        .insecure_random(wasmtime_wasi::Deterministic::new(vec![
            0x11, 0x2f, 0x9e, 0x41,
        ]))
        .insecure_random_seed(0x5eed)
        .allow_tcp(false)
        .allow_udp(false)
        .allow_ip_name_lookup(false)
        .build()
}

#[cfg(test)]
mod tests {
    use super::*;
    use wasmtime::ResourceLimiter as _;

    #[test]
    fn the_memory_budget_covers_every_memory_and_table_together() {
        let mut l = Limiter::new(64 << 20);
        // Two memories of 40 MiB each: each alone fits, together they do not.
        assert!(l.memory_growing(0, 40 << 20, None).unwrap());
        let e = l.memory_growing(0, 40 << 20, None).unwrap_err();
        assert!(e.to_string().contains("83886080 bytes in all"), "{e}");
        assert_eq!(l.refused, Some(80 << 20));
        // Growing the first one within the budget still works: its own size counts once.
        assert!(l.memory_growing(40 << 20, 60 << 20, None).unwrap());
        // Tables count too (16 bytes an element).
        let e = l.table_growing(0, 1 << 20, None).unwrap_err();
        assert!(e.to_string().contains("refused"), "{e}");
        assert!(l.table_growing(0, 1000, None).unwrap());
        assert_eq!(l.used, (60 << 20) + 16_000);
    }
}
