//! The `sim_arm` node: the simulated WAM + BH8 with the object at a hidden true pose; runs
//! trajectory commands as guarded moves and answers each with a contact observation (see
//! `wrt_nodes::sim_arm`).
//!
//! ```text
//! sim_arm --ros-args --params-file config/sim_arm.yaml -p object:=box -p level:=2
//! ```

#![warn(missing_docs)]

use wrt_nodes::ros::{self, NodeMain};
use wrt_nodes::sim_arm::{self, SimArm};

const ABOUT: &str = "\
sim_arm: the simulated WAM + BH8 with the object at a hidden true pose. Publishes the vision
stand-in /wrt/initial_estimate, runs each /wrt/trajectory_command as guarded moves, streams
/wam/joint_states, /bhand/joint_states and /wam/pose, answers on /wrt/contact_observation;
services /wam/go_home and /sim_arm/reset (std_srvs/Trigger).
";

fn main() -> anyhow::Result<()> {
    let node = NodeMain {
        name: sim_arm::node::NODE_NAME,
        about: ABOUT,
        table: sim_arm::node::params_table(),
    };
    ros::main(
        node,
        |setup| {
            let world = wrt_nodes::arm_config::load(&setup.params)?;
            let settings = sim_arm::node::settings(&setup.params, &world)?;
            SimArm::new(world, settings).map_err(|r| anyhow::anyhow!("sim_arm: {r}"))
        },
        |node, arm| async move { Ok(sim_arm::node::run(node, arm).await?) },
    )?;
    Ok(())
}
