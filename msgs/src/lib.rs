//! # wrt_msgs: the ROS 2 interfaces of wrt, as serde types
//!
//! The `.msg` files of this package (`msgs/msg/`) and the standard ROS 2 interfaces the project
//! uses (`msgs/std/<package>/{msg,srv}/`, written out as text) and its action (`msgs/action/`) are the single source of truth:
//! the build script parses them ([`idl`]) and generates one serde struct per type, so a field
//! cannot drift from its `.msg`. The same folder is a standard ament interface package that a
//! ROS 2 user builds with colcon.
//!
//! - This package's messages are in [`msg`]: [`msg::TrajectoryCommand`],
//!   [`msg::ContactObservation`], [`msg::Belief`] (over a [`msg::BeliefGrid`]) and
//!   [`msg::ExecutionStatus`]; its action [`msg::ExecuteGrasp`] (one grasp episode, served by
//!   `wrt_selector`) pairs [`msg::ExecuteGraspGoal`], [`msg::ExecuteGraspResult`] and
//!   [`msg::ExecuteGraspFeedback`].
//! - The standard ones keep their package as module: [`std_msgs::Header`],
//!   [`geometry_msgs::Pose2D`], [`sensor_msgs::JointState`],
//!   [`trajectory_msgs::JointTrajectory`], [`visualization_msgs::MarkerArray`],
//!   [`std_srvs::Trigger`], ...
//! - Every type implements [`RosType`] (its ROS type name, its `.msg` text and the full schema
//!   text with nested definitions that rosbag2 stores) and, with the default `ros2` feature,
//!   `ros2_client::Message`.
//! - [`to_cdr`] / [`from_cdr`] give the bytes as they travel (4-byte encapsulation header plus
//!   little-endian CDR), with the encoder rustdds itself uses.
//!
//! ```
//! use wrt_msgs::{RosType, geometry_msgs::Quaternion, to_cdr, from_cdr};
//! let q = Quaternion::default();
//! assert_eq!(q.w, 1.0); // the .msg default
//! assert_eq!(Quaternion::TYPE_NAME, "geometry_msgs/msg/Quaternion");
//! let bytes = to_cdr(&q).unwrap();
//! assert_eq!(from_cdr::<Quaternion>(&bytes).unwrap(), q);
//! ```

#![warn(missing_docs)]

pub mod cdr;
pub mod error;
pub mod idl;
pub mod sample;

pub use cdr::{from_cdr, to_cdr};
pub use error::{Error, ErrorKind, Result};

use serde::Serialize;
use serde::de::DeserializeOwned;

/// What every generated type knows about itself.
///
/// The constants come from the type's `.msg` file; [`RosType::SCHEMA`] is what a rosbag2 MCAP
/// bag stores as the type's `ros2msg` schema.
pub trait RosType:
    Serialize + DeserializeOwned + Clone + std::fmt::Debug + PartialEq + Default + 'static
{
    /// The ROS package, e.g. `geometry_msgs`.
    const PACKAGE: &'static str;
    /// `msg` for messages, `srv` for the halves of a service.
    const INTERFACE: &'static str;
    /// The type's ROS name, e.g. `Pose` or `Trigger_Request`.
    const NAME: &'static str;
    /// The full name as ROS tools print it: `geometry_msgs/msg/Pose`.
    const TYPE_NAME: &'static str;
    /// The type's own `.msg` text (for a service half, its part of the `.srv`).
    const DEFINITION: &'static str;
    /// [`RosType::DEFINITION`] followed, for every nested type (depth first, each once), by a
    /// line of 80 `=`, a line `MSG: pkg/msg/Type` and that type's definition: the rosbag2
    /// `ros2msg` schema format.
    const SCHEMA: &'static str;
}

/// A ROS 2 service: its request and response types and its name.
pub trait RosService {
    /// The request type (`Name_Request` in ROS).
    type Request: RosType;
    /// The response type (`Name_Response` in ROS).
    type Response: RosType;
    /// The ROS package, e.g. `std_srvs`.
    const PACKAGE: &'static str;
    /// The service type's name, e.g. `Trigger`.
    const NAME: &'static str;
    /// The full name: `std_srvs/srv/Trigger`.
    const TYPE_NAME: &'static str;
}

/// A ROS 2 action: its goal, result and feedback types and its name. ros2-client wraps them in
/// the action's services and topics (`SendGoal`, `GetResult`, `FeedbackMessage`).
pub trait RosAction {
    /// The goal type (`Name_Goal` in ROS).
    type Goal: RosType;
    /// The result type (`Name_Result` in ROS).
    type Result: RosType;
    /// The feedback type (`Name_Feedback` in ROS).
    type Feedback: RosType;
    /// The ROS package, e.g. `wrt_msgs`.
    const PACKAGE: &'static str;
    /// The action type's name, e.g. `ExecuteGrasp`.
    const NAME: &'static str;
    /// The full name: `wrt_msgs/action/ExecuteGrasp`.
    const TYPE_NAME: &'static str;
}

/// One row of [`TYPES`]: a type's name, definition and schema, for lookups at run time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TypeEntry {
    /// As [`RosType::TYPE_NAME`].
    pub type_name: &'static str,
    /// As [`RosType::DEFINITION`].
    pub definition: &'static str,
    /// As [`RosType::SCHEMA`].
    pub schema: &'static str,
}

/// The entry of the type named `type_name` (`pkg/msg/Type`), if this crate has it.
///
/// # Example
/// ```
/// let e = wrt_msgs::type_entry("geometry_msgs/msg/Pose").unwrap();
/// assert!(e.schema.contains("MSG: geometry_msgs/msg/Quaternion"));
/// assert!(wrt_msgs::type_entry("geometry_msgs/msg/Nope").is_none());
/// ```
pub fn type_entry(type_name: &str) -> Option<&'static TypeEntry> {
    TYPES
        .binary_search_by(|e| e.type_name.cmp(type_name))
        .ok()
        .map(|i| &TYPES[i])
}

/// The `ros2_client` name of a message type, for `create_topic`.
#[cfg(feature = "ros2")]
pub fn message_type_name<T: RosType>() -> ros2_client::MessageTypeName {
    ros2_client::MessageTypeName::new(T::PACKAGE, T::NAME)
}

/// The `ros2_client` name of a service type, for `create_server` / `create_client`.
#[cfg(feature = "ros2")]
pub fn service_type_name<S: RosService>() -> ros2_client::ServiceTypeName {
    ros2_client::ServiceTypeName::new(S::PACKAGE, S::NAME)
}

/// The `ros2_client` name of an action type, for `create_action_server` / `create_action_client`.
#[cfg(feature = "ros2")]
pub fn action_type_name<A: RosAction>() -> ros2_client::ActionTypeName {
    ros2_client::ActionTypeName::new(A::PACKAGE, A::NAME)
}

include!(concat!(env!("OUT_DIR"), "/generated.rs"));
