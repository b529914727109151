//! From a parsed command line to a running node: names, parameters, participant, spinner.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use ros2_client::action::{ActionServer, ActionServerQosPolicies};
use ros2_client::dds::rustdds::DomainParticipant;
use ros2_client::{Client, Publisher, Server, ServiceMapping, Subscription};
use ros2_client::{
    Context, Message, Name, Node, NodeName, NodeOptions, ParameterValue, QosProfile,
};
use serde::Serialize;
use wrt_msgs::{
    RosAction, RosService, RosType, action_type_name, message_type_name, service_type_name,
};

use super::args::{CommandLine, LogLevel};
use super::log::Logger;
use super::names::Names;
use super::params::{ParamTable, Params, read_params_file};
use super::qos::{ACTION_STATUS, Endpoint, EndpointQos, Kind};
use crate::{Error, Result};

/// Everything a node needs before it touches DDS, checked: names, parameters, log level.
#[derive(Debug, Clone)]
pub struct NodeSetup {
    /// The node's names and remaps.
    pub names: Names,
    /// The node's parameter declarations.
    pub table: ParamTable,
    /// The start-up parameter values (defaults < params files < `-p`).
    pub params: Params,
    /// The console and `/rosout` level.
    pub log_level: LogLevel,
    /// The arguments outside `--ros-args`.
    pub user_args: Vec<String>,
    /// `--enclave`: the SROS2 enclave asked for on the command line.
    pub enclave: Option<String>,
}

impl NodeSetup {
    /// Resolves the command line for a node whose default name is `default_name`.
    ///
    /// # Errors
    /// [`ErrorKind::Name`](crate::ErrorKind::Name) for a bad name or remap,
    /// [`ErrorKind::ParamsFile`](crate::ErrorKind::ParamsFile) for a params file that cannot be
    /// read, [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) for an undeclared or invalid
    /// value.
    pub fn new(default_name: &str, table: ParamTable, line: &CommandLine) -> Result<NodeSetup> {
        let ros = &line.ros;
        let names = Names::new(
            ros.namespace.as_deref().unwrap_or("/"),
            ros.node_name.as_deref().unwrap_or(default_name),
            &ros.remaps,
        )?;
        let fqn = names.fully_qualified();
        let mut layers = Vec::new();
        for file in &ros.params_files {
            layers.extend(read_params_file(Path::new(file), &fqn)?);
        }
        layers.extend(ros.params.iter().cloned());
        let params = table.resolve(layers)?;
        Ok(NodeSetup {
            names,
            table,
            params,
            log_level: ros.log_level.unwrap_or(LogLevel::Info),
            user_args: line.user.clone(),
            enclave: ros.enclave.clone(),
        })
    }

    /// Creates the node on `ctx` with `/rosout` and the standard parameter services (list, get,
    /// set, describe from rclpy or `ros2 param`), and spawns its spinner on the current tokio
    /// runtime. Each parameter is declared with its table row's descriptor
    /// ([`ParamSpec::descriptor`](super::params::ParamSpec::descriptor)), which
    /// `describe_parameters` answers and ros2-client checks sets against (read-only, type, range);
    /// the table then checks the rest (finite, non-empty, one of).
    ///
    /// # Errors
    /// [`ErrorKind::Ros`](crate::ErrorKind::Ros) when the node cannot be created.
    ///
    /// # Panics
    /// Outside a tokio runtime (the spinner is spawned on it).
    pub fn create(self, ctx: &Context) -> Result<RosNode> {
        let started = Arc::new(AtomicBool::new(false));
        let table = self.table.clone();
        let running = started.clone();
        let mut options = NodeOptions::new()
            .enable_rosout(true)
            .start_parameter_services(true)
            .parameter_validator(Box::new(move |name, value| {
                // The store runs the validator on the start-up values too; read-only ones pass then.
                table.validate(name, value, !running.load(Ordering::SeqCst))
            }));
        for (name, value) in self.params.values() {
            options = match self.table.spec(name) {
                Some(spec) => options.declare_parameter_with_descriptor(
                    name,
                    value.clone(),
                    spec.descriptor(),
                ),
                // `use_sim_time` from the command line: ros2-client describes it.
                None => options.declare_parameter(name, value.clone()),
            };
        }
        let node_name = NodeName::new(self.names.namespace(), self.names.node())
            .map_err(|e| Error::name(self.names.fully_qualified(), format!("{e:?}")))?;
        let mut node = ctx
            .new_node(node_name, options)
            .map_err(|e| Error::ros(format!("node {}", self.names.fully_qualified()), e))?;
        started.store(true, Ordering::SeqCst);
        let spinner = node.spinner().map_err(|e| Error::ros("node spinner", e))?;
        tokio::spawn(spinner.spin());
        let log = Logger::new(node.logging_handle(), self.log_level);
        Ok(RosNode {
            node,
            participant: ctx.domain_participant(),
            names: self.names,
            table: self.table,
            log,
            user_args: self.user_args,
        })
    }
}

