//! RIHS01 type hashes (REP 2011) on DDS endpoints.
//!
//! Since Iron, every DDS endpoint that rmw makes for a ROS 2 type carries the type's RIHS01
//! hash in its USER_DATA QoS, as `typehash=RIHS01_<64 hex digits>;` (rmw_dds_common,
//! `encode_type_hash_for_user_data_qos`). rclpy, `ros2 topic info --verbose` and rosbag2 read
//! it from there; an endpoint without it shows the hash `INVALID`.
//!
//! The hash of a type belongs to its name here: [`MessageTypeName::with_type_hash`],
//! [`ServiceTypeName::with_type_hashes`] and [`ActionTypeName::with_type_hashes`] attach it, and
//! every endpoint ros2-client makes from such a name advertises it. As rmw_fastrtps and
//! rmw_cyclonedds do, a service's request topic carries the `_Request` type's hash and its
//! reply topic the `_Response` type's (not the hash of the service type), and an action's
//! parts carry those of its `_SendGoal_Request`, `_SendGoal_Response`, `_GetResult_Request`,
//! `_GetResult_Response` and `_FeedbackMessage` types, and of `action_msgs`' `CancelGoal` halves
//! and `GoalStatusArray`.
//!
//! The interfaces ros2-client itself uses (the `/rosout` publisher, `/parameter_events`, the
//! parameter services, `/clock`, `ros_discovery_info` and the action's `action_msgs` parts)
//! get their hashes from the constants below. A hash depends on the distribution's type
//! descriptions; these are Kilted's, so they are advertised only with the `kilted` feature
//! (and the later distributions that imply it). Without it, those endpoints carry no hash,
//! as before.
//!
//! [`MessageTypeName::with_type_hash`]: crate::MessageTypeName::with_type_hash
//! [`ServiceTypeName::with_type_hashes`]: crate::ServiceTypeName::with_type_hashes
//! [`ActionTypeName::with_type_hashes`]: crate::ActionTypeName::with_type_hashes

#[cfg(feature = "dds")]
use rustdds::{policy::UserData, QosPolicies};

/// The USER_DATA of an endpoint of a type with hash `type_hash`, in rmw's form:
/// `typehash=<type_hash>;`.
///
/// # Example
/// ```
/// let u = ros2_client::type_hash::user_data("RIHS01_00");
/// assert_eq!(u.value, b"typehash=RIHS01_00;");
/// ```
#[cfg(feature = "dds")]
pub fn user_data(type_hash: &str) -> UserData {
  UserData {
    value: format!("typehash={type_hash};").into_bytes(),
  }
}

/// `qos` with the USER_DATA of `type_hash`, if there is one; else `qos` as it is.
#[cfg(feature = "dds")]
pub(crate) fn with_type_hash(qos: QosPolicies, type_hash: Option<&str>) -> QosPolicies {
  match type_hash {
    Some(h) => qos.with_user_data(user_data(h)),
    None => qos,
  }
}

