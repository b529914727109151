//! The node set's ROS 2 graph: what a complete one shows (from the endpoint tables) and what
//! is still missing from the one a participant sees.
//!
//! "Complete" is issue #12's criterion, as rcl's graph API answers it (`ros2 node list`,
//! `get_publisher_names_and_types_by_node`): every node listed, and each of its endpoints
//! announced by that node (its `ros_discovery_info` GIDs) and known from SEDP with its DDS topic
//! and type. rclpy cannot watch a secured graph (the wheels' Fast DDS has no security), so the
//! `graph_watcher` tool and the selector's check before an episode see it from a ros2-client
//! participant, through [`RosNode::missing`](crate::ros::node::RosNode::missing).

use std::collections::HashMap;

use ros2_client::dds::rustdds::GUID;
use ros2_client::dds::rustdds::discovery::{DiscoveredReaderData, DiscoveredWriterData};
use ros2_client::entities_info::NodeEntitiesInfo;

use crate::endpoints::{EVERY_NODE_NAME, TABLE, node_set_topics};
use crate::ros::names::Names;
use crate::ros::qos::{Endpoint, EndpointQos, Kind};
use crate::{Error, Result};

/// The DDS topics an endpoint uses, as ROS 2 maps names (rmw, ros2-client's
/// `Name::to_dds_name`, sros2's `permissions.xsl`): a topic `/x` is `rt/x`; a service `/s` is
/// `rq/sRequest` and `rr/sReply`; an action `/a` is the services
/// `a/_action/{send_goal,cancel_goal,get_result}` and the topics `a/_action/{feedback,status}`.
/// Returns (written, read).
///
/// # Errors
/// [`ErrorKind::Name`](crate::ErrorKind::Name) for a name `names` cannot expand.
pub fn dds_topics(e: &Endpoint, names: &Names) -> Result<(Vec<String>, Vec<String>)> {
    let fqn = names.expand(e.name)?;
    Ok(match e.kind {
        Kind::Publisher => (vec![format!("rt{fqn}")], vec![]),
        Kind::Subscription => (vec![], vec![format!("rt{fqn}")]),
        Kind::Server => (
            vec![format!("rr{fqn}Reply")],
            vec![format!("rq{fqn}Request")],
        ),
        Kind::Client => (
            vec![format!("rq{fqn}Request")],
            vec![format!("rr{fqn}Reply")],
        ),
        Kind::ActionServer => {
            let services = ["cancel_goal", "get_result", "send_goal"];
            let mut publish: Vec<String> = services
                .iter()
                .map(|s| format!("rr{fqn}/_action/{s}Reply"))
                .collect();
            publish.push(format!("rt{fqn}/_action/feedback"));
            publish.push(format!("rt{fqn}/_action/status"));
            let subscribe = services
                .iter()
                .map(|s| format!("rq{fqn}/_action/{s}Request"))
                .collect();
            (publish, subscribe)
        }
    })
}

/// A message type's DDS name, as rmw writes it: `pkg/msg/T` is `pkg::msg::dds_::T_`.
fn dds_type(ros_type: &str) -> String {
    match ros_type.rsplit_once('/') {
        Some((pkg, name)) => format!("{}::dds_::{name}_", pkg.replace('/', "::")),
        None => ros_type.to_owned(),
    }
}

/// One endpoint a complete graph shows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Expected {
    /// The node (its default name, namespace `/`).
    pub node: &'static str,
    /// A DDS writer (else a reader).
    pub writer: bool,
    /// Its DDS topic, e.g. `rt/wrt/belief`.
    pub topic: String,
    /// The DDS type of a topic's endpoint (`wrt_msgs::msg::dds_::Belief_`); `None` for the
    /// request and reply endpoints of services and actions, which are checked by topic only.
    pub dds_type: Option<String>,
    /// How a person names it: `publisher of /wrt/belief (wrt_msgs/msg/Belief)`.
    pub what: String,
}

/// The nodes of the set, in [`TABLE`]'s order.
pub fn set_nodes() -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    for n in TABLE.iter().filter(|n| n.node != EVERY_NODE_NAME) {
        if !out.contains(&n.node) {
            out.push(n.node);
        }
    }
    out
}

/// The ROS type of `topic` as the set's publishers of it have it.
fn type_of(topic: &str) -> Option<&'static str> {
    TABLE
        .iter()
        .flat_map(|n| n.endpoints)
        .find(|e| e.kind == Kind::Publisher && e.name == topic)
        .map(|e| e.type_name)
}

