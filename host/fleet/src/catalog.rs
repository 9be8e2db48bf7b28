//! Skills published to the fleet: the bytes in the object store under their SHA-256
//! (content-addressed: the same bytes twice are one object), a summary in the catalog
//! bucket under `SKILL.VERSION`.

use crate::connect::COMPONENTS;
use crate::status::now_ms;
use crate::{Fleet, FleetError};
use serde::{Deserialize, Serialize};
use skillhost_runtime::{Import, ImportPolicy, Runtime};
use std::time::Duration;

/// A published version's summary (bucket `skillhost_catalog`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CatalogEntry {
    /// The skill.
    pub skill: String,
    /// The version.
    pub version: String,
    /// The component's SHA-256 (its object's name).
    pub sha256: String,
    /// Its size [bytes].
    pub size: usize,
    /// The minisign signature published with it, if any.
    pub signature: Option<String>,
    /// The descriptor's summary.
    pub summary: String,
    /// Its parameters, `name: kind`.
    pub parameters: Vec<String>,
    /// The host interfaces it imports.
    pub imports: Vec<String>,
    /// The WIT package version it was built against.
    pub wit: String,
    /// When it was published [ms since the Unix epoch].
    pub published_ms: u64,
}

/// What [`publish`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum Published {
    /// The bytes were new.
    Stored(CatalogEntry),
    /// The same bytes, with the same signature, were published already: nothing
    /// changed.
    Unchanged(CatalogEntry),
}

/// The catalog key of `skill` `version` (`+` is not allowed in keys).
pub fn key(skill: &str, version: &str) -> String {
    format!("{skill}.{}", version.replace('+', "_"))
}

/// Validates `bytes` as a skill (as a host would load it), stores them in the object
/// store and their summary in the catalog. A version published before with other bytes
/// is refused: versions are immutable in the fleet.
pub async fn publish(
    fleet: &Fleet,
    rt: &Runtime,
    bytes: &[u8],
    signature: Option<&str>,
) -> Result<Published, FleetError> {
    let skill = rt
        .load(bytes, &ImportPolicy::default())
        .map_err(|e| FleetError::Invalid(format!("not a loadable skill component: {e}")))?;
    let d = &skill.descriptor().descriptor;
    let entry = CatalogEntry {
        skill: skill.name().to_string(),
        version: skill.version().to_string(),
        sha256: skill.digest().to_string(),
        size: bytes.len(),
        signature: signature.map(str::to_string),
        summary: d.summary.clone(),
        parameters: d
            .parameters
            .iter()
            .map(|p| format!("{}: {}", p.name, p.type_name))
            .collect(),
        imports: skill
            .imports()
            .iter()
            .filter_map(|i| match i {
                Import::Host { interface } => Some(interface.name().to_string()),
                _ => None,
            })
            .collect(),
        wit: skill.wit_version().to_string(),
        published_ms: now_ms(),
    };
    let k = key(&entry.skill, &entry.version);
    if let Some(old) = lookup(fleet, &entry.skill, &entry.version).await? {
        if old.sha256 != entry.sha256 {
            return Err(FleetError::Invalid(format!(
                "{} {} is published already with other bytes (sha256 {}): give the new build a new version",
                entry.skill, entry.version, old.sha256
            )));
        }
        if old.signature == entry.signature || entry.signature.is_none() {
            return Ok(Published::Unchanged(old));
        }
    }
    if fleet.components.info(&entry.sha256).await.is_err() {
        let mut reader: &[u8] = bytes;
        fleet
            .components
            .put(entry.sha256.as_str(), &mut reader)
            .await
            .map_err(|e| FleetError::js(format!("storing {} {}", entry.skill, entry.version), e))?;
    }
    let json = serde_json::to_vec(&entry).expect("serialisable");
    fleet
        .catalog
        .put(&k, json.into())
        .await
        .map_err(|e| FleetError::js(format!("publishing {k}"), e))?;
    Ok(Published::Stored(entry))
}

/// The catalog entry of `skill` `version`, if published.
pub async fn lookup(
    fleet: &Fleet,
    skill: &str,
    version: &str,
) -> Result<Option<CatalogEntry>, FleetError> {
    let k = key(skill, version);
    match fleet.catalog.get(&k).await {
        Ok(Some(v)) => serde_json::from_slice(&v)
            .map(Some)
            .map_err(|e| FleetError::record(format!("catalog entry {k}"), e)),
        Ok(None) => Ok(None),
        Err(e) => Err(FleetError::js(format!("reading catalog entry {k}"), e)),
    }
}

/// Every published version.
pub async fn list(fleet: &Fleet) -> Result<Vec<CatalogEntry>, FleetError> {
    Ok(crate::connect::values(&fleet.catalog, "the catalog")
        .await?
        .into_iter()
        .map(|(_, e)| e)
        .collect())
}

/// How long fetching one component may take before it is given up (the agent tries
/// again at its next heartbeat).
const FETCH_TIMEOUT: Duration = Duration::from_secs(20);

/// The component whose SHA-256 is `sha256`, checked against it.
pub async fn fetch(fleet: &Fleet, sha256: &str) -> Result<Vec<u8>, FleetError> {
    let what = || format!("fetching component {sha256}");
    let bytes = tokio::time::timeout(FETCH_TIMEOUT, read_chunks(fleet, sha256))
        .await
        .map_err(|_| FleetError::js(what(), "timed out"))??;
    let got = skillhost_runtime::cache::digest(&bytes);
    if got != sha256 {
        return Err(FleetError::Invalid(format!(
            "component {sha256} from the object store has SHA-256 {got}: refused"
        )));
    }
    Ok(bytes)
}

/// The object's chunks in order, read by direct gets, which any live replica of the
/// stream answers. Not through the client's object reader: that reads from a consumer
/// it creates on a random node of the stream's — one that may just have died — and
/// panics when the creation fails.
async fn read_chunks(fleet: &Fleet, sha256: &str) -> Result<Vec<u8>, FleetError> {
    let what = || format!("fetching component {sha256}");
    let info = fleet
        .components
        .info(sha256)
        .await
        .map_err(|e| FleetError::js(what(), e))?;
    if info.deleted {
        return Err(FleetError::js(what(), "the object was deleted"));
    }
    let subject = format!("$O.{COMPONENTS}.C.{}", info.nuid);
    let mut bytes = Vec::with_capacity(info.size);
    let mut from = None;
    for _ in 0..info.chunks {
        let chunk = fleet
            .components_stream
            .direct_get_next_for_subject(subject.clone(), from)
            .await
            .map_err(|e| FleetError::js(what(), e))?;
        bytes.extend_from_slice(&chunk.payload);
        from = Some(chunk.sequence + 1);
    }
    if bytes.len() != info.size {
        // A replica behind the one that answered the object's summary.
        return Err(FleetError::js(
            what(),
            format!("read {} of {} bytes", bytes.len(), info.size),
        ));
    }
    Ok(bytes)
}
