//! The guarded-move simulator: `guardedExecute` and `traceBack` of the paper, on the WAM +
//! BH8 model of [`crate::robot`] against the fixed bodies of an [`Environment`].
//!
//! A [`Trajectory`] (tool-frame via-points in the robot frame, a finger preshape, whether to
//! close) is executed by a [`Simulator`] as a sequence of guarded moves that stop on the first
//! contact; the [`Execution`] reports the joint angles where the motion stopped and the
//! [`SensorReading`]s (phi and c of the paper), or that it completed, failed on an unsensed
//! contact, or was infeasible. [`SensorNoise`] perturbs what an execution reports, seeded,
//! without changing what happened.
//!
//! - [`sweep`]: exact times of impact of the rigid hand along straight Cartesian segments.
//! - [`links`]: the arm links along the path, sampled with a proven clearance bound.
//! - [`closing`]: closing the fingers until first contact by conservative advancement.

pub mod closing;
mod environment;
mod exact;
mod execute;
pub mod links;
mod noise;
mod reading;
pub mod sweep;
mod trajectory;

pub use environment::Environment;
pub use execute::{Execution, FingerClosing, MotionEnd, Phase, SimConfig, Simulator};
pub use noise::SensorNoise;
pub use reading::SensorReading;
pub use trajectory::Trajectory;
