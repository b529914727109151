//! Raw DDS subscriptions: the CDR bytes of any topic, without decoding them.
//!
//! ros2-client's `Subscription<M>` always decodes into `M`. The recorder instead creates a
//! rustdds `SimpleDataReader` (the reader under ros2-client's subscriptions) with its own
//! deserializer adapter, [`RawCdrAdapter`], that copies the payload as it arrived. Topic types
//! and QoS come from DDS discovery of the publishers ([`discovered_publishers`]).

use std::collections::BTreeMap;

use ros2_client::dds::rustdds::{
    self, QosPolicies, QosPolicyBuilder, RTPSEntity, RepresentationIdentifier, TopicKind, no_key,
    policy::{Durability, History, Liveliness, Reliability},
};

use super::metadata::{OfferedQos, QosTime};
use crate::ros::qos::{Endpoint, EndpointQos, Kind};
use crate::{Error, Result};

/// One message's CDR bytes with the 4-byte encapsulation header in front.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RawCdr(pub Vec<u8>);

/// Never produced: copying bytes cannot fail.
#[derive(Debug, thiserror::Error)]
#[error("raw CDR copy failed")]
pub struct RawCdrError;

/// The rustdds deserializer adapter that keeps the bytes. rustdds drops the 2 representation
/// option bytes before the adapter sees the payload, so they are written as zero (RTPS 2.3:
/// the receiver ignores them; rosbag2 readers do too).
#[derive(Debug, Clone, Copy)]
pub struct RawCdrAdapter;

impl no_key::DeserializerAdapter<RawCdr> for RawCdrAdapter {
    type Error = RawCdrError;
    type Decoded = RawCdr;

    fn supported_encodings() -> &'static [RepresentationIdentifier] {
        &[
            RepresentationIdentifier::CDR_LE,
            RepresentationIdentifier::CDR_BE,
        ]
    }

    fn transform_decoded(decoded: RawCdr) -> RawCdr {
        decoded
    }
}

impl no_key::DefaultDecoder<RawCdr> for RawCdrAdapter {
    type Decoder = RawCdrDecoder;
    const DECODER: RawCdrDecoder = RawCdrDecoder;
}

/// The decoder [`RawCdrAdapter`] uses.
#[derive(Debug, Clone, Copy)]
pub struct RawCdrDecoder;

impl<'de> no_key::Decode<'de, RawCdr> for RawCdrDecoder {
    type Error = RawCdrError;

    fn decode_bytes(
        self,
        input_bytes: &'de [u8],
        encoding: RepresentationIdentifier,
    ) -> std::result::Result<RawCdr, RawCdrError> {
        let id = if encoding == RepresentationIdentifier::CDR_LE {
            0x01
        } else {
            0x00
        };
        let mut v = Vec::with_capacity(4 + input_bytes.len());
        v.extend_from_slice(&[0x00, id, 0x00, 0x00]);
        v.extend_from_slice(input_bytes);
        Ok(RawCdr(v))
    }
}

/// A raw reader of one topic.
pub type RawReader = no_key::SimpleDataReader<RawCdr, RawCdrAdapter>;

/// The ROS type name (`pkg/msg/Type`) of a DDS type name (`pkg::msg::dds_::Type_`).
pub fn ros_type_name(dds: &str) -> Option<String> {
    let mut parts = dds.split("::");
    match (
        parts.next(),
        parts.next(),
        parts.next(),
        parts.next(),
        parts.next(),
    ) {
        (Some(pkg), Some("msg"), Some("dds_"), Some(t), None)
            if !pkg.is_empty() && t.len() > 1 && t.ends_with('_') =>
        {
            Some(format!("{pkg}/msg/{}", &t[..t.len() - 1]))
        }
        _ => None,
    }
}

/// The DDS type name of a ROS type name: the inverse of [`ros_type_name`].
pub fn dds_type_name(ros: &str) -> Option<String> {
    let (pkg, name) = super::schema::split_type_name(ros).ok()?;
    Some(format!("{pkg}::msg::dds_::{name}_"))
}

