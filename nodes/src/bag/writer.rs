//! The rosbag2 MCAP bag writer: one chunked `.mcap` file plus `metadata.yaml` in a bag folder.
//!
//! # Crash safety
//! Chunks are built in memory and written whole (one `write` each) when they close, so the file
//! on disk always ends at a record boundary. A chunk closes when it holds
//! [`WriterOptions::chunk_bytes`] bytes or [`WriterOptions::chunk_messages`] messages, or when
//! [`BagWriter::flush_due`] finds it older than [`WriterOptions::chunk_interval`]. A process
//! killed without warning (SIGKILL) therefore loses at most the open chunk: the messages of the
//! last `chunk_interval`, and never more than `chunk_messages` messages or `chunk_bytes` bytes
//! (plus whatever the caller had queued and not yet written). The summary, the `rosbag2`
//! Metadata record and `metadata.yaml` are written by [`BagWriter::finish`]; a crashed bag gets
//! them from [`reindex`](super::reindex). The OS's page cache is not synced per chunk: a power
//! loss can lose what the kernel had not written out yet.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use mcap::records::{MessageHeader, Metadata};

use super::metadata::{
    BAG_VERSION, BagInfo, FileInfo, Nanoseconds, OfferedQos, StartingTime, TopicMetadata,
    TopicWithCount, qos_yaml,
};
use super::schema::Definitions;
use crate::ros::names::check_absolute;
use crate::{Error, Result};

/// The ROS distribution the recorder is built for (ros2-client's `kilted` feature).
pub const ROS_DISTRO: &str = "kilted";

/// Bytes of an MCAP Message record besides its data: opcode, length, channel, sequence, times.
const MESSAGE_RECORD_OVERHEAD: u64 = 1 + 8 + 2 + 4 + 8 + 8;

/// When chunks close.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WriterOptions {
    /// A chunk closes once its records reach this many bytes (uncompressed).
    pub chunk_bytes: u64,
    /// A chunk closes once it holds this many messages.
    pub chunk_messages: u64,
    /// [`BagWriter::flush_due`] closes a chunk whose first message is this old.
    pub chunk_interval: Duration,
}

impl Default for WriterOptions {
    /// 1 MiB, 10 000 messages, 1 s: at the node set's rates the interval closes chunks, so a
    /// crash loses about the last second.
    fn default() -> Self {
        WriterOptions {
            chunk_bytes: 1 << 20,
            chunk_messages: 10_000,
            chunk_interval: Duration::from_secs(1),
        }
    }
}

impl WriterOptions {
    /// Checks the bounds are usable.
    ///
    /// # Errors
    /// [`ErrorKind::Invalid`](crate::ErrorKind::Invalid) naming the field that is zero.
    pub fn validate(&self) -> Result<()> {
        if self.chunk_bytes == 0 {
            return Err(Error::invalid("chunk_bytes", "must be at least 1"));
        }
        if self.chunk_messages == 0 {
            return Err(Error::invalid("chunk_messages", "must be at least 1"));
        }
        if self.chunk_interval.is_zero() {
            return Err(Error::invalid("chunk_interval", "must be positive"));
        }
        Ok(())
    }
}

/// A topic to record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicSpec {
    /// Absolute topic name, e.g. `/wam/joint_states`.
    pub name: String,
    /// `pkg/msg/Type`.
    pub type_name: String,
    /// Its publishers' QoS (may be empty when unknown).
    pub qos: Vec<OfferedQos>,
}

/// Index of a topic in a [`BagWriter`], from [`BagWriter::add_topic`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TopicId(pub(crate) usize);

#[derive(Debug)]
struct Topic {
    spec: TopicSpec,
    channel: u16,
    has_header: bool,
    /// RIHS01, or empty when unknown (a reindexed bag that had none).
    type_hash: String,
    count: u64,
}

#[derive(Debug, Default)]
struct OpenChunk {
    messages: u64,
    bytes: u64,
    since: Option<Instant>,
}

/// Writes one rosbag2 bag folder. See the module docs for what a crash loses.
pub struct BagWriter {
    dir: PathBuf,
    file_name: String,
    path: PathBuf,
    mcap: Option<mcap::Writer<File>>,
    options: WriterOptions,
    topics: Vec<Topic>,
    chunk: OpenChunk,
    durable: u64,
    bounds: Option<(u64, u64)>,
    sequence: u32,
}

impl std::fmt::Debug for BagWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BagWriter")
            .field("path", &self.path)
            .field("topics", &self.topics)
            .field("durable", &self.durable)
            .finish_non_exhaustive()
    }
}

