//! The `belief_estimator` node: the belief over object poses, from the vision estimate and every
//! contact the arm reports (see `wrt_nodes::estimator`).
//!
//! ```text
//! belief_estimator --ros-args --params-file config/belief_estimator.yaml -p frame_id:=table
//! ```

use anyhow::Context as _;
use wrt_nodes::estimator::{self, Backend};
use wrt_nodes::ros::{NodeSetup, args, participant};

const USAGE: &str = "\
belief_estimator: the belief over the object's pose, from /wrt/initial_estimate and each
/wrt/contact_observation answering a /wrt/trajectory_command; publishes /wrt/belief,
/wrt/pose_estimate and /wrt/belief_markers.

usage: belief_estimator [--ros-args [-r from:=to] [-r __ns:=/ns] [-r __node:=name]
                        [-p name:=value] [--params-file file.yaml] [--log-level level]]

parameters:
";

fn main() -> anyhow::Result<()> {
    let line = args::parse(std::env::args().skip(1)).context("command line")?;
    if line.user.iter().any(|a| a == "--help" || a == "-h") {
        print!("{USAGE}{}", estimator::params_table().help());
        return Ok(());
    }
    let setup = NodeSetup::new(estimator::node::NODE_NAME, estimator::params_table(), &line)
        .context("belief_estimator set-up")?;
    if let Some(extra) = setup.user_args.first() {
        anyhow::bail!("unexpected argument {extra:?} (ROS arguments go after --ros-args)");
    }
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .context("tokio runtime")?;
    runtime.block_on(async {
        let ctx = participant::context_from_env()?;
        let node = setup.create(&ctx)?;
        // The node exists first so that a long table build is reported on /rosout too.
        let backend = Backend::from_params(&node.params(), &|m| node.log.info(m))?;
        estimator::run(node, backend).await
    })?;
    Ok(())
}
