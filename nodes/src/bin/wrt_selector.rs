//! The `wrt_selector` node: the executive that runs the robust controller on the belief the
//! `belief_estimator` publishes (see `wrt_nodes::selector`).
//!
//! ```text
//! wrt_selector --ros-args --params-file config/wrt_selector.yaml -p controller:=robust
//! ```
//!
//! With `exit_when_done`, the exit status is 0 when the episode ended with the goal condition
//! holding, 1 when it ended otherwise.

#![warn(missing_docs)]

use std::process::ExitCode;

use wrt_nodes::estimator::Backend;
use wrt_nodes::ros::{self, NodeMain};
use wrt_nodes::selector::{self, node::Finished};

const ABOUT: &str = "\
wrt_selector: the executive. Runs controller robust or robust-ig on /wrt/belief: publishes a
/wrt/trajectory_command at the most likely pose, waits for its /wrt/contact_observation and the
updated belief, repeats until the goal condition holds or it gives up; publishes
/wrt/execution_status and serves ~/start_episode (std_srvs/Trigger).
";

fn main() -> anyhow::Result<ExitCode> {
    let node = NodeMain {
        name: selector::node::NODE_NAME,
        about: ABOUT,
        table: selector::params_table(),
    };
    let finished = ros::main(
        node,
        // Refuse bad controller parameters before touching DDS.
        |setup| selector::node::settings(&setup.params).map(drop),
        |node, ()| async move {
            // The node exists first so that a long table build is reported on /rosout too.
            let backend = Backend::from_params(&node.params(), &|m| node.log.info(m))?;
            selector::run(node, backend).await
        },
    )?;
    Ok(match finished {
        Some(Finished::Episode(s)) if !s.success => ExitCode::FAILURE,
        _ => ExitCode::SUCCESS,
    })
}
