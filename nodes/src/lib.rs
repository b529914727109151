//! # wrt_nodes: the ROS 2 nodes of wrt
//!
//! Node binaries built on `ros2-client` around the core library `wrt`. This part holds the
//! rosbag2 MCAP recorder ([`bag`], binary `bag_recorder`).

#![warn(missing_docs)]

pub mod bag;
