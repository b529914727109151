//! `command_publisher`: a test tool that publishes `TrajectoryCommand`s on
//! `/wrt/trajectory_command` with the selector's endpoint row, as a node named
//! `belief_estimator` (`-r __node:=...` renames it), secured as the `ROS_SECURITY_*` variables
//! and `--enclave` say. `tests/ros/test_security.py` runs it in an enclave whose permissions do
//! not grant that topic (the estimator's), and in one that does (the selector's).
//!
//! ```text
//! command_publisher [COUNT] --ros-args -e /wrt/belief_estimator
//! ```

use std::time::Duration;

use anyhow::Context as _;
use wrt_msgs::msg::TrajectoryCommand;
use wrt_nodes::ros::params::ParamTable;
use wrt_nodes::ros::{NodeSetup, args, participant};
use wrt_nodes::topics::TRAJECTORY_COMMAND;

fn main() -> anyhow::Result<()> {
    let line = args::parse(std::env::args().skip(1))?;
    let count: u64 = match line.user.first() {
        Some(n) => n.parse().context("COUNT")?,
        None => 20,
    };
    let setup = NodeSetup::new("belief_estimator", ParamTable::new(vec![])?, &line)?;
    let row = wrt_nodes::selector::node::ENDPOINTS
        .iter()
        .find(|e| e.name == TRAJECTORY_COMMAND)
        .context("the selector's command row")?;
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?
        .block_on(async {
            let ctx = participant::context_from_env(setup.enclave.as_deref())?;
            let mut node = setup.create(&ctx)?;
            let publisher = node.publisher::<TrajectoryCommand>(row)?;
            eprintln!("command_publisher: publishing {count} commands on {TRAJECTORY_COMMAND}");
            for id in 0..count {
                let m = TrajectoryCommand {
                    command_id: 9000 + id,
                    wrt_name: "command_publisher".into(),
                    ..TrajectoryCommand::default()
                };
                node.publish(&publisher, TRAJECTORY_COMMAND, m).await;
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
            anyhow::Ok(())
        })
}