/// `hash` with the `kilted` feature, else `None` (see the module's documentation).
const fn kilted(hash: &'static str) -> Option<&'static str> {
  if cfg!(feature = "kilted") {
    Some(hash)
  } else {
    None
  }
}

// Taken from rosidl's type descriptions of the Kilted packages (the `type_hashes` of
// `share/<package>/<kind>/<Type>.json`), and checked over DDS against rclpy's endpoints of
// the same types.

/// `rcl_interfaces/msg/Log` (`/rosout`).
pub const LOG: Option<&str> =
  kilted("RIHS01_e28ce254ca8abc06abf92773b74602cdbf116ed34fbaf294fb9f81da9f318eac");
/// `rcl_interfaces/msg/ParameterEvent` (`/parameter_events`).
pub const PARAMETER_EVENT: Option<&str> =
  kilted("RIHS01_043e627780fcad87a22d225bc2a037361dba713fca6a6b9f4b869a5aa0393204");
/// `rosgraph_msgs/msg/Clock` (`/clock`).
pub const CLOCK: Option<&str> =
  kilted("RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564");
/// `rmw_dds_common/msg/ParticipantEntitiesInfo` (`ros_discovery_info`).
pub const PARTICIPANT_ENTITIES_INFO: Option<&str> =
  kilted("RIHS01_91a0593bacdcc50ea9bdcf849a938b128412cc1ea821245c663bcd26f83c295e");
/// `action_msgs/msg/GoalStatusArray` (an action's `status`).
pub const GOAL_STATUS_ARRAY: Option<&str> =
  kilted("RIHS01_6c1684b00f177d37438febe6e709fc4e2b0d4248dca4854946f9ed8b30cda83e");
/// `action_msgs/srv/CancelGoal`: `_Request`, `_Response` (an action's `cancel_goal`).
pub const CANCEL_GOAL: Option<(&str, &str)> = pair(
  "RIHS01_3d3c84653c1f96918086887e1dcb236faec88b81a5b14fd4cf4840065bcdf8af",
  "RIHS01_35e682cf3f510e83c70a82a4aac888496dedee56773bf9d8e5e0aa81f9e1c960",
);
/// `rcl_interfaces/srv/GetParameters`: `_Request`, `_Response`.
pub const GET_PARAMETERS: Option<(&str, &str)> = pair(
  "RIHS01_135a9e1c3d7cebef792f6687d7ddf99949b21a0bd9a320d863a9110a3f5cf4d6",
  "RIHS01_9fa773b46e39cc5d02db6224d8fd520bb9caeeffc2b27c96c1e59431baba9f2a",
);
/// `rcl_interfaces/srv/GetParameterTypes`: `_Request`, `_Response`.
pub const GET_PARAMETER_TYPES: Option<(&str, &str)> = pair(
  "RIHS01_87d7ec5ef545d4daa289d500025d31fb2437bc8b8365ca367161c4dac4be33fd",
  "RIHS01_ac1335dce67c478e669434f6ac2fbff34fcd529580f272d3006785ba8b54e47f",
);
/// `rcl_interfaces/srv/SetParameters`: `_Request`, `_Response`.
pub const SET_PARAMETERS: Option<(&str, &str)> = pair(
  "RIHS01_130d46386b7e84ea9ecf60608a4d83cbe5e5cb7c6cc5b712b7a4e3a6c254e932",
  "RIHS01_7a0e8140a0b8d98308fa81a5403a766e610af29a239caf54b7553227906fc266",
);
/// `rcl_interfaces/srv/SetParametersAtomically`: `_Request`, `_Response`.
pub const SET_PARAMETERS_ATOMICALLY: Option<(&str, &str)> = pair(
  "RIHS01_db0bd950ed5ed867a0e90b225e44dea382d762c0762ff3e0ee842190042a59e5",
  "RIHS01_31b1a38c5b0b9d893ee24da45f69638f4561c78461d82d52750f429b534502b8",
);
/// `rcl_interfaces/srv/ListParameters`: `_Request`, `_Response`.
pub const LIST_PARAMETERS: Option<(&str, &str)> = pair(
  "RIHS01_a1b0b5d6b967a5b8ac5bc8563c3ea678f349e312a6a4967227c5a96bc5ce38df",
  "RIHS01_31b937b82de3612426be79f231e386259f97e8dc843e3f2845288b4bfa296bdd",
);
/// `rcl_interfaces/srv/DescribeParameters`: `_Request`, `_Response`.
pub const DESCRIBE_PARAMETERS: Option<(&str, &str)> = pair(
  "RIHS01_05dd1c2bc87dec2627105c8070d6f9725c781a4f2ab852975bf105462b82b644",
  "RIHS01_ad6747319613c6131589e062e095b469a46cc764f7d0f12a001a49e6cd893995",
);

const fn pair(
  request: &'static str,
  response: &'static str,
) -> Option<(&'static str, &'static str)> {
  if cfg!(feature = "kilted") {
    Some((request, response))
  } else {
    None
  }
}

#[cfg(test)]
mod tests {
  use super::*;

  fn well_formed(h: &str) -> bool {
    h.len() == 7 + 64
      && h.starts_with("RIHS01_")
      && h[7..]
        .bytes()
        .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
  }

  #[test]
  fn every_constant_is_a_well_formed_rihs01_hash_or_none_before_kilted() {
    let single = [
      LOG,
      PARAMETER_EVENT,
      CLOCK,
      PARTICIPANT_ENTITIES_INFO,
      GOAL_STATUS_ARRAY,
    ];
    let pairs = [
      CANCEL_GOAL,
      GET_PARAMETERS,
      GET_PARAMETER_TYPES,
      SET_PARAMETERS,
      SET_PARAMETERS_ATOMICALLY,
      LIST_PARAMETERS,
      DESCRIBE_PARAMETERS,
    ];
    let all: Vec<Option<&str>> = single
      .into_iter()
      .chain(
        pairs
          .into_iter()
          .flat_map(|p| [p.map(|p| p.0), p.map(|p| p.1)]),
      )
      .collect();
    for h in &all {
      match h {
        Some(h) => assert!(cfg!(feature = "kilted") && well_formed(h), "{h}"),
        None => assert!(!cfg!(feature = "kilted")),
      }
    }
    let mut distinct: Vec<_> = all.iter().flatten().collect();
    distinct.sort();
    distinct.dedup();
    assert_eq!(
      distinct.len(),
      if cfg!(feature = "kilted") {
        all.len()
      } else {
        0
      }
    );
  }

  #[cfg(feature = "dds")]
  #[test]
  fn user_data_is_rmws_form_and_absent_without_a_hash() {
    assert_eq!(user_data("RIHS01_ab").value, b"typehash=RIHS01_ab;");
    let qos = QosPolicies::qos_none();
    assert_eq!(with_type_hash(qos.clone(), None), qos);
    assert_eq!(
      with_type_hash(qos, Some("RIHS01_ab")).user_data(),
      Some(user_data("RIHS01_ab"))
    );
  }
}
