//! A Rust ros2-client node that talks to rclpy in `tests/ros/test_ros2_client.py`.
//!
//! It publishes the example `ContactObservation` on `/wrt/from_rust` every 100 ms until a
//! `Belief` arrives on `/wrt/from_python`, then prints that belief re-encoded as
//! `TYPE_NAME <TAB> HEX` and exits (exit 1 after 20 s without one). It runs only inside
//! `launch-scripts/isolate` (it checks `WRT_NETNS`) and uses `ROS_DOMAIN_ID`.

#![warn(missing_docs)]

use std::process::ExitCode;
use std::time::{Duration, Instant};

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, ContextOptions, Name, NodeName, NodeOptions, QosProfile};
use wrt_msgs::msg::{Belief, ContactObservation};
use wrt_msgs::{RosType, message_type_name, to_cdr};

#[allow(dead_code)] // shared with cdr_dump, which uses every value
mod values;

/// rclpy's default QoS: reliable, volatile, keep last 10.
fn rclpy_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

fn run() -> Result<String, String> {
    if std::env::var_os("WRT_NETNS").is_none() {
        return Err("refusing to open DDS outside launch-scripts/isolate (WRT_NETNS unset)".into());
    }
    let domain: u16 = std::env::var("ROS_DOMAIN_ID")
        .map_err(|_| "ROS_DOMAIN_ID unset".to_owned())?
        .parse()
        .map_err(|e| format!("ROS_DOMAIN_ID: {e}"))?;
    let ctx = Context::with_options(ContextOptions::new().domain_id(domain))
        .map_err(|e| format!("context: {e:?}"))?;
    let mut node = ctx
        .new_node(
            NodeName::new("/wrt_test", "rust_peer").map_err(|e| format!("{e:?}"))?,
            NodeOptions::new(),
        )
        .map_err(|e| format!("node: {e:?}"))?;
    let qos = rclpy_qos();
    let out_topic = node
        .create_topic(
            &Name::new("/wrt", "from_rust").map_err(|e| format!("{e:?}"))?,
            message_type_name::<ContactObservation>(),
            &qos,
        )
        .map_err(|e| format!("topic: {e:?}"))?;
    let in_topic = node
        .create_topic(
            &Name::new("/wrt", "from_python").map_err(|e| format!("{e:?}"))?,
            message_type_name::<Belief>(),
            &qos,
        )
        .map_err(|e| format!("topic: {e:?}"))?;
    let publisher = node
        .create_publisher::<ContactObservation>(&out_topic, Some(qos.clone()))
        .map_err(|e| format!("publisher: {e:?}"))?;
    let subscription = node
        .create_subscription::<Belief>(&in_topic, Some(qos))
        .map_err(|e| format!("subscription: {e:?}"))?;

    let contact = values::examples().contact;
    let deadline = Instant::now() + Duration::from_secs(20);
    while Instant::now() < deadline {
        publisher
            .publish(contact.clone())
            .map_err(|e| format!("publish: {e:?}"))?;
        let until = Instant::now() + Duration::from_millis(100);
        while Instant::now() < until {
            if let Some((belief, _info)) =
                subscription.take().map_err(|e| format!("take: {e:?}"))?
            {
                let bytes = to_cdr(&belief).map_err(|e| e.to_string())?;
                let hex: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
                return Ok(format!("{}\t{hex}", Belief::TYPE_NAME));
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }
    Err("no Belief on /wrt/from_python within 20 s".into())
}

fn main() -> ExitCode {
    match run() {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("ros2_peer: {e}");
            ExitCode::FAILURE
        }
    }
}
