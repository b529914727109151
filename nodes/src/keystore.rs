//! The documents of an SROS2 keystore, made from the endpoint tables: one enclave per node, a
//! governance document (authenticated, encrypted discovery and data) and per enclave a
//! permissions document that grants exactly the DDS topics the node's endpoints use.
//!
//! `launch-scripts/keystore` prints them with the `wrt_keystore_documents` binary and makes the
//! keys, certificates and S/MIME signatures with openssl, in the layout of
//! `ros2 security create_keystore` / `create_enclave` (sros2).
//!
//! The DDS names follow ROS 2's mapping ([`crate::graph::dds_topics`]). Every participant also
//! reads and writes `ros_discovery_info` (the node list of `rmw_dds_common`, no prefix), as
//! sros2 grants for rmw_fastrtps.

use crate::endpoints::{EVERY_NODE, NodeEndpoints, TABLE, node_set_topics};
use crate::ros::names::Names;
use crate::ros::qos::{Endpoint, EndpointQos};
use crate::{Error, Result};

/// The namespace of the node set's enclaves: the node `sim_arm` runs in the enclave
/// `/wrt/sim_arm`.
pub const ENCLAVE_NAMESPACE: &str = "/wrt";

/// The topic of `rmw_dds_common`'s node list, which every participant reads and writes.
pub const ROS_DISCOVERY_INFO: &str = "ros_discovery_info";

/// The enclave of node `node` of the set (`/wrt/<node>`).
pub fn enclave(node: &str) -> String {
    format!("{ENCLAVE_NAMESPACE}/{node}")
}

/// The test and bench tools that join a secured graph under an enclave of their own (not a
/// node of the set): `graph_watcher` (nodes/examples/graph_watcher.rs), which only watches
/// discovery, so its grant is what ros2-client makes for every node.
pub const TOOLS: [&str; 1] = ["graph_watcher"];

/// The enclaves of the keystore: one per node of [`TABLE`], in its order, then one per
/// [`TOOLS`].
pub fn enclaves() -> Vec<String> {
    nodes().into_iter().chain(TOOLS).map(enclave).collect()
}

/// The nodes of the set, each once, in [`TABLE`]'s order (a node's rows may come in several
/// groups of the table).
fn nodes() -> Vec<&'static str> {
    crate::graph::set_nodes()
}

/// Every endpoint of node `node`, from all its groups of [`TABLE`].
fn endpoints_of(node: &str) -> impl Iterator<Item = &'static Endpoint> {
    TABLE
        .iter()
        .filter(move |n: &&NodeEndpoints| n.node == node)
        .flat_map(|n| n.endpoints)
}

/// What one enclave may publish and subscribe to: DDS topic names, sorted, each once.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Grant {
    /// DDS topics the participant may write.
    pub publish: Vec<String>,
    /// DDS topics the participant may read.
    pub subscribe: Vec<String>,
}

impl Grant {
    fn add(&mut self, e: &Endpoint, names: &Names) -> Result<()> {
        let (publish, subscribe) = crate::graph::dds_topics(e, names)?;
        self.publish.extend(publish);
        self.subscribe.extend(subscribe);
        Ok(())
    }

    fn finish(mut self) -> Grant {
        for list in [&mut self.publish, &mut self.subscribe] {
            list.sort_unstable();
            list.dedup();
        }
        self
    }
}

/// The grant of the node `node` of the set, in namespace `/` under its default name: its own
/// endpoints, those ros2-client makes for every node ([`EVERY_NODE`]) and
/// [`ROS_DISCOVERY_INFO`]. The bag recorder reads the topics it records by default
/// ([`node_set_topics`]); recording others needs a wider permissions document. A tool of
/// [`TOOLS`] has no rows of its own: its grant is [`EVERY_NODE`] and [`ROS_DISCOVERY_INFO`].
///
/// # Errors
/// [`ErrorKind::Name`](crate::ErrorKind::Name) when `node` is neither a node of the set nor a
/// tool, naming it and those there are.
pub fn grant(node: &str) -> Result<Grant> {
    let known: Vec<&str> = nodes().into_iter().chain(TOOLS).collect();
    if !known.contains(&node) {
        return Err(Error::name(
            node,
            format!("is not a node of the set or a tool ({})", known.join(", ")),
        ));
    }
    let names = Names::new("/", node, &[])?;
    let mut g = Grant::default();
    for e in endpoints_of(node) {
        match e.qos {
            // The recorder's readers, one per recorded topic: those it records by default.
            EndpointQos::AsOffered { .. } => {
                for topic in node_set_topics() {
                    g.subscribe.push(format!("rt{topic}"));
                }
            }
            EndpointQos::Fixed(_) => g.add(e, &names)?,
        }
    }
    for e in &EVERY_NODE {
        g.add(e, &names)?;
    }
    g.publish.push(ROS_DISCOVERY_INFO.to_owned());
    g.subscribe.push(ROS_DISCOVERY_INFO.to_owned());
    Ok(g.finish())
}

