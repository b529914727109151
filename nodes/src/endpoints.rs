//! Every DDS endpoint of every node of the set, with its QoS: the one table `docs/qos.md` shows.
//!
//! Each node creates its publishers, subscriptions and servers from its own rows
//! ([`crate::sim_arm::node::ENDPOINTS`], [`crate::estimator::node::ENDPOINTS`],
//! [`crate::selector::node::ENDPOINTS`], [`crate::bag::dds::RECORDED`]), so the table cannot
//! drift from the code; [`EVERY_NODE`] lists what ros2-client creates for every node on its own.
//! A unit test checks that `docs/qos.md` holds [`markdown_table`] exactly, and
//! `tests/ros/test_qos.py` reads that table and checks each promised outcome over DDS from rclpy.

use crate::ros::qos::{
    Durability, Endpoint, EndpointQos, Kind, LATCHED, Qos, Reliability, USER_PROFILES,
    reliable_volatile, user_outcome,
};
use crate::topics::{CLOCK, DIAGNOSTICS as DIAGNOSTICS_TOPIC, PARAMETER_EVENTS, ROSOUT};

/// The endpoints of one node, under its default name.
#[derive(Debug, Clone, Copy)]
pub struct NodeEndpoints {
    /// The node's default name, or `every node` for [`EVERY_NODE`].
    pub node: &'static str,
    /// Its endpoints, in the order the node creates them.
    pub endpoints: &'static [Endpoint],
}

/// The request and reply QoS of ros2-client 0.12's parameter services (`Node::spinner`:
/// reliable, volatile, keep last 1).
const PARAMETER_SERVICE: crate::ros::qos::Qos = reliable_volatile(1);

/// The QoS of ros2-client's `/clock` reader: its default subscription QoS (`context.rs`
/// `DEFAULT_SUBSCRIPTION_QOS`: best effort, volatile, keep last 1), which any clock publisher
/// matches.
const CLOCK_READER: Qos = Qos {
    reliability: Reliability::BestEffort,
    durability: Durability::Volatile,
    depth: 1,
};

/// What ros2-client 0.12 creates for every node (`NodeOptions::enable_rosout`,
/// `start_parameter_services`, `Node::spinner`): `/rosout` (also a 10 s lifespan),
/// `/parameter_events`, the six standard parameter services and the `/clock` reader of
/// `use_sim_time` (`rosgraph_msgs/msg/Clock` in patches/ros2-client). Not created from this table
/// (ros2-client makes them); copied from its source (`builtin_topics.rs`, `node.rs`) and checked
/// from rclpy by `tests/ros/test_qos.py`.
pub const EVERY_NODE: [Endpoint; 9] = [
    Endpoint::publisher(ROSOUT, "rcl_interfaces/msg/Log", LATCHED),
    Endpoint::publisher(
        PARAMETER_EVENTS,
        "rcl_interfaces/msg/ParameterEvent",
        LATCHED,
    ),
    Endpoint::server(
        "~/describe_parameters",
        "rcl_interfaces/srv/DescribeParameters",
        PARAMETER_SERVICE,
    ),
    Endpoint::server(
        "~/get_parameter_types",
        "rcl_interfaces/srv/GetParameterTypes",
        PARAMETER_SERVICE,
    ),
    Endpoint::server(
        "~/get_parameters",
        "rcl_interfaces/srv/GetParameters",
        PARAMETER_SERVICE,
    ),
    Endpoint::server(
        "~/list_parameters",
        "rcl_interfaces/srv/ListParameters",
        PARAMETER_SERVICE,
    ),
    Endpoint::server(
        "~/set_parameters",
        "rcl_interfaces/srv/SetParameters",
        PARAMETER_SERVICE,
    ),
    Endpoint::server(
        "~/set_parameters_atomically",
        "rcl_interfaces/srv/SetParametersAtomically",
        PARAMETER_SERVICE,
    ),
    Endpoint::subscription(CLOCK, "rosgraph_msgs/msg/Clock", CLOCK_READER),
];