/// The storage file name rosbag2 gives the first file of a bag folder: `<folder name>_0.mcap`.
pub fn mcap_file_name(dir: &Path) -> String {
    let stem = dir
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|n| !n.is_empty())
        .unwrap_or("bag");
    format!("{stem}_0.mcap")
}

impl BagWriter {
    /// Creates the bag folder `dir` (it must not exist, or be empty) and its `.mcap` file.
    ///
    /// # Errors
    /// [`ErrorKind::Invalid`](crate::ErrorKind::Invalid) for bad options or a non-empty `dir`;
    /// [`ErrorKind::Io`](crate::ErrorKind::Io) / [`ErrorKind::Mcap`](crate::ErrorKind::Mcap)
    /// naming the path when it cannot be created.
    pub fn create(dir: &Path, options: WriterOptions) -> Result<Self> {
        options.validate()?;
        if dir.exists() {
            let mut entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
            if entries.next().is_some() {
                return Err(Error::invalid(
                    dir.display().to_string(),
                    "the bag folder exists and is not empty; choose a new --output",
                ));
            }
        } else {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
        let file_name = mcap_file_name(dir);
        let path = dir.join(&file_name);
        Self::create_file(dir, file_name, path, options)
    }

    /// Writes into `path` and, on [`BagWriter::finish`], renames it to `dir/file_name`.
    pub(crate) fn create_file(
        dir: &Path,
        file_name: String,
        path: PathBuf,
        options: WriterOptions,
    ) -> Result<Self> {
        options.validate()?;
        let file = File::create_new(&path).map_err(|e| Error::io(&path, e))?;
        let mcap = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!(
                "wrt_nodes bag_recorder ",
                env!("CARGO_PKG_VERSION")
            ))
            .compression(None)
            .use_chunks(true)
            // Buffers each chunk and writes it whole: a killed process leaves no half chunk.
            .disable_seeking(true)
            // Chunks close where this writer says (bytes, messages, age), not by mcap's size.
            .chunk_size(None)
            .create(file)
            .map_err(|e| Error::mcap(&path, e))?;
        Ok(BagWriter {
            dir: dir.to_owned(),
            file_name,
            path,
            mcap: Some(mcap),
            options,
            topics: Vec::new(),
            chunk: OpenChunk::default(),
            durable: 0,
            bounds: None,
            sequence: 0,
        })
    }

    /// The `.mcap` file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Adds a topic, with its schema from `defs`.
    ///
    /// # Errors
    /// [`ErrorKind::Invalid`](crate::ErrorKind::Invalid) for a topic name that is not absolute
    /// or already added; [`ErrorKind::UnknownType`](crate::ErrorKind::UnknownType) when `defs`
    /// lacks the type or a nested one.
    pub fn add_topic(&mut self, defs: &Definitions, spec: TopicSpec) -> Result<TopicId> {
        let schema = defs.schema(&spec.type_name)?;
        let has_header = defs.starts_with_header(&spec.type_name)?;
        let type_hash = defs.type_hash(&spec.type_name)?;
        self.add_topic_with_schema(spec, &schema, has_header, type_hash)
    }

    pub(crate) fn add_topic_with_schema(
        &mut self,
        spec: TopicSpec,
        schema: &str,
        has_header: bool,
        type_hash: String,
    ) -> Result<TopicId> {
        check_absolute(&spec.name)?;
        if self.topics.iter().any(|t| t.spec.name == spec.name) {
            return Err(Error::invalid(
                format!("topic {}", spec.name),
                "added twice",
            ));
        }
        let path = self.path.clone();
        let qos = qos_yaml(&spec.qos)?;
        let mcap = self.mcap_mut()?;
        let schema_id = mcap
            .add_schema(&spec.type_name, "ros2msg", schema.as_bytes())
            .map_err(|e| Error::mcap(&path, e))?;
        let metadata = BTreeMap::from([
            ("offered_qos_profiles".to_owned(), qos),
            ("topic_type_hash".to_owned(), type_hash.clone()),
        ]);
        let channel = mcap
            .add_channel(schema_id, &spec.name, "cdr", &metadata)
            .map_err(|e| Error::mcap(&path, e))?;
        self.topics.push(Topic {
            spec,
            channel,
            has_header,
            type_hash,
            count: 0,
        });
        Ok(TopicId(self.topics.len() - 1))
    }

