//! The QoS of the node set, in one place: the named profiles, the endpoint record every node
//! creates its publishers, subscriptions and servers from, and which rclpy profile a user can
//! match each endpoint with.
//!
//! The nodes' endpoint tables ([`crate::endpoints::TABLE`]) are made of [`Endpoint`]s;
//! `docs/qos.md` is that table rendered ([`crate::endpoints::markdown_table`]), checked by a unit
//! test, and `tests/ros/test_qos.py` checks over DDS, from rclpy, every outcome it promises.

use ros2_client::QosProfile;
use ros2_client::qos::{self as rqos, History, WhenFull};

/// Whether every sample is delivered (resent until acknowledged) or only what arrives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reliability {
    /// Resent until acknowledged (rclpy's default).
    Reliable,
    /// Sent once (rclpy's `qos_profile_sensor_data`).
    BestEffort,
}

/// Whether a writer keeps its last samples for subscribers that join later.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Durability {
    /// Only subscribers present at publish time get a sample (rclpy's default).
    Volatile,
    /// The writer keeps its last `depth` samples for late joiners that ask for them ("latched").
    TransientLocal,
}

/// A QoS as this project uses them: reliability, durability and a keep-last depth. The other
/// policies stay at the ROS defaults (no deadline, no lifespan, automatic liveliness), which are
/// rclpy's too.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Qos {
    /// Reliability.
    pub reliability: Reliability,
    /// Durability.
    pub durability: Durability,
    /// History: keep the last `depth` samples.
    pub depth: usize,
}

impl Qos {
    /// The ros2-client profile (reliable writers wait up to ros2-client's default when full).
    pub fn profile(&self) -> QosProfile {
        let p = match self.reliability {
            Reliability::Reliable => {
                QosProfile::publisher_default().reliability_reliable(WhenFull::DEFAULT)
            }
            Reliability::BestEffort => {
                QosProfile::publisher_default().reliability(rqos::Reliability::BestEffort)
            }
        };
        p.durability(match self.durability {
            Durability::Volatile => rqos::Durability::Volatile,
            Durability::TransientLocal => rqos::Durability::TransientLocal,
        })
        .history(History::KeepLast { depth: self.depth })
    }
}

/// Reliable, volatile, keep the last `depth`: rclpy's default (`depth` 10 there) and what commands
/// and observations use. ros2-client's own default subscription QoS (best effort, depth 1) is not
/// rclpy's, so every endpoint names its profile.
pub const fn reliable_volatile(depth: usize) -> Qos {
    Qos {
        reliability: Reliability::Reliable,
        durability: Durability::Volatile,
        depth,
    }
}

/// Reliable, transient local, keep the last `depth`: latched state such as the belief, so a late
/// joiner (RViz, a recorder, an executive restarting) gets the latest value(s) at once. A
/// subscriber must ask for transient local too to receive the stored samples.
pub const fn transient_local(depth: usize) -> Qos {
    Qos {
        reliability: Reliability::Reliable,
        durability: Durability::TransientLocal,
        depth,
    }
}

/// [`transient_local`] keeping only the latest sample.
pub const LATCHED: Qos = transient_local(1);

/// Best effort, volatile, keep the last 5: rclpy's `qos_profile_sensor_data`, for high-rate
/// streams where the newest sample matters more than every sample.
pub const SENSOR_DATA: Qos = Qos {
    reliability: Reliability::BestEffort,
    durability: Durability::Volatile,
    depth: 5,
};

/// What kind of DDS endpoint a node creates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A publisher (a DDS writer).
    Publisher,
    /// A subscription (a DDS reader).
    Subscription,
    /// A service server: a reader of requests and a writer of replies, both with the same QoS.
    Server,
    /// A service client: a writer of requests and a reader of replies, both with the same QoS.
    Client,
    /// An action server: the goal, cancel and result services and the feedback topic with the
    /// endpoint's QoS, the status topic with [`ACTION_STATUS`] (rcl_action's defaults).
    ActionServer,
}

/// The QoS of an action's status topic: rcl_action's `rcl_action_qos_profile_status_default`
/// (reliable, transient local, keep last 1), which rclpy's `ActionClient` asks for.
pub const ACTION_STATUS: Qos = LATCHED;