/// The `/diagnostics` publisher every node of the set creates through
/// [`crate::diagnostics::Diagnostics`] (so [`TABLE`] lists it under each node): reliable,
/// volatile, keep last 10, the rclcpp default QoS diagnostic_updater publishes with, which any
/// rclpy profile but transient local reads.
pub const DIAGNOSTICS: Endpoint = Endpoint::publisher(
    DIAGNOSTICS_TOPIC,
    <wrt_msgs::diagnostic_msgs::DiagnosticArray as wrt_msgs::RosType>::TYPE_NAME,
    reliable_volatile(10),
);

/// The node name [`NodeEndpoints::node`] has for [`EVERY_NODE`].
pub const EVERY_NODE_NAME: &str = "every node";

/// Every node's endpoints: the four nodes of the set (each followed by its [`DIAGNOSTICS`]
/// publisher, made by the shared helper rather than from the node's own table), then what each
/// of them also has.
pub const TABLE: [NodeEndpoints; 9] = [
    NodeEndpoints {
        node: crate::sim_arm::node::NODE_NAME,
        endpoints: &crate::sim_arm::node::ENDPOINTS,
    },
    NodeEndpoints {
        node: crate::sim_arm::node::NODE_NAME,
        endpoints: &[DIAGNOSTICS],
    },
    NodeEndpoints {
        node: crate::estimator::node::NODE_NAME,
        endpoints: &crate::estimator::node::ENDPOINTS,
    },
    NodeEndpoints {
        node: crate::estimator::node::NODE_NAME,
        endpoints: &[DIAGNOSTICS],
    },
    NodeEndpoints {
        node: crate::selector::node::NODE_NAME,
        endpoints: &crate::selector::node::ENDPOINTS,
    },
    NodeEndpoints {
        node: crate::selector::node::NODE_NAME,
        endpoints: &[DIAGNOSTICS],
    },
    NodeEndpoints {
        node: crate::bag::NODE_NAME,
        endpoints: &[crate::bag::dds::RECORDED],
    },
    NodeEndpoints {
        node: crate::bag::NODE_NAME,
        endpoints: &[DIAGNOSTICS],
    },
    NodeEndpoints {
        node: EVERY_NODE_NAME,
        endpoints: &EVERY_NODE,
    },
];

/// Every topic a node of the set publishes (the nodes' own endpoints, not ros2-client's
/// [`EVERY_NODE`]), once each, in [`TABLE`]'s order: what the bag recorder records by default.
pub fn node_set_topics() -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    let nodes = TABLE
        .iter()
        .filter(|n| n.node != EVERY_NODE_NAME && n.node != crate::bag::NODE_NAME);
    for e in nodes.flat_map(|n| n.endpoints) {
        if e.kind == Kind::Publisher && !out.contains(&e.name) {
            out.push(e.name);
        }
    }
    out
}

/// The first line of the table in `docs/qos.md` (the rclpy test finds the table by it).
pub const TABLE_HEADER: &str = "| node | name | kind | type | reliability | durability | history | default | sensor_data | transient_local |";

fn kind_cell(k: Kind) -> &'static str {
    match k {
        Kind::Publisher => "publisher",
        Kind::Subscription => "subscription",
        Kind::Server => "server",
        Kind::Client => "client",
        Kind::ActionServer => "action server",
    }
}

fn qos_cells(q: EndpointQos) -> [String; 3] {
    match q {
        EndpointQos::Fixed(q) => [
            match q.reliability {
                Reliability::Reliable => "reliable",
                Reliability::BestEffort => "best effort",
            }
            .to_owned(),
            match q.durability {
                Durability::Volatile => "volatile",
                Durability::TransientLocal => "transient local",
            }
            .to_owned(),
            format!("keep last {}", q.depth),
        ],
        EndpointQos::AsOffered { depth } => [
            "as offered".to_owned(),
            "as offered".to_owned(),
            format!("keep last {depth}"),
        ],
    }
}

