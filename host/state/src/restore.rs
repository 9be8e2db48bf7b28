//! Loading a stored world row by row: a row that does not parse or would make the
//! model invalid (a NaN pose, an unknown kind, a relation to a missing entity) is left
//! out and reported — quarantined — and the model starts with the rest.

use skillhost_world::{Entity, Kinds, Relation, WorldModel};

/// A stored row left out of a restored model, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Quarantined {
    /// Which row: `entities row \`BOX-1\``, `relations row on(BOX-1, GHOST)`,
    /// `world-base entity 3`, ...
    pub row: String,
    /// What is wrong with it.
    pub reason: String,
}

impl std::fmt::Display for Quarantined {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.row, self.reason)
    }
}

/// A world model restored from a state directory, with the rows it left out.
#[derive(Debug)]
pub struct RestoredWorld {
    /// The model built from every valid row.
    pub world: WorldModel,
    /// The rows left out, in the order they were read.
    pub quarantined: Vec<Quarantined>,
}

/// One stored world, as read: each part as far as it parsed.
pub(crate) struct RawWorld {
    /// `(kind, parent)`.
    pub kinds: Vec<(String, String)>,
    /// `(row name, the entity or why it did not parse)`.
    pub entities: Vec<(String, Result<Entity, String>)>,
    /// `(row name, relation)`.
    pub relations: Vec<(String, Relation)>,
    /// The revision.
    pub revision: u64,
}

/// Builds the model from every row that fits, quarantining the rest; `source` names
/// the kind rows in reports (entity and relation rows come named).
pub(crate) fn load(raw: RawWorld, source: Source) -> RestoredWorld {
    let mut out = Vec::new();
    let mut quarantine = |row: String, reason: String| out.push(Quarantined { row, reason });
    let mut kinds = Kinds::default();
    // Parents before children, whatever order the rows come in.
    let mut pending = raw.kinds;
    loop {
        let (ready, rest): (Vec<_>, Vec<_>) =
            pending.into_iter().partition(|(_, p)| kinds.contains(p));
        if ready.is_empty() {
            for (k, p) in rest {
                quarantine(
                    format!("{} `{k}`", source.kind),
                    format!("its parent `{p}` is not defined (or is in a cycle)"),
                );
            }
            break;
        }
        for (k, p) in ready {
            if let Err(e) = kinds.define(&k, &p) {
                quarantine(format!("{} `{k}`", source.kind), e.to_string());
            }
        }
        pending = rest;
    }
    let mut world = WorldModel::with_kinds(kinds);
    for (row, entity) in raw.entities {
        let result = entity.and_then(|e| world.insert(e).map_err(|e| e.to_string()));
        if let Err(reason) = result {
            quarantine(row, reason);
        }
    }
    for (row, relation) in raw.relations {
        if let Err(e) = world.relate(relation) {
            quarantine(row, e.to_string());
        }
    }
    world.set_revision(raw.revision);
    RestoredWorld {
        world,
        quarantined: out,
    }
}

/// How rows of one source are named in reports.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Source {
    /// A kind: `kinds row`.
    pub kind: &'static str,
}

/// The database's rows.
pub(crate) const ROWS: Source = Source { kind: "kinds row" };
/// The stored base of the log.
pub(crate) const BASE: Source = Source {
    kind: "world-base kind",
};
