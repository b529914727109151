//! # wrt: robust belief-based execution of world-relative trajectories
//!
//! An implementation of Hsiao, Lozano-Pérez and Kaelbling, "Robust Belief-Based Execution of
//! Manipulation Programs" (WAFR 2008). The robot keeps a [`belief::Belief`] over the pose of the
//! object it must grasp, executes world-relative trajectories placed at the most likely pose, and
//! updates the belief from the contacts its guarded moves report. The [`policy`] module holds the
//! decision rules: the belief pre-image test, the failure probability and the information gain.
//!
//! The library knows nothing of ROS; the node binaries in `nodes/` only call it.
//!
//! Units follow REP 103: metres, radians. Entropies are in nats.

#![warn(missing_docs)]

pub mod belief;
pub mod bench;
pub mod config;
pub mod error;
pub mod experiment;
pub mod generate;
pub mod model;
pub mod policy;
pub mod probe;
pub mod render;
pub mod robot;
pub mod shipped;
pub mod sim;
pub mod world;
pub mod wrt;

pub use error::{Error, ErrorKind, Result};