/// The table as `docs/qos.md` shows it: one row per endpoint, its QoS, and for each rclpy
/// profile a user reaches for ([`USER_PROFILES`]) whether it matches (`yes`), is refused (`no:`
/// and the policies), or does not apply (`-`: rclpy's clients use the default profile only).
pub fn markdown_table() -> String {
    let mut out = String::from(TABLE_HEADER);
    out.push('\n');
    out.push_str("|---|---|---|---|---|---|---|---|---|---|\n");
    for n in &TABLE {
        for e in n.endpoints {
            let [rel, dur, hist] = qos_cells(e.qos);
            let outcomes: Vec<String> = USER_PROFILES
                .iter()
                .map(|u| match user_outcome(e, u) {
                    None => "-".to_owned(),
                    Some(Ok(())) => "yes".to_owned(),
                    Some(Err(policies)) => format!(
                        "no: {}",
                        policies
                            .iter()
                            .map(|p| p.rclpy_name())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                })
                .collect();
            out.push_str(&format!(
                "| {} | `{}` | {} | `{}` | {rel} | {dur} | {hist} | {} |\n",
                n.node,
                e.name,
                kind_cell(e.kind),
                e.type_name,
                outcomes.join(" | ")
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `docs/qos.md` holds the table the code declares. With `WRT_BLESS=1` the test rewrites the
    /// table in the page instead (review the diff).
    #[test]
    fn docs_qos_table_is_the_code() {
        crate::docs_table::assert_page_holds("qos.md", TABLE_HEADER, &markdown_table());
    }

    #[test]
    fn names_are_unique_per_node_and_types_well_formed() {
        for n in &TABLE {
            // A node's rows may come in several groups (its own, then its /diagnostics).
            let all: Vec<_> = TABLE
                .iter()
                .filter(|m| m.node == n.node)
                .flat_map(|m| m.endpoints)
                .collect();
            let mut names: Vec<_> = all.iter().map(|e| (e.name, e.kind)).collect();
            names.sort_by_key(|(name, _)| *name);
            names.dedup();
            assert_eq!(names.len(), all.len(), "{}", n.node);
            for e in n.endpoints {
                if let EndpointQos::Fixed(_) = e.qos {
                    let want = match e.kind {
                        Kind::Server | Kind::Client => "srv",
                        Kind::ActionServer => "action",
                        Kind::Publisher | Kind::Subscription => "msg",
                    };
                    let parts: Vec<_> = e.type_name.split('/').collect();
                    assert!(parts.len() == 3 && parts[1] == want, "{}", e.type_name);
                }
            }
        }
    }

    #[test]
    fn the_recorded_defaults_are_every_topic_the_nodes_publish() {
        use crate::topics::*;
        let mut got = node_set_topics();
        got.sort_unstable();
        let mut want = vec![
            INITIAL_ESTIMATE,
            TRAJECTORY_COMMAND,
            CONTACT_OBSERVATION,
            BELIEF,
            POSE_ESTIMATE,
            BELIEF_MARKERS,
            EXECUTION_STATUS,
            WAM_JOINT_STATES,
            WAM_POSE,
            BHAND_JOINT_STATES,
            ROBOT_DESCRIPTION,
            TF,
            TF_STATIC,
            DIAGNOSTICS,
        ];
        want.sort_unstable();
        assert_eq!(got, want);
    }

    #[test]
    fn the_promises_the_issue_names() {
        let row = |node: &str, name: &str, kind: Kind| {
            let line = markdown_table()
                .lines()
                .find(|l| l.starts_with(&format!("| {node} | `{name}` | {} |", kind_cell(kind))))
                .map(str::to_owned);
            line.unwrap_or_else(|| panic!("no row for {node} {name}"))
        };
        // A volatile publisher of the estimate is refused by the estimator: the bench's bug.
        assert!(
            row(
                "belief_estimator",
                "/wrt/initial_estimate",
                Kind::Subscription
            )
            .ends_with("| no: DURABILITY | no: RELIABILITY, DURABILITY | yes |")
        );
        // Joint states can be read with qos_profile_sensor_data.
        assert!(
            row("sim_arm", "/wam/joint_states", Kind::Publisher)
                .ends_with("| yes | yes | no: DURABILITY |")
        );
    }
}