/// Every endpoint of the nodes `nodes` of the set (default names, namespace `/`) from their
/// rows of [`TABLE`] (not ros2-client's own [`EVERY_NODE`](crate::endpoints::EVERY_NODE)): the
/// graph a participant must see before it takes them to be there. The bag recorder's readers
/// are those of the topics it records by default ([`node_set_topics`]).
///
/// # Errors
/// [`ErrorKind::Name`](crate::ErrorKind::Name) naming a node that is not of the set.
pub fn expected(nodes: &[&str]) -> Result<Vec<Expected>> {
    let known = set_nodes();
    let mut out = Vec::new();
    for node in nodes {
        let Some(&node) = known.iter().find(|k| *k == node) else {
            return Err(Error::name(
                *node,
                format!("is not a node of the set ({})", known.join(", ")),
            ));
        };
        let names = Names::new("/", node, &[])?;
        for e in TABLE
            .iter()
            .filter(|n| n.node == node)
            .flat_map(|n| n.endpoints)
        {
            if let EndpointQos::AsOffered { .. } = e.qos {
                for topic in node_set_topics() {
                    let ty = type_of(topic).unwrap_or_default();
                    out.push(Expected {
                        node,
                        writer: false,
                        topic: format!("rt{topic}"),
                        dds_type: Some(dds_type(ty)),
                        what: format!("subscriber of {topic} ({ty})"),
                    });
                }
                continue;
            }
            let topic_kind = matches!(e.kind, Kind::Publisher | Kind::Subscription);
            let (written, read) = dds_topics(e, &names)?;
            for (writer, topic) in written
                .into_iter()
                .map(|t| (true, t))
                .chain(read.into_iter().map(|t| (false, t)))
            {
                let what = match e.kind {
                    Kind::Publisher => format!("publisher of {} ({})", e.name, e.type_name),
                    Kind::Subscription => format!("subscriber of {} ({})", e.name, e.type_name),
                    _ => format!(
                        "{} {} ({:?} {}, {})",
                        if writer { "writer" } else { "reader" },
                        topic,
                        e.kind,
                        e.name,
                        e.type_name
                    ),
                };
                out.push(Expected {
                    node,
                    writer,
                    dds_type: topic_kind.then(|| dds_type(e.type_name)),
                    topic,
                    what,
                });
            }
        }
    }
    Ok(out)
}

/// What of `want` the graph of `nodes` (announced by `ros_discovery_info`), `readers` and
/// `writers` (known from SEDP) does not show: `node sim_arm` for a node not listed (in
/// namespace `/`), else `sim_arm: publisher of /wrt/belief (wrt_msgs/msg/Belief)` per endpoint
/// not announced by that node with its topic and type. Empty: the graph is complete.
pub fn missing(
    want: &[Expected],
    nodes: &[NodeEntitiesInfo],
    readers: &[DiscoveredReaderData],
    writers: &[DiscoveredWriterData],
) -> Vec<String> {
    let mut topics: HashMap<GUID, (&str, &str)> = HashMap::new();
    for r in readers {
        let t = &r.subscription_topic_data;
        topics.insert(
            r.reader_proxy.remote_reader_guid,
            (t.topic_name.as_str(), t.type_name().as_str()),
        );
    }
    for w in writers {
        let t = &w.publication_topic_data;
        topics.insert(
            w.writer_proxy.remote_writer_guid,
            (t.topic_name.as_str(), t.type_name.as_str()),
        );
    }
    let mut out = Vec::new();
    let mut absent: Vec<&str> = Vec::new();
    for e in want {
        if absent.contains(&e.node) {
            continue;
        }
        let listed: Vec<&NodeEntitiesInfo> = nodes
            .iter()
            .filter(|n| n.name() == e.node && n.namespace() == "/")
            .collect();
        if listed.is_empty() {
            absent.push(e.node);
            out.push(format!("node {}", e.node));
            continue;
        }
        let seen = listed.iter().any(|n| {
            let gids = if e.writer {
                n.writer_gids()
            } else {
                n.reader_gids()
            };
            gids.iter().any(|g| {
                topics.get(&GUID::from(*g)).is_some_and(|(topic, ty)| {
                    *topic == e.topic && e.dds_type.as_deref().is_none_or(|want| want == *ty)
                })
            })
        });
        if !seen {
            out.push(format!("{}: {}", e.node, e.what));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;

    #[test]
    fn the_expected_graph_has_each_nodes_topics_with_their_dds_types() {
        let want = expected(&["belief_estimator", "bag_recorder"]).unwrap();
        let belief = want
            .iter()
            .find(|e| e.node == "belief_estimator" && e.topic == "rt/wrt/belief")
            .unwrap();
        assert!(belief.writer);
        assert_eq!(
            belief.dds_type.as_deref(),
            Some("wrt_msgs::msg::dds_::Belief_")
        );
        assert_eq!(
            belief.what,
            "publisher of /wrt/belief (wrt_msgs/msg/Belief)"
        );
        // the recorder reads what the set publishes, with the publishers' types
        assert!(want.iter().any(|e| e.node == "bag_recorder"
            && !e.writer
            && e.topic == "rt/wam/joint_states"
            && e.dds_type.as_deref() == Some("sensor_msgs::msg::dds_::JointState_")));
        // a service's endpoints are there, checked by topic alone
        let sel = expected(&["wrt_selector"]).unwrap();
        assert!(sel.iter().any(|e| e.writer
            && e.topic == "rr/wrt_selector/start_episodeReply"
            && e.dds_type.is_none()));
        assert!(!want.iter().any(|e| e.topic == "rt/rosout"));
        let err = expected(&["intruder"]).unwrap_err();
        assert_eq!(err.kind(), ErrorKind::Name);
        assert!(err.to_string().contains("intruder"), "{err}");
    }

    #[test]
    fn an_empty_graph_misses_each_node_once() {
        let want = expected(&set_nodes()).unwrap();
        assert_eq!(
            missing(&want, &[], &[], &[]),
            [
                "node sim_arm",
                "node belief_estimator",
                "node wrt_selector",
                "node bag_recorder"
            ]
        );
    }

    #[test]
    fn a_listed_node_without_its_endpoints_misses_each_of_them() {
        let want = expected(&["sim_arm"]).unwrap();
        let node = NodeEntitiesInfo::new(ros2_client::NodeName::new("/", "sim_arm").unwrap());
        let got = missing(&want, &[node], &[], &[]);
        assert_eq!(got.len(), want.len());
        assert!(
            got.contains(
                &"sim_arm: subscriber of /wrt/trajectory_command (wrt_msgs/msg/TrajectoryCommand)"
                    .to_owned()
            ),
            "{got:?}"
        );
    }
}
