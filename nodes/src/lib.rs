//! # wrt_nodes: the ROS 2 nodes of wrt
//!
//! The nodes hold only ROS glue and call the core library `wrt`, which knows nothing of ROS.
//!
//! - [`ros`]: the glue every node shares: the participant (with `ROS_DOMAIN_ID`), `--ros-args`
//!   parsing, params files, typed parameter declarations served over the standard parameter
//!   services, `/rosout` logging, named QoS profiles, clean shutdown on SIGINT / SIGTERM and
//!   matching with a deadline.
//! - [`estimator`]: the `belief_estimator` node: the belief over object poses, updated from each
//!   contact observation, published for the executive and for ROS tools.
//! - [`selector`]: the `wrt_selector` node: the executive running the robust controller on that
//!   belief, one trajectory command at a time, until the goal condition holds.
//! - [`arm_config`]: the arm nodes' parameters naming the configuration files, and the tables
//!   they load (the assembly itself is the core's `experiment::ArmFiles`).
//! - [`sim_arm`]: the `sim_arm` node: the simulated WAM + BH8 with a hidden true object pose,
//!   behind the topics and services a real WAM driver's adapter would offer.
//! - [`wire`]: the one check of each incoming message type and the bounds on what a node
//!   accepts and holds (`docs/limits.md`).
//! - [`bag`]: the rosbag2 MCAP recorder (binary `bag_recorder`).
//! - [`convert`]: the message <-> core conversions several nodes share (stamps, headers, poses,
//!   yaw quaternions, the belief grid).
//! - [`diagnostics`]: `/diagnostics`, each node's status as diagnostic_updater reports it (the
//!   shared publisher and timer, and each node's status as a function of its state).
//! - [`topics`]: every topic and service name of the node set, once, with who publishes and
//!   who subscribes.
//! - [`endpoints`]: every node's topics and services with their QoS, the table `docs/qos.md`
//!   shows.
//! - [`graph`]: the graph a complete node set shows, from those tables, and what a participant
//!   still misses of it (the `graph_watcher` tool, the selector's check before an episode).
//! - [`parameters`]: every node's parameters as `describe_parameters` answers them, the table
//!   `docs/parameters.md` shows.
//! - [`replay`]: a recorded bag fed through the estimator again, each recorded belief checked
//!   (binary `wrt_replay`, also `wrt replay`).
//!
//! Each binary's `main` only sets up (arguments, participant, node) and hands over to a testable
//! `run`.

#![warn(missing_docs)]

pub mod arm_config;
pub mod bag;
pub mod convert;
pub mod diagnostics;
pub mod endpoints;
pub mod error;
pub mod estimator;
pub mod graph;
pub mod keystore;
pub mod parameters;
pub mod replay;
pub mod ros;
pub mod selector;
pub mod sim_arm;
pub mod tf;
pub mod topics;
pub mod wire;

#[cfg(test)]
mod docs_table;

pub use error::{Error, ErrorKind, Result};