/// The node of the set (or the tool) whose enclave is `enclave` (`/wrt/<node>`).
///
/// # Errors
/// [`ErrorKind::Name`](crate::ErrorKind::Name) naming `enclave` and the set's enclaves.
pub fn node_of_enclave(enclave: &str) -> Result<&'static str> {
    nodes()
        .into_iter()
        .chain(TOOLS)
        .find(|n| self::enclave(n) == enclave)
        .ok_or_else(|| {
            Error::name(
                enclave,
                format!("is not an enclave of the set ({})", enclaves().join(", ")),
            )
        })
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn topics_xml(out: &mut String, tag: &str, topics: &[String]) {
    if topics.is_empty() {
        return;
    }
    out.push_str(&format!("        <{tag}>\n          <topics>\n"));
    for t in topics {
        out.push_str(&format!("            <topic>{}</topic>\n", escape(t)));
    }
    out.push_str(&format!("          </topics>\n        </{tag}>\n"));
}

/// The permissions document of `enclave` (as sros2's `permissions.xsl` writes it): one grant for
/// the subject `CN=<enclave>`, valid from `not_before` to `not_after` (the certificate's dates,
/// `YYYY-MM-DDTHH:MM:SS` UTC), allowing `grant` on domain `domain`, denying everything else.
pub fn permissions_xml(
    enclave: &str,
    grant: &Grant,
    domain: u16,
    not_before: &str,
    not_after: &str,
) -> String {
    let e = escape(enclave);
    let mut out = String::from(
        "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" \
         xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n  <permissions>\n",
    );
    out.push_str(&format!(
        "    <grant name=\"{e}\">\n      <subject_name>CN={e}</subject_name>\n      <validity>\n        \
         <not_before>{}</not_before>\n        <not_after>{}</not_after>\n      </validity>\n",
        escape(not_before),
        escape(not_after)
    ));
    out.push_str(&format!(
        "      <allow_rule>\n        <domains>\n          <id>{domain}</id>\n        </domains>\n"
    ));
    topics_xml(&mut out, "publish", &grant.publish);
    topics_xml(&mut out, "subscribe", &grant.subscribe);
    out.push_str("      </allow_rule>\n      <default>DENY</default>\n    </grant>\n");
    out.push_str("  </permissions>\n</dds>\n");
    out
}

