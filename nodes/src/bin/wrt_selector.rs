//! The `wrt_selector` node: the executive that runs the robust controller on the belief the
//! `belief_estimator` publishes (see `wrt_nodes::selector`).
//!
//! ```text
//! wrt_selector --ros-args --params-file config/wrt_selector.yaml -p controller:=robust
//! ```
//!
//! With `exit_when_done`, the exit status is 0 when the episode ended with the goal condition
//! holding, 1 when it ended otherwise.

use std::process::ExitCode;

use anyhow::Context as _;
use wrt_nodes::estimator::Backend;
use wrt_nodes::ros::{NodeSetup, args, participant};
use wrt_nodes::selector::{self, node::Finished};

const USAGE: &str = "\
wrt_selector: the executive. Runs controller robust or robust-ig on /wrt/belief: publishes a
/wrt/trajectory_command at the most likely pose, waits for its /wrt/contact_observation and the
updated belief, repeats until the goal condition holds or it gives up; publishes
/wrt/execution_status and serves ~/start_episode (std_srvs/Trigger).

usage: wrt_selector [--ros-args [-r from:=to] [-r __ns:=/ns] [-r __node:=name]
                    [-p name:=value] [--params-file file.yaml] [--log-level level]]

parameters:
";

fn main() -> anyhow::Result<ExitCode> {
    let line = args::parse(std::env::args().skip(1)).context("command line")?;
    if line.user.iter().any(|a| a == "--help" || a == "-h") {
        print!("{USAGE}{}", selector::params_table().help());
        return Ok(ExitCode::SUCCESS);
    }
    let setup = NodeSetup::new(
        wrt_nodes::selector::node::NODE_NAME,
        selector::params_table(),
        &line,
    )
    .context("wrt_selector set-up")?;
    if let Some(extra) = setup.user_args.first() {
        anyhow::bail!("unexpected argument {extra:?} (ROS arguments go after --ros-args)");
    }
    // Refuse bad controller parameters before touching DDS.
    selector::node::settings(&setup.params)?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .context("tokio runtime")?;
    let finished = runtime.block_on(async {
        let ctx = participant::context_from_env()?;
        let node = setup.create(&ctx)?;
        // The node exists first so that a long table build is reported on /rosout too.
        let backend = Backend::from_params(&node.params(), &|m| node.log.info(m))?;
        selector::run(node, backend).await
    })?;
    Ok(match finished {
        Finished::Episode(s) if !s.success => ExitCode::FAILURE,
        _ => ExitCode::SUCCESS,
    })
}
