//! Rebuilding a bag whose recorder was killed: `bag_recorder --reindex DIR`.
//!
//! A killed recorder leaves an `.mcap` file that ends after its last closed chunk, with no
//! summary and no `metadata.yaml`. [`reindex`] reads every message up to the first unreadable
//! record, writes them (with the same channels, schemas, QoS and times) into a complete file,
//! renames it over the old one and writes `metadata.yaml`, so any rosbag2 reader opens the bag.

use std::path::{Path, PathBuf};

use super::metadata::{BagInfo, OfferedQos};
use super::writer::{BagWriter, TopicId, TopicSpec, WriterOptions};
use crate::{Error, Result};

/// The outcome of [`reindex`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Reindexed {
    /// The new metadata (also written as `metadata.yaml`).
    pub info: BagInfo,
    /// Why reading stopped before the end of a complete file, if it did (a crashed file's
    /// truncated tail).
    pub stopped_at: Option<String>,
}

/// Finds the bag's `.mcap` file: the only one in `dir`.
///
/// # Errors
/// [`ErrorKind::Io`](crate::ErrorKind::Io) when `dir` cannot be listed;
/// [`ErrorKind::Invalid`](crate::ErrorKind::Invalid) when it holds no `.mcap` or several.
pub fn find_mcap(dir: &Path) -> Result<PathBuf> {
    let mut found = Vec::new();
    for e in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let p = e.map_err(|e| Error::io(dir, e))?.path();
        if p.extension().and_then(|x| x.to_str()) == Some("mcap") {
            found.push(p);
        }
    }
    match found.len() {
        1 => Ok(found.remove(0)),
        n => Err(Error::invalid(
            dir.display().to_string(),
            format!("expected one .mcap file in the bag folder, found {n}"),
        )),
    }
}

/// Rewrites the bag in `dir` from the messages its `.mcap` file still holds (see the module
/// docs). Works on complete bags too (it then changes nothing but the chunking).
///
/// # Performance
/// Reads the whole file into memory.
///
/// # Errors
/// `Io` / `Invalid` as [`find_mcap`]; `Mcap` naming the file when it does not even start as an
/// MCAP file; `Yaml` when a channel's QoS metadata is not YAML; `Io` when writing fails (the
/// old file is then left as it was).
pub fn reindex(dir: &Path) -> Result<Reindexed> {
    let src = find_mcap(dir)?;
    let bytes = std::fs::read(&src).map_err(|e| Error::io(&src, e))?;
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(Error::mcap(&src, mcap::McapError::BadMagic));
    }
    let mut stream = mcap::MessageStream::new(&bytes).map_err(|e| Error::mcap(&src, e))?;
    let file_name = src
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("bag_0.mcap")
        .to_owned();
    let tmp = dir.join(format!(".{file_name}.reindex"));
    // A previous reindex that failed half way leaves its temporary file; it is only ever ours.
    if tmp.exists() {
        std::fs::remove_file(&tmp).map_err(|e| Error::io(&tmp, e))?;
    }
    let mut out = BagWriter::create_file(dir, file_name, tmp.clone(), WriterOptions::default())?;
    let mut topics: std::collections::BTreeMap<String, TopicId> = Default::default();
    let mut stopped_at = None;
    for m in &mut stream {
        let m = match m {
            Ok(m) => m,
            Err(e) => {
                stopped_at = Some(e.to_string());
                break;
            }
        };
        let id = match topics.get(&m.channel.topic) {
            Some(id) => *id,
            None => {
                let schema = m.channel.schema.as_ref();
                let type_name = schema.map(|s| s.name.clone()).unwrap_or_default();
                let text = schema
                    .map(|s| String::from_utf8_lossy(&s.data).into_owned())
                    .unwrap_or_default();
                let qos_text = m
                    .channel
                    .metadata
                    .get("offered_qos_profiles")
                    .map(String::as_str)
                    .unwrap_or("");
                let qos: Vec<OfferedQos> = if qos_text.trim().is_empty() {
                    Vec::new()
                } else {
                    serde_saphyr::from_str(qos_text).map_err(|e| {
                        Error::yaml(
                            format!(
                                "{}: channel {} offered_qos_profiles",
                                src.display(),
                                m.channel.topic
                            ),
                            e,
                        )
                    })?
                };
                let spec = TopicSpec {
                    name: m.channel.topic.clone(),
                    type_name,
                    qos,
                };
                // The hash the recorder computed, kept as is (empty in a bag that had none).
                let type_hash = m
                    .channel
                    .metadata
                    .get("topic_type_hash")
                    .cloned()
                    .unwrap_or_default();
                let id = out.add_topic_with_schema(spec, &text, false, type_hash)?;
                topics.insert(m.channel.topic.clone(), id);
                id
            }
        };
        out.write_with_publish_time(id, m.log_time, m.publish_time, &m.data)?;
    }
    let info = out.finish()?;
    Ok(Reindexed { info, stopped_at })
}