/// A running node: the ros2-client node (spinning), its names, parameters and logger.
pub struct RosNode {
    /// The ros2-client node.
    pub node: Node,
    /// The DDS participant the node is on (what SEDP reported, for [`RosNode::missing`]).
    participant: DomainParticipant,
    /// Its names and remaps.
    pub names: Names,
    /// Its parameter declarations.
    pub table: ParamTable,
    /// Its logger (`/rosout` and console).
    pub log: Logger,
    /// The arguments outside `--ros-args`.
    pub user_args: Vec<String>,
}

impl std::fmt::Debug for RosNode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RosNode")
            .field("names", &self.names)
            .finish_non_exhaustive()
    }
}

impl RosNode {
    /// The DDS topic of `M` at `name` (resolved and remapped) with `qos`, advertising `M`'s
    /// type hash (ros2-client puts it into the endpoints' USER_DATA, as rmw does).
    fn topic<M: RosType>(
        &mut self,
        name: &str,
        qos: &QosProfile,
    ) -> Result<ros2_client::dds::rustdds::Topic> {
        let (full, parsed) = self.ros_name(name)?;
        self.node
            .create_topic(&parsed, message_type_name::<M>(), qos)
            .map_err(|e| Error::ros(format!("topic {full}"), e))
    }

    /// What of `want` this node's participant does not see yet ([`crate::graph::missing`] over
    /// the nodes other participants announced and the endpoints SEDP reported); empty when the
    /// graph is complete.
    pub fn missing(&self, want: &[crate::graph::Expected]) -> Vec<String> {
        crate::graph::missing(
            want,
            &self.node.discovered_nodes(),
            &self.participant.discovered_readers(),
            &self.participant.discovered_writers(),
        )
    }

    /// `name` resolved under the node's namespace and remaps, as text and as ros2-client's name.
    fn ros_name(&self, name: &str) -> Result<(String, Name)> {
        let full = self.names.resolve(name)?;
        let parsed = Name::parse(&full).map_err(|e| Error::name(&full, format!("{e:?}")))?;
        Ok((full, parsed))
    }

    /// Checks that `endpoint` is a `kind` of `type_name` with a fixed QoS, and returns that QoS:
    /// the node's code and its endpoint table must agree (the table is what docs/qos.md shows).
    fn check(endpoint: &Endpoint, kind: Kind, type_name: &str) -> Result<QosProfile> {
        let what = format!("endpoint {}", endpoint.name);
        if endpoint.kind != kind {
            return Err(Error::invalid(
                what,
                format!(
                    "the table says {:?}, the node creates a {kind:?}",
                    endpoint.kind
                ),
            ));
        }
        if endpoint.type_name != type_name {
            return Err(Error::invalid(
                what,
                format!(
                    "the table says type {}, the node uses {type_name}",
                    endpoint.type_name
                ),
            ));
        }
        match endpoint.qos {
            EndpointQos::Fixed(q) => Ok(q.profile()),
            EndpointQos::AsOffered { .. } => Err(Error::invalid(
                what,
                "a QoS taken from the publishers is not made here",
            )),
        }
    }

