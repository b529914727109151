//! The rosbag2 bag metadata (`metadata.yaml`, version 9) and the offered QoS profiles.
//!
//! The same [`BagInfo`] is written twice: as `metadata.yaml` beside the `.mcap` file (under the
//! top key `rosbag2_bagfile_information`) and, without the top key, as the `serialized_metadata`
//! of the MCAP Metadata record named `rosbag2`.

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// The bag format version written (rosbag2 Jazzy and later; QoS policies by name).
pub const BAG_VERSION: u32 = 9;

/// A ROS duration as rosbag2 writes it in QoS profiles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct QosTime {
    /// Whole seconds.
    pub sec: i64,
    /// Nanoseconds, `0..1e9`.
    pub nsec: u32,
}

impl QosTime {
    /// rclcpp's "infinite" duration, as rosbag2 writes it.
    pub const INFINITE: QosTime = QosTime {
        sec: 9_223_372_036,
        nsec: 854_775_807,
    };

    /// From nanoseconds; `None` (DDS infinite) maps to [`QosTime::INFINITE`].
    pub fn from_nanos(nanos: Option<i64>) -> Self {
        match nanos {
            Some(n) if n >= 0 => QosTime {
                sec: n / 1_000_000_000,
                nsec: (n % 1_000_000_000) as u32,
            },
            _ => Self::INFINITE,
        }
    }
}

/// One offered QoS profile of a topic's publisher, as rosbag2 stores it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct OfferedQos {
    /// `keep_last`, `keep_all` or `unknown` (DDS discovery does not announce a writer's history).
    pub history: String,
    /// History depth (0 when unknown).
    pub depth: u32,
    /// `reliable` or `best_effort`.
    pub reliability: String,
    /// `volatile` or `transient_local`.
    pub durability: String,
    /// Deadline period.
    pub deadline: QosTime,
    /// Lifespan of a sample.
    pub lifespan: QosTime,
    /// `automatic` or `manual_by_topic`.
    pub liveliness: String,
    /// Liveliness lease.
    pub liveliness_lease_duration: QosTime,
    /// Always false for ROS topics.
    pub avoid_ros_namespace_conventions: bool,
}

impl OfferedQos {
    /// rclcpp's default publisher profile (reliable, volatile, keep-last 10), used when a
    /// topic's publisher QoS is not known.
    pub fn ros_default() -> Self {
        OfferedQos {
            history: "keep_last".into(),
            depth: 10,
            reliability: "reliable".into(),
            durability: "volatile".into(),
            deadline: QosTime::INFINITE,
            lifespan: QosTime::INFINITE,
            liveliness: "automatic".into(),
            liveliness_lease_duration: QosTime::INFINITE,
            avoid_ros_namespace_conventions: false,
        }
    }
}

/// The profiles as the YAML string an MCAP channel's `offered_qos_profiles` metadata holds.
///
/// # Errors
/// [`ErrorKind::Yaml`](crate::ErrorKind::Yaml) if serialisation fails (it does not for these
/// plain types).
pub fn qos_yaml(profiles: &[OfferedQos]) -> Result<String> {
    if profiles.is_empty() {
        return Ok(String::new());
    }
    serde_saphyr::to_string(&profiles).map_err(|e| Error::yaml("offered_qos_profiles", e))
}

/// Nanoseconds, in rosbag2's `{nanoseconds: N}` form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Nanoseconds {
    /// The value.
    pub nanoseconds: u64,
}

/// A time since the Unix epoch, in rosbag2's form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct StartingTime {
    /// Nanoseconds since 1970-01-01 UTC.
    pub nanoseconds_since_epoch: u64,
}

/// A topic as the metadata describes it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TopicMetadata {
    /// Absolute topic name.
    pub name: String,
    /// `pkg/msg/Type`.
    #[serde(rename = "type")]
    pub type_name: String,
    /// Always `cdr`.
    pub serialization_format: String,
    /// The publishers' QoS.
    pub offered_qos_profiles: Vec<OfferedQos>,
    /// RIHS01 hash, empty when unknown.
    pub type_description_hash: String,
}

/// A topic and how many of its messages the bag holds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TopicWithCount {
    /// The topic.
    pub topic_metadata: TopicMetadata,
    /// Its message count.
    pub message_count: u64,
}

/// One storage file of the bag.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileInfo {
    /// File name relative to the bag folder.
    pub path: String,
    /// First message's log time.
    pub starting_time: StartingTime,
    /// Last minus first log time.
    pub duration: Nanoseconds,
    /// Messages in the file.
    pub message_count: u64,
}

