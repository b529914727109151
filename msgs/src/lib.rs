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
pub mod type_hash;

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
    /// The RIHS01 type hash (REP 2011) of the type, `RIHS01_` and 64 lowercase hex digits, as
    /// rosidl computes it: what rosbag2 stores as `type_description_hash` and what a DDS
    /// endpoint of the type advertises. See [`type_hash`](mod@type_hash).
    const TYPE_HASH: &'static str;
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
    /// The RIHS01 hash of the service type (request, response and event together, see
    /// [`type_hash::TypeDescription::of_service`]): what `ros2 service` tools and the type
    /// description service name it by. Its DDS request and reply topics advertise the hashes
    /// of [`RosService::Request`] and [`RosService::Response`] instead, as rmw does.
    const TYPE_HASH: &'static str;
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
    /// The RIHS01 hashes of the types rosidl derives from the action, which its DDS
    /// endpoints advertise (see [`type_hash::TypeDescription::of_action`]).
    const TYPE_HASHES: ActionTypeHashes;
}

/// The RIHS01 hashes of the five message types rosidl derives from an action `Name`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ActionTypeHashes {
    /// `Name_SendGoal_Request`.
    pub send_goal_request: &'static str,
    /// `Name_SendGoal_Response`.
    pub send_goal_response: &'static str,
    /// `Name_GetResult_Request`.
    pub get_result_request: &'static str,
    /// `Name_GetResult_Response`.
    pub get_result_response: &'static str,
    /// `Name_FeedbackMessage`.
    pub feedback_message: &'static str,
}

impl ActionTypeHashes {
    /// Each hash with the suffix of its type's name, `_SendGoal_Request` first.
    ///
    /// # Example
    /// ```
    /// use wrt_msgs::RosAction;
    /// let parts = wrt_msgs::msg::ExecuteGrasp::TYPE_HASHES.parts();
    /// assert_eq!(parts[4].0, "_FeedbackMessage");
    /// ```
    pub fn parts(&self) -> [(&'static str, &'static str); 5] {
        [
            ("_SendGoal_Request", self.send_goal_request),
            ("_SendGoal_Response", self.send_goal_response),
            ("_GetResult_Request", self.get_result_request),
            ("_GetResult_Response", self.get_result_response),
            ("_FeedbackMessage", self.feedback_message),
        ]
    }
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
    /// As [`RosType::TYPE_HASH`].
    pub type_hash: &'static str,
}

/// One row of [`SERVICES`]: a service type's name and hash, for lookups at run time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServiceEntry {
    /// As [`RosService::TYPE_NAME`].
    pub type_name: &'static str,
    /// As [`RosService::TYPE_HASH`].
    pub type_hash: &'static str,
}

/// One row of [`ACTIONS`]: an action type's name and the hashes of its derived types.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ActionEntry {
    /// As [`RosAction::TYPE_NAME`].
    pub type_name: &'static str,
    /// As [`RosAction::TYPE_HASHES`].
    pub type_hashes: ActionTypeHashes,
}

/// The RIHS01 hash of the message, service half or service named `type_name`
/// (`pkg/msg/Type`, `pkg/srv/Type_Request`, `pkg/srv/Type`), if this crate has it.
///
/// # Example
/// ```
/// assert_eq!(
///     wrt_msgs::type_hash("geometry_msgs/msg/Pose"),
///     Some("RIHS01_d501954e9476cea2996984e812054b68026ae0bfae789d9a10b23daf35cc90fa")
/// );
/// assert!(wrt_msgs::type_hash("std_srvs/srv/Trigger").is_some());
/// assert!(wrt_msgs::type_hash("geometry_msgs/msg/Nope").is_none());
/// ```
pub fn type_hash(type_name: &str) -> Option<&'static str> {
    type_entry(type_name).map(|e| e.type_hash).or_else(|| {
        SERVICES
            .binary_search_by(|e| e.type_name.cmp(type_name))
            .ok()
            .map(|i| SERVICES[i].type_hash)
    })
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
    ros2_client::MessageTypeName::new(T::PACKAGE, T::NAME).with_type_hash(T::TYPE_HASH)
}

/// The `ros2_client` name of a service type, with its halves' hashes (what its request and
/// reply topics advertise), for `create_server` / `create_client`.
#[cfg(feature = "ros2")]
pub fn service_type_name<S: RosService>() -> ros2_client::ServiceTypeName {
    ros2_client::ServiceTypeName::new(S::PACKAGE, S::NAME)
        .with_type_hashes(S::Request::TYPE_HASH, S::Response::TYPE_HASH)
}

/// The `ros2_client` name of an action type, with its derived types' hashes, for
/// `create_action_server` / `create_action_client`.
#[cfg(feature = "ros2")]
pub fn action_type_name<A: RosAction>() -> ros2_client::ActionTypeName {
    let h = A::TYPE_HASHES;
    ros2_client::ActionTypeName::new(A::PACKAGE, A::NAME).with_type_hashes(
        ros2_client::ActionTypeHashes {
            send_goal_request: h.send_goal_request.to_owned(),
            send_goal_response: h.send_goal_response.to_owned(),
            get_result_request: h.get_result_request.to_owned(),
            get_result_response: h.get_result_response.to_owned(),
            feedback_message: h.feedback_message.to_owned(),
        },
    )
}

include!(concat!(env!("OUT_DIR"), "/generated.rs"));
