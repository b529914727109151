//! The ROS 2 glue every node shares, in one place.
//!
//! A node's `main` is [`main()`]: [`args::parse`] the command line, [`NodeSetup::new`] (node name,
//! namespace, parameters from the params files and `-p`, checked against the node's
//! [`params::ParamTable`]), [`NodeSetup::create`] (participant with `ROS_DOMAIN_ID`, node with
//! `/rosout` and the standard parameter services, its spinner), then hands the [`RosNode`] to
//! the node's testable `run`, which awaits [`shutdown::signal`] for a clean stop.

pub mod args;
pub mod log;
mod main;
pub mod names;
pub mod node;
pub mod params;
pub mod participant;
pub mod qos;
pub mod security;
pub mod shutdown;

pub use main::{NodeMain, main};
pub use node::{NodeSetup, RosNode, wait_for_match};
