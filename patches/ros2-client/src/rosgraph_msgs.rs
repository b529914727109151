//! Defines message type `Clock`. See [rosgraph_msgs](https://index.ros.org/p/rosgraph_msgs/)
//!
//! A simulator publishes the simulated time as `rosgraph_msgs/msg/Clock` on
//! `/clock`; a node with the `use_sim_time` parameter on takes its time from
//! there.

use serde::{Deserialize, Serialize};

use crate::{builtin_interfaces::Time, message::Message};

/// [Clock](https://github.com/ros2/rcl_interfaces/blob/rolling/rosgraph_msgs/msg/Clock.msg):
/// the simulated time now.
///
/// Its CDR is that of the one [`Time`] it holds (a struct adds no bytes), so
/// it reads the samples of a publisher that writes a bare `Time` as well; the
/// type name is what lets DDS match it with the simulators' publishers.
#[derive(Clone, Copy, Debug, Eq, PartialEq, Serialize, Deserialize)]
pub struct Clock {
  pub clock: Time,
}

impl Message for Clock {}

#[cfg(all(test, feature = "dds"))]
mod tests {
  use rustdds::{CDRSerializerAdapter, no_key::SerializerAdapter};

  use super::*;

  #[test]
  fn clock_is_the_bytes_of_its_time() {
    let time = Time::from_nanos(1_700_000_000_123_456_789);
    let clock = Clock { clock: time };
    let bytes = CDRSerializerAdapter::<Clock>::to_bytes(&clock).unwrap();
    assert_eq!(
      bytes,
      CDRSerializerAdapter::<Time>::to_bytes(&time).unwrap()
    );
    // int32 sec, uint32 nanosec, little-endian
    assert_eq!(
      &bytes[..],
      [1_700_000_000u32.to_le_bytes(), 123_456_789u32.to_le_bytes()].concat()
    );
  }
}