    /// A publisher of `M` on `endpoint`'s topic (resolved and remapped) with its QoS.
    ///
    /// # Errors
    /// [`ErrorKind::Invalid`](crate::ErrorKind::Invalid) when `endpoint` is not a publisher of
    /// `M`, [`ErrorKind::Name`](crate::ErrorKind::Name) for a bad name,
    /// [`ErrorKind::Ros`](crate::ErrorKind::Ros) when DDS refuses.
    pub fn publisher<M: RosType + Message>(&mut self, endpoint: &Endpoint) -> Result<Publisher<M>> {
        let qos = Self::check(endpoint, Kind::Publisher, M::TYPE_NAME)?;
        let name = endpoint.name;
        let topic = self.topic::<M>(name, &qos)?;
        self.node
            .create_publisher(&topic, Some(qos))
            .map_err(|e| Error::ros(format!("publisher on {name}"), e))
    }

    /// A subscription to `M` on `endpoint`'s topic (resolved and remapped) with its QoS.
    ///
    /// # Errors
    /// As [`RosNode::publisher`].
    pub fn subscription<M: RosType + Message + 'static>(
        &mut self,
        endpoint: &Endpoint,
    ) -> Result<Subscription<M>> {
        let qos = Self::check(endpoint, Kind::Subscription, M::TYPE_NAME)?;
        let name = endpoint.name;
        let topic = self.topic::<M>(name, &qos)?;
        self.node
            .create_subscription(&topic, Some(qos))
            .map_err(|e| Error::ros(format!("subscription to {name}"), e))
    }

    /// A server of service `S` at `endpoint`'s name (resolved and remapped), with its QoS for
    /// requests and replies, in the request/reply mapping of ROS 2 since Dashing.
    ///
    /// # Errors
    /// As [`RosNode::publisher`].
    pub fn server<S: RosService>(
        &mut self,
        endpoint: &Endpoint,
    ) -> Result<Server<S::Request, S::Response>>
    where
        S::Request: Message,
        S::Response: Message,
    {
        let qos = Self::check(endpoint, Kind::Server, S::TYPE_NAME)?;
        let (full, parsed) = self.ros_name(endpoint.name)?;
        self.node
            .create_server::<S::Request, S::Response>(
                ServiceMapping::Enhanced,
                &parsed,
                &service_type_name::<S>(),
                qos.clone(),
                qos,
            )
            .map_err(|e| Error::ros(format!("service server {full}"), e))
    }

    /// A client of service `S` at `endpoint`'s name (resolved and remapped), with its QoS for
    /// requests and replies, in the request/reply mapping of ROS 2 since Dashing.
    ///
    /// # Errors
    /// As [`RosNode::publisher`].
    pub fn client<S: RosService>(
        &mut self,
        endpoint: &Endpoint,
    ) -> Result<Client<S::Request, S::Response>>
    where
        S::Request: Message,
        S::Response: Message,
    {
        let qos = Self::check(endpoint, Kind::Client, S::TYPE_NAME)?;
        let (full, parsed) = self.ros_name(endpoint.name)?;
        self.node
            .create_client::<S::Request, S::Response>(
                ServiceMapping::Enhanced,
                &parsed,
                &service_type_name::<S>(),
                qos.clone(),
                qos,
            )
            .map_err(|e| Error::ros(format!("service client {full}"), e))
    }

    /// A server of action `A` at `endpoint`'s name (resolved and remapped): its services and
    /// feedback with the endpoint's QoS, its status with [`ACTION_STATUS`], as rcl_action
    /// makes them.
    ///
    /// # Errors
    /// As [`RosNode::publisher`].
    pub fn action_server<A: RosAction>(
        &mut self,
        endpoint: &Endpoint,
    ) -> Result<ActionServer<A::Goal, A::Result, A::Feedback>>
    where
        A::Goal: Message,
        A::Result: Message,
        A::Feedback: Message,
    {
        let qos = Self::check(endpoint, Kind::ActionServer, A::TYPE_NAME)?;
        let (full, parsed) = self.ros_name(endpoint.name)?;
        let policies = ActionServerQosPolicies {
            goal_service: qos.clone(),
            result_service: qos.clone(),
            cancel_service: qos.clone(),
            feedback_publisher: qos,
            status_publisher: ACTION_STATUS.profile(),
        };
        self.node
            .create_action_server::<A::Goal, A::Result, A::Feedback>(
                ServiceMapping::Enhanced,
                &parsed,
                &action_type_name::<A>(),
                policies,
            )
            .map_err(|e| Error::ros(format!("action server {full}"), e))
    }

    /// Publishes `m` on `publisher` (of `topic`). A failure is logged as an error on `/rosout`
    /// and the node goes on, as it does for a sample lost on the way.
    pub async fn publish<M: Message + Serialize + std::fmt::Debug>(
        &self,
        publisher: &Publisher<M>,
        topic: &str,
        m: M,
    ) {
        if let Err(e) = publisher.async_publish(m).await {
            self.log
                .error(&format!("publishing on {topic} failed: {e:?}"));
        }
    }

    /// The current value of parameter `name` (set at start or through the parameter services).
    pub fn param(&self, name: &str) -> Option<ParameterValue> {
        self.node.get_parameter(name)
    }

    /// The current values of every declared parameter, typed (see [`ParamTable::current`]).
    pub fn params(&self) -> Params {
        self.table.current(|name| self.param(name))
    }
}

