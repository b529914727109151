//! The `belief_estimator` node: the belief over object poses, from the vision estimate and every
//! contact the arm reports (see `wrt_nodes::estimator`).
//!
//! ```text
//! belief_estimator --ros-args --params-file config/belief_estimator.yaml -p frame_id:=table
//! ```

#![warn(missing_docs)]

use wrt_nodes::estimator::{self, Backend};
use wrt_nodes::ros::{self, NodeMain};

const ABOUT: &str = "\
belief_estimator: the belief over the object's pose, from /wrt/initial_estimate and each
/wrt/contact_observation answering a /wrt/trajectory_command; publishes /wrt/belief,
/wrt/pose_estimate and /wrt/belief_markers.
";

fn main() -> anyhow::Result<()> {
    let node = NodeMain {
        name: estimator::node::NODE_NAME,
        about: ABOUT,
        table: estimator::params_table(),
    };
    ros::main(
        node,
        |_| anyhow::Ok(()),
        |node, ()| async move {
            // The node exists first so that a long table build is reported on /rosout too.
            let backend = Backend::from_params(&node.params(), &|m| node.log.info(m))?;
            Ok(estimator::run(node, backend).await?)
        },
    )?;
    Ok(())
}