/// The ROS topic of a DDS topic name (`rt/wam/joint_states` is `/wam/joint_states`); `None`
/// for non-topic DDS names (services, discovery).
pub fn ros_topic_name(dds: &str) -> Option<String> {
    dds.strip_prefix("rt/").map(|t| format!("/{t}"))
}

/// A publisher DDS discovery has seen.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DiscoveredPublisher {
    /// ROS topic name.
    pub topic: String,
    /// ROS type name.
    pub type_name: String,
    /// Its offered QoS.
    pub qos: OfferedQos,
}

/// The offered QoS as rosbag2 records it, from a discovered writer's policies.
pub fn offered_qos(data: &rustdds::discovery::PublicationBuiltinTopicData) -> OfferedQos {
    let dur = |d: rustdds::Duration| {
        if d == rustdds::Duration::INFINITE {
            None
        } else {
            Some(d.to_nanoseconds())
        }
    };
    let mut q = OfferedQos::ros_default();
    q.history = "unknown".into();
    q.depth = 0;
    q.reliability = match data.reliability {
        Some(Reliability::BestEffort) => "best_effort",
        _ => "reliable",
    }
    .into();
    q.durability = match data.durability {
        Some(Durability::TransientLocal | Durability::Transient | Durability::Persistent) => {
            "transient_local"
        }
        _ => "volatile",
    }
    .into();
    if let Some(d) = data.deadline {
        q.deadline = QosTime::from_nanos(dur(d.0));
    }
    if let Some(l) = data.lifespan {
        q.lifespan = QosTime::from_nanos(dur(l.duration));
    }
    if let Some(l) = data.liveliness {
        let (kind, lease) = match l {
            Liveliness::Automatic { lease_duration } => ("automatic", lease_duration),
            Liveliness::ManualByParticipant { lease_duration } => {
                ("manual_by_node", lease_duration)
            }
            Liveliness::ManualByTopic { lease_duration } => ("manual_by_topic", lease_duration),
        };
        q.liveliness = kind.into();
        q.liveliness_lease_duration = QosTime::from_nanos(dur(lease));
    }
    q
}

/// Every publisher of a ROS topic the participant has discovered, by topic, except the
/// participant's own: a recorder that logs to `/rosout` would otherwise subscribe to it on
/// seeing itself, before it has discovered (and matched) the other nodes' publishers.
pub fn discovered_publishers(
    dp: &rustdds::DomainParticipant,
) -> BTreeMap<String, Vec<DiscoveredPublisher>> {
    let own = dp.guid().prefix;
    let mut out: BTreeMap<String, Vec<DiscoveredPublisher>> = BTreeMap::new();
    for w in dp.discovered_writers() {
        if w.writer_proxy.remote_writer_guid.prefix == own {
            continue;
        }
        let p = &w.publication_topic_data;
        let (Some(topic), Some(type_name)) =
            (ros_topic_name(&p.topic_name), ros_type_name(&p.type_name))
        else {
            continue;
        };
        out.entry(topic.clone())
            .or_default()
            .push(DiscoveredPublisher {
                topic,
                type_name,
                qos: offered_qos(p),
            });
    }
    out
}

/// Keep-last depth of every raw reader: deep enough for bursts at 500 Hz.
pub const READER_DEPTH: usize = 1000;

/// The recorder's endpoint table: one raw reader per recorded topic, of the type and with a QoS
/// taken from the publishers discovery finds ([`reader_qos`]), so any publisher matches.
pub const RECORDED: Endpoint = Endpoint {
    name: "each recorded topic",
    type_name: "as discovered",
    kind: Kind::Subscription,
    qos: EndpointQos::AsOffered {
        depth: READER_DEPTH,
    },
};

/// The QoS a recorder subscribes with, given its publishers' offered ones: reliable only if all
/// offer reliable, transient-local only if all offer it (so every publisher matches and latched
/// topics are replayed), and a deep keep-last history so bursts are not dropped.
pub fn reader_qos(offered: &[OfferedQos], depth: usize) -> QosPolicies {
    let depth = i32::try_from(depth).unwrap_or(i32::MAX);
    let reliable = !offered.is_empty() && offered.iter().all(|q| q.reliability == "reliable");
    let latched = !offered.is_empty() && offered.iter().all(|q| q.durability == "transient_local");
    QosPolicyBuilder::new()
        .reliability(if reliable {
            Reliability::Reliable {
                max_blocking_time: rustdds::Duration::from_millis(100),
            }
        } else {
            Reliability::BestEffort
        })
        .durability(if latched {
            Durability::TransientLocal
        } else {
            Durability::Volatile
        })
        .history(History::KeepLast { depth })
        .build()
}