/// The QoS of an endpoint: fixed, or (the recorder's readers) derived from the publishers found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndpointQos {
    /// This QoS.
    Fixed(Qos),
    /// Reliable only if every discovered publisher offers reliable, transient local only if every
    /// one offers it, keep the last `depth` (see `bag::dds::reader_qos`): it matches any publisher.
    AsOffered {
        /// The keep-last depth.
        depth: usize,
    },
}

/// One endpoint of a node: what the node creates and what a user's rclpy peer must match.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Endpoint {
    /// The name as the node asks for it (absolute, or `~/x` under the node's name); `-r` remaps
    /// and the namespace apply as usual.
    pub name: &'static str,
    /// The ROS type, `pkg/msg/Type` or `pkg/srv/Type`.
    pub type_name: &'static str,
    /// Publisher, subscription or server.
    pub kind: Kind,
    /// Its QoS.
    pub qos: EndpointQos,
}

impl Endpoint {
    /// A publisher of `type_name` on `name`.
    pub const fn publisher(name: &'static str, type_name: &'static str, qos: Qos) -> Endpoint {
        Endpoint {
            name,
            type_name,
            kind: Kind::Publisher,
            qos: EndpointQos::Fixed(qos),
        }
    }

    /// A subscription to `type_name` on `name`.
    pub const fn subscription(name: &'static str, type_name: &'static str, qos: Qos) -> Endpoint {
        Endpoint {
            name,
            type_name,
            kind: Kind::Subscription,
            qos: EndpointQos::Fixed(qos),
        }
    }

    /// The same endpoint keeping the last `depth` samples (the `queue_depth` parameter of the
    /// reliable, volatile subscriptions); an [`EndpointQos::AsOffered`] endpoint keeps its own.
    /// Depth plays no part in matching, so the table's outcomes hold for any depth.
    pub const fn with_depth(self, depth: usize) -> Endpoint {
        let qos = match self.qos {
            EndpointQos::Fixed(q) => EndpointQos::Fixed(Qos { depth, ..q }),
            other => other,
        };
        Endpoint { qos, ..self }
    }

    /// A client of service `type_name` at `name`, with `qos` for requests and replies.
    pub const fn client(name: &'static str, type_name: &'static str, qos: Qos) -> Endpoint {
        Endpoint {
            name,
            type_name,
            kind: Kind::Client,
            qos: EndpointQos::Fixed(qos),
        }
    }

    /// A server of action `type_name` (`pkg/action/Type`) at `name`, with `qos` for its
    /// services and feedback (the status topic has [`ACTION_STATUS`]).
    pub const fn action_server(name: &'static str, type_name: &'static str, qos: Qos) -> Endpoint {
        Endpoint {
            name,
            type_name,
            kind: Kind::ActionServer,
            qos: EndpointQos::Fixed(qos),
        }
    }

    /// A server of service `type_name` at `name`, with `qos` for requests and replies.
    pub const fn server(name: &'static str, type_name: &'static str, qos: Qos) -> Endpoint {
        Endpoint {
            name,
            type_name,
            kind: Kind::Server,
            qos: EndpointQos::Fixed(qos),
        }
    }
}

/// A QoS policy two endpoints can disagree on so that DDS refuses to match them (the names are
/// rclpy's `QoSPolicyKind` names).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Policy {
    /// A reliable reader and a best-effort writer.
    Reliability,
    /// A transient-local reader and a volatile writer.
    Durability,
}

impl Policy {
    /// rclpy's name of the policy (`QoSPolicyKind.RELIABILITY.name`).
    pub fn rclpy_name(self) -> &'static str {
        match self {
            Policy::Reliability => "RELIABILITY",
            Policy::Durability => "DURABILITY",
        }
    }
}

/// The policies on which a reader asking for `requested` refuses a writer offering `offered`
/// (DDS's request-versus-offer rule for the two policies these profiles vary); empty: they match.
pub fn incompatible(offered: Qos, requested: Qos) -> Vec<Policy> {
    let mut out = Vec::new();
    if requested.reliability == Reliability::Reliable
        && offered.reliability == Reliability::BestEffort
    {
        out.push(Policy::Reliability);
    }
    if requested.durability == Durability::TransientLocal
        && offered.durability == Durability::Volatile
    {
        out.push(Policy::Durability);
    }
    out
}

