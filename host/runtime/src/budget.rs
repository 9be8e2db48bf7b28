//! The time budget and cancellation of one execution, enforced wherever the guest is:
//! in its own code (the epoch callback, every tick), at every host import it calls,
//! and in WASI sleeps (which return at the deadline instead of blocking the thread).

use crate::host::HostState;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};
use wasmtime::component::{Resource, ResourceTable};
use wasmtime::{StoreContextMut, UpdateDeadline};
use wasmtime_wasi::p2::{DynPollable, Pollable, subscribe};

/// A flag an operator sets to stop an execution; the guest is stopped at the next
/// epoch tick or host call, whatever it is doing.
#[derive(Debug, Clone, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// A flag that is not set.
    pub fn new() -> Cancel {
        Cancel::default()
    }
    /// A flag shared with `flag`: setting either stops the execution.
    pub fn from_flag(flag: Arc<AtomicBool>) -> Cancel {
        Cancel(flag)
    }
    /// Asks the execution to stop.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
    /// Whether it was asked to stop.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Why the host stopped a guest from the host side: carried as the trap's error and
/// turned into an [`crate::Abort`] by the classifier.
#[derive(Debug, Clone, PartialEq, thiserror::Error, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HostStop {
    /// The call's wall-clock deadline passed.
    #[error("time budget exceeded")]
    TimeBudget,
    /// The execution was cancelled.
    #[error("cancelled")]
    Cancelled,
    /// A per-execution limit was reached.
    #[error("{0}")]
    Limit(String),
    /// A hold condition broke during a primitive call.
    #[error("hold condition failed: {condition}: {reason}")]
    Hold {
        /// The bound condition.
        condition: String,
        /// Why it does not hold.
        reason: String,
        /// The call after which it was found broken.
        after: String,
    },
    /// A replayed component called something other than its trace has
    /// ([`crate::trace`]).
    #[error("replay diverged from the trace")]
    Diverged,
}

/// The host's coarse clock: the epoch thread's ticks (one every [`crate::exec::TICK`]),
/// read with one atomic load, so checking a deadline at every host call costs nothing
/// next to the call (`Instant::now` can be a system call in a VM).
#[derive(Debug, Clone, Default)]
pub(crate) struct Ticks(Arc<AtomicU64>);

impl Ticks {
    /// Ticks so far.
    pub fn now(&self) -> u64 {
        self.0.load(Ordering::Relaxed)
    }
    /// One more tick (the epoch thread).
    pub fn advance(&self) {
        self.0.fetch_add(1, Ordering::Relaxed);
    }
}

/// The deadline of the exported call in progress and the execution's cancel flag.
#[derive(Debug, Clone)]
pub(crate) struct Budget {
    /// The tick at which the call in progress must have returned.
    pub deadline: u64,
    /// The clock the deadline is on.
    pub clock: Ticks,
    /// The execution's cancel flag.
    pub cancel: Cancel,
}

impl Budget {
    /// A budget with `cancel` on `clock`; its deadline is set when a call starts.
    pub fn new(clock: Ticks, cancel: Cancel) -> Budget {
        Budget {
            deadline: 0,
            clock,
            cancel,
        }
    }

    /// `Err` when the guest must stop now.
    pub fn check(&self) -> Result<(), HostStop> {
        if self.cancel.is_cancelled() {
            Err(HostStop::Cancelled)
        } else if self.clock.now() >= self.deadline {
            Err(HostStop::TimeBudget)
        } else {
            Ok(())
        }
    }
}

/// The epoch callback: every tick, stop the guest if its deadline passed or it was
/// cancelled, else let it run one more tick.
pub(crate) fn on_tick(cx: StoreContextMut<'_, HostState>) -> wasmtime::Result<UpdateDeadline> {
    cx.data().budget.check()?;
    Ok(UpdateDeadline::Continue(1))
}

/// How often a sleeping guest looks at its cancel flag.
const SLEEP_SLICE: Duration = Duration::from_millis(10);

/// A guest's `subscribe-duration`/`subscribe-instant`: ready after `duration` or at
/// the call's deadline or cancellation, whichever comes first.
struct Sleep {
    until: Instant,
    budget: Budget,
}

#[wasmtime_wasi::async_trait]
impl Pollable for Sleep {
    async fn ready(&mut self) {
        loop {
            let now = Instant::now();
            if now >= self.until || self.budget.check().is_err() {
                return;
            }
            tokio::time::sleep((self.until - now).min(SLEEP_SLICE)).await;
        }
    }
}

/// A pollable for a guest sleep of `nanos`, capped by the budget.
pub(crate) fn sleep(
    table: &mut ResourceTable,
    budget: &Budget,
    nanos: u64,
) -> wasmtime::Result<Resource<DynPollable>> {
    // Past the budget anyway: a sleep "for ever" ends at the deadline.
    let nanos = nanos.min(u64::from(u32::MAX) * 1_000);
    let sleep = table.push(Sleep {
        until: Instant::now() + Duration::from_nanos(nanos),
        budget: budget.clone(),
    })?;
    subscribe(table, sleep)
}

/// The WASI monotonic-clock interface our sleeps replace, at the version wasmtime-wasi
/// links (guests built against any 0.2.x resolve to it).
pub(crate) const MONOTONIC_CLOCK: &str = "wasi:clocks/monotonic-clock@0.2.12";

/// Replaces wasmtime-wasi's `subscribe-duration` and `subscribe-instant` (which block
/// the thread for as long as the guest asks, up to forever) with budget-capped sleeps.
/// The sandbox's monotonic clock reads 0 forever, so an instant is a duration from now.
pub(crate) fn link_sleeps(
    linker: &mut wasmtime::component::Linker<HostState>,
) -> wasmtime::Result<()> {
    linker.allow_shadowing(true);
    let mut clock = linker.instance(MONOTONIC_CLOCK)?;
    for name in ["subscribe-duration", "subscribe-instant"] {
        clock.func_wrap(
            name,
            |mut cx: StoreContextMut<'_, HostState>, (nanos,): (u64,)| {
                let state = cx.data_mut();
                let budget = state.budget.clone();
                Ok((sleep(state.table(), &budget, nanos)?,))
            },
        )?;
    }
    linker.allow_shadowing(false);
    Ok(())
}