/// Creates a raw reader of the ROS topic `topic` of type `type_name` (`pkg/msg/Type`).
///
/// # Errors
/// [`ErrorKind::Invalid`](crate::ErrorKind::Invalid) for a bad type name;
/// [`ErrorKind::Ros`](crate::ErrorKind::Ros) naming the topic when rustdds refuses.
pub fn raw_reader(
    dp: &rustdds::DomainParticipant,
    subscriber: &rustdds::Subscriber,
    topic: &str,
    type_name: &str,
    qos: &QosPolicies,
) -> Result<RawReader> {
    let dds_type = dds_type_name(type_name).ok_or_else(|| {
        Error::invalid(
            format!("type of {topic}"),
            format!("{type_name:?} is not pkg/msg/Type"),
        )
    })?;
    let dds_topic = format!("rt{topic}");
    let t = dp
        .create_topic(dds_topic, dds_type, qos, TopicKind::NoKey)
        .map_err(|e| Error::ros(format!("DDS topic {topic}"), e))?;
    subscriber
        .create_simple_datareader_no_key::<RawCdr, RawCdrAdapter>(&t, Some(qos.clone()))
        .map_err(|e| Error::ros(format!("DDS reader of {topic}"), e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ros2_client::dds::rustdds::no_key::Decode;

    #[test]
    fn dds_and_ros_names_map_both_ways() {
        assert_eq!(
            ros_type_name("sensor_msgs::msg::dds_::JointState_").as_deref(),
            Some("sensor_msgs/msg/JointState")
        );
        assert_eq!(
            dds_type_name("sensor_msgs/msg/JointState").as_deref(),
            Some("sensor_msgs::msg::dds_::JointState_")
        );
        for bad in [
            "sensor_msgs::srv::dds_::Trigger_Request_",
            "JointState",
            "a::msg::dds_::_",
            "a::msg::dds_::T",
            "::msg::dds_::T_",
        ] {
            assert_eq!(ros_type_name(bad), None, "{bad}");
        }
        assert_eq!(dds_type_name("JointState"), None);
        assert_eq!(
            ros_topic_name("rt/wam/joint_states").as_deref(),
            Some("/wam/joint_states")
        );
        assert_eq!(ros_topic_name("rq/get_paramsRequest"), None);
        assert_eq!(ros_topic_name("ros_discovery_info"), None);
    }

    #[test]
    fn raw_decoder_restores_the_encapsulation_header() {
        let body = [1u8, 2, 3, 4, 5];
        let le = RawCdrDecoder
            .decode_bytes(&body, RepresentationIdentifier::CDR_LE)
            .unwrap();
        assert_eq!(le.0, [0, 1, 0, 0, 1, 2, 3, 4, 5]);
        let be = RawCdrDecoder
            .decode_bytes(&body, RepresentationIdentifier::CDR_BE)
            .unwrap();
        assert_eq!(be.0, [0, 0, 0, 0, 1, 2, 3, 4, 5]);
    }

    #[test]
    fn reader_qos_matches_every_publisher() {
        let rel = OfferedQos::ros_default();
        let mut latched = rel.clone();
        latched.durability = "transient_local".into();
        let mut be = rel.clone();
        be.reliability = "best_effort".into();
        assert!(reader_qos(&[rel.clone(), latched.clone()], 100).is_reliable());
        assert!(reader_qos(&[rel.clone(), latched.clone()], 100).is_volatile());
        assert!(!reader_qos(&[latched.clone()], 100).is_volatile());
        assert!(!reader_qos(&[rel, be], 100).is_reliable());
        assert!(!reader_qos(&[], 100).is_reliable());
    }
}
