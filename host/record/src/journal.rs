//! World-model commits into a recording: a [`Journal`] that records each commit once the
//! journal before it (the state database, if any) has made it durable.

use crate::writer::Recorder;
use skillhost_world::{Committed, Journal, WorldModel};
use std::sync::Arc;

/// Records every commit after `before` accepted it.
struct Recording {
    before: Option<Arc<dyn Journal>>,
    recorder: Recorder,
}

impl Journal for Recording {
    fn write(&self, tx: &Committed<'_>) -> Result<(), String> {
        if let Some(before) = &self.before {
            // A commit the durable journal refuses does not happen: not recorded.
            before.write(tx)?;
        }
        self.recorder.world_commit(tx.revision, tx.changes);
        Ok(())
    }
}

/// Records `world`'s commits from now on, after whatever journal it has.
pub fn record_commits(world: &mut WorldModel, recorder: Recorder) {
    let before = world.journal();
    world.set_journal(Arc::new(Recording { before, recorder }));
}