/// The body of `metadata.yaml` (`rosbag2_bagfile_information`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct BagInfo {
    /// [`BAG_VERSION`].
    pub version: u32,
    /// `mcap`.
    pub storage_identifier: String,
    /// The storage files, relative to the bag folder.
    pub relative_file_paths: Vec<String>,
    /// Last minus first log time.
    pub duration: Nanoseconds,
    /// First message's log time.
    pub starting_time: StartingTime,
    /// All messages.
    pub message_count: u64,
    /// Per topic.
    pub topics_with_message_count: Vec<TopicWithCount>,
    /// Empty: chunks are not compressed.
    pub compression_format: String,
    /// Empty: chunks are not compressed.
    pub compression_mode: String,
    /// Per file.
    pub files: Vec<FileInfo>,
    /// Free-form key/values (none written).
    pub custom_data: std::collections::BTreeMap<String, String>,
    /// The ROS distribution the recorder was built for.
    pub ros_distro: String,
}

#[derive(Serialize, Deserialize)]
struct MetadataFile {
    rosbag2_bagfile_information: BagInfo,
}

impl BagInfo {
    /// The text of `metadata.yaml`.
    ///
    /// # Errors
    /// [`ErrorKind::Yaml`](crate::ErrorKind::Yaml) if serialisation fails.
    pub fn to_metadata_yaml(&self) -> Result<String> {
        serde_saphyr::to_string(&MetadataFile {
            rosbag2_bagfile_information: self.clone(),
        })
        .map_err(|e| Error::yaml("metadata.yaml", e))
    }

    /// The `serialized_metadata` of the MCAP `rosbag2` Metadata record (no top key).
    ///
    /// # Errors
    /// As [`BagInfo::to_metadata_yaml`].
    pub fn to_serialized_metadata(&self) -> Result<String> {
        serde_saphyr::to_string(self).map_err(|e| Error::yaml("serialized_metadata", e))
    }

    /// Parses the text of a `metadata.yaml`; `origin` names it in errors.
    ///
    /// # Errors
    /// [`ErrorKind::Yaml`](crate::ErrorKind::Yaml) naming `origin`.
    pub fn from_metadata_yaml(text: &str, origin: &str) -> Result<Self> {
        let f: MetadataFile = serde_saphyr::from_str(text).map_err(|e| Error::yaml(origin, e))?;
        Ok(f.rosbag2_bagfile_information)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn infinite_and_finite_durations() {
        assert_eq!(QosTime::from_nanos(None), QosTime::INFINITE);
        assert_eq!(QosTime::from_nanos(Some(-1)), QosTime::INFINITE);
        assert_eq!(
            QosTime::from_nanos(Some(2_500_000_001)),
            QosTime {
                sec: 2,
                nsec: 500_000_001
            }
        );
    }

    #[test]
    fn qos_yaml_lists_the_policies_by_name() {
        let y = qos_yaml(&[OfferedQos::ros_default()]).unwrap();
        for line in [
            "history: keep_last",
            "depth: 10",
            "reliability: reliable",
            "durability: volatile",
            "liveliness: automatic",
            "sec: 9223372036",
            "nsec: 854775807",
            "avoid_ros_namespace_conventions: false",
        ] {
            assert!(y.contains(line), "{line:?} not in\n{y}");
        }
        assert!(y.trim_start().starts_with("- "), "{y}");
        assert_eq!(qos_yaml(&[]).unwrap(), "");
        let back: Vec<OfferedQos> = serde_saphyr::from_str(&y).unwrap();
        assert_eq!(back, [OfferedQos::ros_default()]);
    }

    #[test]
    fn metadata_yaml_round_trips_and_bad_text_is_named() {
        let info = BagInfo {
            version: BAG_VERSION,
            storage_identifier: "mcap".into(),
            relative_file_paths: vec!["b_0.mcap".into()],
            duration: Nanoseconds { nanoseconds: 5 },
            starting_time: StartingTime {
                nanoseconds_since_epoch: 7,
            },
            message_count: 1,
            topics_with_message_count: vec![TopicWithCount {
                topic_metadata: TopicMetadata {
                    name: "/a".into(),
                    type_name: "std_msgs/msg/String".into(),
                    serialization_format: "cdr".into(),
                    offered_qos_profiles: vec![OfferedQos::ros_default()],
                    type_description_hash: String::new(),
                },
                message_count: 1,
            }],
            compression_format: String::new(),
            compression_mode: String::new(),
            files: vec![],
            custom_data: Default::default(),
            ros_distro: "kilted".into(),
        };
        let y = info.to_metadata_yaml().unwrap();
        assert!(y.starts_with("rosbag2_bagfile_information:"), "{y}");
        assert!(y.contains("type: std_msgs/msg/String"), "{y}");
        assert_eq!(BagInfo::from_metadata_yaml(&y, "m.yaml").unwrap(), info);
        assert!(
            !info
                .to_serialized_metadata()
                .unwrap()
                .contains("rosbag2_bagfile_information")
        );

        let e =
            BagInfo::from_metadata_yaml("rosbag2_bagfile_information: 3", "m.yaml").unwrap_err();
        assert_eq!(e.kind(), crate::ErrorKind::Yaml);
        assert!(e.to_string().contains("m.yaml"), "{e}");
    }
}
