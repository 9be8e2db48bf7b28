//! A counting semaphore for loads: compiling and describing components is the host's
//! most expensive work, so only a few run at once and the rest wait their turn (for a
//! bounded time) instead of each holding a thread and memory.

use crate::error::LoadError;
use parking_lot::{Condvar, Mutex};
use std::time::{Duration, Instant};

/// How long a load waits for a slot before it is refused as busy.
const WAIT: Duration = Duration::from_secs(30);

/// Load slots.
#[derive(Debug)]
pub(crate) struct LoadSlots {
    free: Mutex<usize>,
    freed: Condvar,
}

/// A held slot, given back on drop.
pub(crate) struct Slot<'s>(&'s LoadSlots);

impl LoadSlots {
    /// `n` slots (at least one).
    pub fn new(n: usize) -> LoadSlots {
        LoadSlots {
            free: Mutex::new(n.max(1)),
            freed: Condvar::new(),
        }
    }

    /// Waits for a free slot, at most [`WAIT`].
    pub fn acquire(&self) -> Result<Slot<'_>, LoadError> {
        let start = Instant::now();
        let mut free = self.free.lock();
        while *free == 0 {
            let left = WAIT.saturating_sub(start.elapsed());
            if left.is_zero() {
                return Err(LoadError::Busy {
                    waited_ms: start.elapsed().as_millis() as u64,
                });
            }
            self.freed.wait_for(&mut free, left);
        }
        *free -= 1;
        Ok(Slot(self))
    }
}

impl Drop for Slot<'_> {
    fn drop(&mut self) {
        *self.0.free.lock() += 1;
        self.0.freed.notify_one();
    }
}