/// Waits until `matched()` holds, checking every 20 ms, for at most `within`: returns whether
/// it did. For "the executive's subscriber is there" before a volatile publish, instead of a fixed
/// sleep: e.g. `wait_for_match(d, || publisher.get_subscription_count(&node) > 0)`.
pub async fn wait_for_match(within: Duration, mut matched: impl FnMut() -> bool) -> bool {
    let deadline = tokio::time::Instant::now() + within;
    loop {
        if matched() {
            return true;
        }
        if tokio::time::Instant::now() >= deadline {
            return false;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;
    use crate::ros::args::parse;
    use crate::ros::params::{ParamKind, ParamRange, ParamSpec};

    fn table() -> ParamTable {
        ParamTable::new(vec![ParamSpec {
            name: "n",
            kind: ParamKind::Integer,
            default: ParameterValue::Integer(1),
            range: ParamRange::Integer { from: 0, to: 9 },
            description: "a number",
            read_only: false,
        }])
        .unwrap()
    }

    #[test]
    fn setup_layers_file_then_command_line() {
        let dir = std::env::temp_dir().join(format!("wrt_nodes_setup_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("p.yaml");
        std::fs::write(&f, "/**/est:\n  ros__parameters:\n    n: 4\n").unwrap();
        let f = f.to_str().unwrap().to_owned();
        let line = parse(
            [
                "x",
                "--ros-args",
                "-r",
                "__ns:=/wrt",
                "--params-file",
                &f,
                "-r",
                "__node:=est",
            ]
            .map(String::from),
        )
        .unwrap();
        let s = NodeSetup::new("default", table(), &line).unwrap();
        assert_eq!(s.names.fully_qualified(), "/wrt/est");
        assert_eq!(s.params.i64("n").unwrap(), 4);
        assert_eq!(s.user_args, ["x"]);
        let line =
            parse(["--ros-args", "-p", "n:=7", "--params-file", &f].map(String::from)).unwrap();
        let s = NodeSetup::new("est", table(), &line).unwrap();
        assert_eq!(
            s.params.i64("n").unwrap(),
            7,
            "-p wins over the file whatever the order"
        );
        let line = parse(["--ros-args", "-p", "n:=70"].map(String::from)).unwrap();
        let e = NodeSetup::new("est", table(), &line).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Parameter);
        assert!(e.to_string().contains("\"n\""), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[tokio::test(flavor = "current_thread")]
    async fn wait_for_match_has_a_deadline() {
        assert!(!wait_for_match(Duration::from_millis(60), || false).await);
        let mut calls = 0;
        assert!(
            wait_for_match(Duration::from_secs(1), || {
                calls += 1;
                calls == 3
            })
            .await
        );
    }
}