/// The governance document of domain `domain`: sros2's default (no unauthenticated
/// participants, join access control, encrypted discovery and liveliness, signed RTPS messages,
/// and for every topic discovery and liveliness protection, read and write access control and
/// encrypted metadata and data), byte for byte as `ros2 security create_keystore` writes it
/// (sros2's `policy/defaults/dds/governance.xml` through lxml: no XML declaration, its
/// indentation), so that the governance of a keystore made by sros2 for the same domain is
/// kept as it is, not made again (`tests/ros/test_keystore.py`).
pub fn governance_xml(domain: u16) -> String {
    format!(
        r#"<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
    <domain_access_rules>
        <domain_rule>
            <domains>
              <id>{domain}</id>
            </domains>
            <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
            <enable_join_access_control>true</enable_join_access_control>
            <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
            <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
            <rtps_protection_kind>SIGN</rtps_protection_kind>
            <topic_access_rules>
                <topic_rule>
                    <topic_expression>*</topic_expression>
                    <enable_discovery_protection>true</enable_discovery_protection>
                    <enable_liveliness_protection>true</enable_liveliness_protection>
                    <enable_read_access_control>true</enable_read_access_control>
                    <enable_write_access_control>true</enable_write_access_control>
                    <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
                    <data_protection_kind>ENCRYPT</data_protection_kind>
                </topic_rule>
            </topic_access_rules>
        </domain_rule>
    </domain_access_rules>
</dds>
"#
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;

    #[test]
    fn one_enclave_per_node_of_the_set() {
        assert_eq!(
            enclaves(),
            [
                "/wrt/sim_arm",
                "/wrt/belief_estimator",
                "/wrt/wrt_selector",
                "/wrt/bag_recorder",
                "/wrt/graph_watcher"
            ]
        );
        // the watcher only watches: what every node has, nothing of the set's topics
        let w = grant("graph_watcher").unwrap();
        assert!(w.subscribe.contains(&ROS_DISCOVERY_INFO.to_owned()));
        assert!(w.publish.contains(&"rt/rosout".to_owned()));
        assert!(
            !w.subscribe.iter().any(|t| t.starts_with("rt/wrt/")),
            "{w:?}"
        );
        for e in enclaves() {
            assert_eq!(enclave(node_of_enclave(&e).unwrap()), e);
        }
        let err = node_of_enclave("/wrt/intruder").unwrap_err();
        assert_eq!(err.kind(), ErrorKind::Name);
        assert!(err.to_string().contains("/wrt/intruder"), "{err}");
        assert!(
            grant("intruder")
                .unwrap_err()
                .to_string()
                .contains("sim_arm")
        );
    }

    #[test]
    fn the_estimator_may_not_command_the_arm() {
        let g = grant(crate::estimator::node::NODE_NAME).unwrap();
        assert!(
            g.subscribe
                .contains(&"rt/wrt/trajectory_command".to_owned())
        );
        assert!(!g.publish.contains(&"rt/wrt/trajectory_command".to_owned()));
        assert!(g.publish.contains(&"rt/wrt/belief".to_owned()));
        assert!(
            g.subscribe
                .contains(&"rq/belief_estimator/get_parametersRequest".to_owned())
        );
        assert!(
            g.publish
                .contains(&"rr/belief_estimator/get_parametersReply".to_owned())
        );
        assert!(g.publish.contains(&ROS_DISCOVERY_INFO.to_owned()));
        assert!(g.publish.contains(&"rt/rosout".to_owned()));
        assert!(g.subscribe.contains(&"rt/clock".to_owned()));
    }

    #[test]
    fn every_endpoint_of_a_node_is_granted_and_only_those() {
        use crate::topics::*;
        let g = grant(crate::selector::node::NODE_NAME).unwrap();
        for t in [TRAJECTORY_COMMAND, EXECUTION_STATUS] {
            assert!(g.publish.contains(&format!("rt{t}")), "{t}");
        }
        for t in [BELIEF, CONTACT_OBSERVATION] {
            assert!(g.subscribe.contains(&format!("rt{t}")), "{t}");
        }
        // the action server, the start_episode server and the go_home client
        let action = "/wrt_selector/execute_grasp/_action";
        assert!(g.publish.contains(&format!("rr{action}/send_goalReply")));
        assert!(g.publish.contains(&format!("rt{action}/status")));
        assert!(
            g.subscribe
                .contains(&format!("rq{action}/cancel_goalRequest"))
        );
        assert!(
            g.subscribe
                .contains(&"rq/wrt_selector/start_episodeRequest".to_owned())
        );
        assert!(g.publish.contains(&format!("rq{GO_HOME}Request")));
        assert!(g.subscribe.contains(&format!("rr{GO_HOME}Reply")));
        // nothing the selector does not use
        assert!(!g.subscribe.contains(&format!("rt{WAM_JOINT_STATES}")));
        assert!(!g.publish.contains(&format!("rt{BELIEF}")));
        let mut sorted = g.publish.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted, g.publish);
    }

    #[test]
    fn the_recorder_reads_what_it_records_and_writes_only_its_diagnostics() {
        let g = grant(crate::bag::NODE_NAME).unwrap();
        let own = crate::topics::DIAGNOSTICS;
        for t in node_set_topics() {
            assert!(g.subscribe.contains(&format!("rt{t}")), "{t}");
            assert_eq!(g.publish.contains(&format!("rt{t}")), t == own, "{t}");
        }
    }

    /// Regression: each node's /diagnostics row is a group of its own in the endpoint table;
    /// the enclaves listed each node once per group, and the grants missed the publisher.
    #[test]
    fn every_node_may_publish_its_diagnostics_and_has_one_enclave() {
        let e = enclaves();
        let unique: std::collections::BTreeSet<_> = e.iter().collect();
        assert_eq!(unique.len(), e.len(), "{e:?}");
        for node in nodes() {
            let g = grant(node).unwrap();
            assert!(
                g.publish
                    .contains(&format!("rt{}", crate::topics::DIAGNOSTICS)),
                "{node}"
            );
        }
    }

    #[test]
    fn permissions_document_has_the_grant() {
        let g = Grant {
            publish: vec!["rt/a".into()],
            subscribe: vec!["rt/b&c".into()],
        };
        let x = permissions_xml(
            "/wrt/sim_arm",
            &g,
            7,
            "2026-01-01T00:00:00",
            "2036-01-01T00:00:00",
        );
        for want in [
            "<grant name=\"/wrt/sim_arm\">",
            "<subject_name>CN=/wrt/sim_arm</subject_name>",
            "<not_before>2026-01-01T00:00:00</not_before>",
            "<not_after>2036-01-01T00:00:00</not_after>",
            "<id>7</id>",
            "<publish>\n          <topics>\n            <topic>rt/a</topic>",
            "<subscribe>\n          <topics>\n            <topic>rt/b&amp;c</topic>",
            "<default>DENY</default>",
        ] {
            assert!(x.contains(want), "{want} not in\n{x}");
        }
        assert!(x.find("<publish>") < x.find("<subscribe>"));
        let empty = permissions_xml("/e", &Grant::default(), 0, "a", "b");
        assert!(!empty.contains("<publish>") && !empty.contains("<subscribe>"));
    }

    #[test]
    fn governance_encrypts_discovery_and_data() {
        let x = governance_xml(42);
        for want in [
            "<id>42</id>",
            "<allow_unauthenticated_participants>false",
            "<discovery_protection_kind>ENCRYPT",
            "<data_protection_kind>ENCRYPT",
            "<metadata_protection_kind>ENCRYPT",
            "<enable_read_access_control>true",
            "<enable_write_access_control>true",
        ] {
            assert!(x.contains(want), "{want}");
        }
    }
}