    /// Records one message received at `log_time` (ns since the epoch). `data` is the CDR
    /// payload as it travelled, with its 4-byte encapsulation header. The publish time is the
    /// header stamp for types that start with a `std_msgs/Header`, else `log_time`.
    ///
    /// # Errors
    /// [`ErrorKind::Invalid`](crate::ErrorKind::Invalid) when `data` has no CDR encapsulation
    /// header (nothing is written); [`ErrorKind::State`](crate::ErrorKind::State) for an unknown
    /// topic; `Mcap` naming the file when writing fails (the writer is then unusable).
    pub fn write(&mut self, topic: TopicId, log_time: u64, data: &[u8]) -> Result<()> {
        let t = self
            .topics
            .get(topic.0)
            .ok_or_else(|| Error::state(format!("no topic #{}", topic.0)))?;
        let publish_time = if t.has_header {
            header_stamp(data).unwrap_or(log_time)
        } else {
            log_time
        };
        self.write_with_publish_time(topic, log_time, publish_time, data)
    }

    pub(crate) fn write_with_publish_time(
        &mut self,
        topic: TopicId,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> Result<()> {
        let t = self
            .topics
            .get(topic.0)
            .ok_or_else(|| Error::state(format!("no topic #{}", topic.0)))?;
        if cdr_endianness(data).is_none() {
            return Err(Error::invalid(
                format!("message on {}", t.spec.name),
                format!(
                    "{} bytes without a CDR encapsulation header (00 00 / 00 01)",
                    data.len()
                ),
            ));
        }
        let header = MessageHeader {
            channel_id: t.channel,
            sequence: self.sequence,
            log_time,
            publish_time,
        };
        let path = self.path.clone();
        self.mcap_mut()?
            .write_to_known_channel(&header, data)
            .map_err(|e| Error::mcap(&path, e))?;
        self.sequence = self.sequence.wrapping_add(1);
        self.topics[topic.0].count += 1;
        self.bounds = Some(match self.bounds {
            None => (log_time, log_time),
            Some((a, b)) => (a.min(log_time), b.max(log_time)),
        });
        self.chunk.messages += 1;
        self.chunk.bytes += MESSAGE_RECORD_OVERHEAD + data.len() as u64;
        self.chunk.since.get_or_insert_with(Instant::now);
        if self.chunk.messages >= self.options.chunk_messages
            || self.chunk.bytes >= self.options.chunk_bytes
        {
            self.flush()?;
        }
        Ok(())
    }

    /// Closes the open chunk if its first message is [`WriterOptions::chunk_interval`] old at
    /// `now`; returns whether it did. Call it at least every `chunk_interval`.
    ///
    /// # Errors
    /// As [`BagWriter::flush`].
    pub fn flush_due(&mut self, now: Instant) -> Result<bool> {
        match self.chunk.since {
            Some(t) if now.saturating_duration_since(t) >= self.options.chunk_interval => {
                self.flush()?;
                Ok(true)
            }
            _ => Ok(false),
        }
    }

    /// Closes the open chunk (if any) and hands it to the OS: from here on its messages survive
    /// the process being killed.
    ///
    /// # Errors
    /// `Mcap` naming the file when writing fails.
    pub fn flush(&mut self) -> Result<()> {
        if self.chunk.messages == 0 {
            return Ok(());
        }
        let path = self.path.clone();
        self.mcap_mut()?
            .flush()
            .map_err(|e| Error::mcap(&path, e))?;
        self.durable += self.chunk.messages;
        self.chunk = OpenChunk::default();
        Ok(())
    }

    /// Messages in closed chunks: what a crash now would keep.
    pub fn durable_messages(&self) -> u64 {
        self.durable
    }

    /// Messages written so far, durable or not.
    pub fn message_count(&self) -> u64 {
        self.topics.iter().map(|t| t.count).sum()
    }

    /// Per topic: name and message count, in the order added.
    pub fn topic_counts(&self) -> Vec<(&str, u64)> {
        self.topics
            .iter()
            .map(|t| (t.spec.name.as_str(), t.count))
            .collect()
    }

    /// The bag metadata as it stands now.
    pub fn info(&self) -> BagInfo {
        let (start, end) = self.bounds.unwrap_or((0, 0));
        let duration = Nanoseconds {
            nanoseconds: end - start,
        };
        let starting_time = StartingTime {
            nanoseconds_since_epoch: start,
        };
        let message_count = self.message_count();
        BagInfo {
            version: BAG_VERSION,
            storage_identifier: "mcap".into(),
            relative_file_paths: vec![self.file_name.clone()],
            duration,
            starting_time,
            message_count,
            topics_with_message_count: self
                .topics
                .iter()
                .map(|t| TopicWithCount {
                    topic_metadata: TopicMetadata {
                        name: t.spec.name.clone(),
                        type_name: t.spec.type_name.clone(),
                        serialization_format: "cdr".into(),
                        offered_qos_profiles: t.spec.qos.clone(),
                        type_description_hash: t.type_hash.clone(),
                    },
                    message_count: t.count,
                })
                .collect(),
            compression_format: String::new(),
            compression_mode: String::new(),
            files: vec![FileInfo {
                path: self.file_name.clone(),
                starting_time,
                duration,
                message_count,
            }],
            custom_data: BTreeMap::new(),
            ros_distro: ROS_DISTRO.into(),
        }
    }

    /// Writes the `rosbag2` Metadata record and the MCAP summary (with Statistics), then
    /// `metadata.yaml` (atomically: a temporary file renamed over it). Returns the metadata.
    ///
    /// # Errors
    /// `Mcap` / `Io` / `Yaml` naming the file that could not be written.
    pub fn finish(mut self) -> Result<BagInfo> {
        let info = self.info();
        let serialized = info.to_serialized_metadata()?;
        let path = self.path.clone();
        let mut mcap = self
            .mcap
            .take()
            .ok_or_else(|| Error::state("finished twice"))?;
        mcap.write_metadata(&Metadata {
            name: "rosbag2".into(),
            metadata: BTreeMap::from([("serialized_metadata".to_owned(), serialized)]),
        })
        .map_err(|e| Error::mcap(&path, e))?;
        mcap.finish().map_err(|e| Error::mcap(&path, e))?;
        let file = mcap.into_inner();
        file.sync_all().map_err(|e| Error::io(&path, e))?;
        drop(file);
        let target = self.dir.join(&self.file_name);
        if target != path {
            std::fs::rename(&path, &target).map_err(|e| Error::io(&target, e))?;
        }
        write_atomically(&self.dir.join("metadata.yaml"), &info.to_metadata_yaml()?)?;
        Ok(info)
    }

    fn mcap_mut(&mut self) -> Result<&mut mcap::Writer<File>> {
        self.mcap
            .as_mut()
            .ok_or_else(|| Error::state("used after finish"))
    }
}

/// Writes `text` to `path` through a temporary file in the same folder, renamed over it, so a
/// reader never sees half a file.
///
/// The file is created with mode `0666` less the umask, as `File::create` (the `.mcap`) and
/// rosbag2's own writer make theirs (`0644` under the usual umask), not with the `0600` of a
/// temporary file: a bag is meant to be read by others.
///
/// # Errors
/// [`ErrorKind::Io`](crate::ErrorKind::Io) naming `path`.
pub fn write_atomically(path: &Path, text: &str) -> Result<()> {
    use std::io::Write;
    use std::os::unix::fs::PermissionsExt;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut tmp = tempfile::Builder::new()
        .permissions(std::fs::Permissions::from_mode(0o666))
        .tempfile_in(dir)
        .map_err(|e| Error::io(dir, e))?;
    tmp.write_all(text.as_bytes())
        .and_then(|()| tmp.as_file().sync_all())
        .map_err(|e| Error::io(path, e))?;
    tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
    Ok(())
}

/// Whether `data` starts with a plain CDR encapsulation header: `Some(true)` for little endian
/// (`00 01`), `Some(false)` for big endian (`00 00`), `None` otherwise.
pub fn cdr_endianness(data: &[u8]) -> Option<bool> {
    match data {
        [0x00, 0x01, _, _, ..] => Some(true),
        [0x00, 0x00, _, _, ..] => Some(false),
        _ => None,
    }
}

/// The `std_msgs/Header` stamp (ns since the epoch) of a CDR message whose type starts with a
/// header: `sec` (int32) and `nanosec` (uint32) right after the 4-byte encapsulation header.
/// `None` when `data` is too short, not CDR, or the stamp is negative or has `nanosec >= 1e9`.
pub fn header_stamp(data: &[u8]) -> Option<u64> {
    let little = cdr_endianness(data)?;
    let sec: [u8; 4] = data.get(4..8)?.try_into().ok()?;
    let nsec: [u8; 4] = data.get(8..12)?.try_into().ok()?;
    let (sec, nsec) = if little {
        (i32::from_le_bytes(sec), u32::from_le_bytes(nsec))
    } else {
        (i32::from_be_bytes(sec), u32::from_be_bytes(nsec))
    };
    if sec < 0 || nsec >= 1_000_000_000 {
        return None;
    }
    Some(sec as u64 * 1_000_000_000 + u64::from(nsec))
}
