//! `graph_watcher`: a test and bench tool that watches the node set's graph from a ros2-client
//! participant, secured as the `ROS_SECURITY_*` variables and `--enclave` say (its own enclave
//! is `/wrt/graph_watcher`), until it is complete ([`wrt_nodes::graph`]: every node, and each of
//! its topics and services with its type, announced by that node). rclpy cannot be this watcher
//! under DDS Security (the wheels' Fast DDS has none).
//!
//! ```text
//! graph_watcher [DEADLINE_S [NODE...]] --ros-args -e /wrt/graph_watcher
//! ```
//!
//! Watches the four nodes unless NODEs are named; DEADLINE_S defaults to 60. Prints one JSON
//! line on stdout: `{"full_graph":true,"seconds":S}` as soon as the graph is complete (exit 0),
//! or `{"full_graph":false,"seconds":S,"missing":[...]}` at the deadline (exit 1). S counts
//! from the watcher's participant being up; stderr has a line each time what is missing
//! changes. `tests/ros/discovery_stress.py --security` runs it.

use std::time::{Duration, Instant};

use anyhow::Context as _;
use wrt_nodes::graph;
use wrt_nodes::ros::params::ParamTable;
use wrt_nodes::ros::{NodeSetup, args, participant};

fn main() -> anyhow::Result<()> {
    let line = args::parse(std::env::args().skip(1))?;
    let deadline: f64 = match line.user.first() {
        Some(s) => s.parse().context("DEADLINE_S")?,
        None => 60.0,
    };
    let named: Vec<&str> = line.user.iter().skip(1).map(String::as_str).collect();
    let nodes = if named.is_empty() {
        graph::set_nodes()
    } else {
        named
    };
    let want = graph::expected(&nodes)?;
    let setup = NodeSetup::new("graph_watcher", ParamTable::new(vec![])?, &line)?;
    let complete = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?
        .block_on(async {
            let ctx = participant::context_from_env(setup.enclave.as_deref())?;
            let node = setup.create(&ctx)?;
            let t0 = Instant::now();
            let end = t0 + Duration::from_secs_f64(deadline);
            let mut before: Vec<String> = Vec::new();
            loop {
                let missing = node.missing(&want);
                let seconds = (t0.elapsed().as_secs_f64() * 1000.0).round() / 1000.0;
                // On stderr, for a slow or failed start: what was still missing when.
                if missing != before {
                    eprintln!("graph_watcher: {seconds} s: {} missing: {missing:?}", missing.len());
                    before.clone_from(&missing);
                }
                if missing.is_empty() {
                    println!("{}", serde_json::json!({"full_graph": true, "seconds": seconds}));
                    return anyhow::Ok(true);
                }
                if Instant::now() >= end {
                    println!(
                        "{}",
                        serde_json::json!({"full_graph": false, "seconds": seconds, "missing": missing})
                    );
                    return anyhow::Ok(false);
                }
                // the rclpy watcher of discovery_stress.py polls every 20 ms too
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
        })?;
    std::process::exit(if complete { 0 } else { 1 })
}
