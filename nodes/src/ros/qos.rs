//! The QoS profiles of the project, named, in one place.

use ros2_client::QosProfile;
use ros2_client::qos::{Durability, History, Reliability, WhenFull};

/// Reliable, volatile, keep the last `depth`: rclpy's default (`depth` 10 there) and what commands
/// and observations use. ros2-client's own default subscription QoS (best effort, depth 1) is not
/// rclpy's, so every endpoint names its profile.
pub fn reliable_volatile(depth: usize) -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// Reliable, transient local, keep the last one: latched state such as the belief, so a late
/// joiner (RViz, a recorder, an executive restarting) gets the latest value at once. A
/// subscriber must ask for transient local too to receive the stored sample.
pub fn transient_local_latched() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

/// Best effort, volatile, keep the last 5: rclpy's `qos_profile_sensor_data`, for high-rate
/// streams where the newest sample matters more than every sample.
pub fn sensor_data() -> QosProfile {
    QosProfile::publisher_default()
        .reliability(Reliability::BestEffort)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 5 })
}
