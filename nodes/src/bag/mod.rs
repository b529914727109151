//! # The rosbag2 MCAP bag recorder
//!
//! Records ROS 2 topics into a rosbag2 bag folder that `ros2 bag`, the PyPI `rosbags` library
//! and `mcap-ros2-support` open: one `.mcap` file (profile `ros2`, one `ros2msg` schema per type
//! with the full nested definitions, `cdr` channels with `offered_qos_profiles` and
//! `topic_type_hash` metadata, a `rosbag2` Metadata record, Statistics in the summary) and a
//! `metadata.yaml` (version 9) beside it, both readable by others (`0666` less the umask). Each
//! topic's RIHS01 type hash ([`Definitions::type_hash`], from the same definitions as its
//! schema) is the channel's `topic_type_hash` and the metadata's `type_description_hash`.
//!
//! - [`Definitions`]: `.msg` texts by type name and the schemas built from them.
//! - [`BagWriter`]: the writer (chunking and crash safety are described there).
//! - [`reindex`]: rebuilds the summary and `metadata.yaml` of a bag whose recorder was killed.
//! - [`recorder`]: the `bag_recorder` program: its flags and parameters, discovery, the
//!   writer thread.
//! - [`dds`]: raw (undecoded) DDS readers, so any type with a known definition is recorded.
//!
//! Errors are the crate's [`Error`](crate::Error).
//!
//! Messages are recorded as the CDR bytes that arrived, never decoded and re-encoded. Log time
//! is the receive time; publish time is the `std_msgs/Header` stamp for types that start with
//! one, else the receive time.
//!
//! ```
//! use wrt_nodes::bag::{BagWriter, Definitions, TopicSpec, WriterOptions};
//! let dir = tempfile::tempdir().unwrap();
//! let bag = dir.path().join("demo");
//! let mut w = BagWriter::create(&bag, WriterOptions::default()).unwrap();
//! let t = w
//!     .add_topic(
//!         &Definitions::new(),
//!         TopicSpec { name: "/chatter".into(), type_name: "std_msgs/msg/String".into(), qos: vec![] },
//!     )
//!     .unwrap();
//! // "hi": CDR little endian, string length 3 (with the NUL), the bytes.
//! w.write(t, 1_000, &[0, 1, 0, 0, 3, 0, 0, 0, b'h', b'i', 0]).unwrap();
//! let info = w.finish().unwrap();
//! assert_eq!(info.message_count, 1);
//! assert!(bag.join("metadata.yaml").exists() && bag.join("demo_0.mcap").exists());
//! ```

pub mod dds;
pub mod metadata;
pub mod recorder;
mod reindex;
mod schema;
mod writer;

pub use metadata::{BagInfo, OfferedQos};

/// The recorder node's default name (`-r __node:=...` changes it).
pub const NODE_NAME: &str = "bag_recorder";
pub use reindex::{Reindexed, find_mcap, reindex};
pub use schema::{AddedDefinitions, Definitions, SCHEMA_RULE, split_type_name};
pub use writer::{
    BagWriter, ROS_DISTRO, TopicId, TopicSpec, WriterOptions, cdr_endianness, header_stamp,
    mcap_file_name, write_atomically,
};

#[cfg(test)]
mod tests;