/// An rclpy profile a user reaches for, by the name `tests/ros/test_qos.py` builds it from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UserProfile {
    /// The column heading in `docs/qos.md`, also the key the rclpy test maps to a profile.
    pub name: &'static str,
    /// The profile.
    pub qos: Qos,
}

/// The rclpy profiles a user reaches for: the default (`QoSProfile(depth=10)`, also rclpy's
/// service default), `qos_profile_sensor_data`, and transient local for latched topics
/// (`QoSProfile(depth=1, durability=TRANSIENT_LOCAL)`).
pub const USER_PROFILES: [UserProfile; 3] = [
    UserProfile {
        name: "default",
        qos: reliable_volatile(10),
    },
    UserProfile {
        name: "sensor_data",
        qos: SENSOR_DATA,
    },
    UserProfile {
        name: "transient_local",
        qos: LATCHED,
    },
];

/// Whether an rclpy peer using `user` for the counterpart of `endpoint` (a subscription to a
/// publisher, a publisher to a subscription, a client of a server with `user` both ways) is
/// matched: `Ok(())`, or the policies DDS refuses on. `None` for a server and a profile other
/// than the default, which is the only one rclpy's clients use. `None` too for a client and an
/// action server: their counterparts (a service server, an `ActionClient`) take the QoS rcl
/// gives them, which the endpoint's QoS is.
pub fn user_outcome(endpoint: &Endpoint, user: &UserProfile) -> Option<Result<(), Vec<Policy>>> {
    let ours = match endpoint.qos {
        EndpointQos::Fixed(q) => q,
        // Built from what the publishers offer, so it matches every one of them.
        EndpointQos::AsOffered { .. } => return Some(Ok(())),
    };
    let refused = match endpoint.kind {
        Kind::Publisher => incompatible(ours, user.qos),
        Kind::Subscription => incompatible(user.qos, ours),
        Kind::Client | Kind::ActionServer => return None,
        Kind::Server => {
            if user.name != USER_PROFILES[0].name {
                return None;
            }
            let mut both = incompatible(user.qos, ours);
            both.extend(incompatible(ours, user.qos));
            both.dedup();
            both
        }
    };
    Some(if refused.is_empty() {
        Ok(())
    } else {
        Err(refused)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn request_versus_offer() {
        let rel = reliable_volatile(10);
        assert!(incompatible(rel, rel).is_empty());
        assert!(
            incompatible(rel, SENSOR_DATA).is_empty(),
            "best effort reads reliable"
        );
        assert!(
            incompatible(LATCHED, rel).is_empty(),
            "volatile reads latched"
        );
        assert_eq!(incompatible(SENSOR_DATA, rel), [Policy::Reliability]);
        assert_eq!(incompatible(rel, LATCHED), [Policy::Durability]);
        assert_eq!(
            incompatible(SENSOR_DATA, LATCHED),
            [Policy::Reliability, Policy::Durability]
        );
    }

    #[test]
    fn user_outcomes_follow_the_direction() {
        let [default, sensor, latched] = USER_PROFILES;
        let sub = Endpoint::subscription("/a", "std_msgs/msg/String", LATCHED);
        assert_eq!(
            user_outcome(&sub, &default),
            Some(Err(vec![Policy::Durability]))
        );
        assert_eq!(user_outcome(&sub, &latched), Some(Ok(())));
        let publ = Endpoint::publisher("/a", "std_msgs/msg/String", LATCHED);
        assert_eq!(user_outcome(&publ, &default), Some(Ok(())));
        assert_eq!(user_outcome(&publ, &sensor), Some(Ok(())));
        let srv = Endpoint::server("/s", "std_srvs/srv/Trigger", reliable_volatile(10));
        assert_eq!(user_outcome(&srv, &default), Some(Ok(())));
        assert_eq!(user_outcome(&srv, &sensor), None);
    }

    #[test]
    fn profiles_carry_every_policy() {
        let p = LATCHED.profile();
        assert_eq!(p.durability, rqos::Durability::TransientLocal);
        assert!(matches!(p.reliability, rqos::Reliability::Reliable { .. }));
        assert_eq!(p.history, History::KeepLast { depth: 1 });
        let p = SENSOR_DATA.profile();
        assert_eq!(p.reliability, rqos::Reliability::BestEffort);
        assert_eq!(p.durability, rqos::Durability::Volatile);
        assert_eq!(p.history, History::KeepLast { depth: 5 });
    }
}
