//! The `sim_arm` node: the simulated WAM + BH8 with the object at a hidden true pose; runs
//! trajectory commands as guarded moves and answers each with a contact observation (see
//! `wrt_nodes::sim_arm`).
//!
//! ```text
//! sim_arm --ros-args --params-file config/sim_arm.yaml -p object:=box -p level:=2
//! ```

use anyhow::Context as _;
use wrt_nodes::ros::{NodeSetup, args, participant};
use wrt_nodes::sim_arm::{self, SimArm};

const USAGE: &str = "\
sim_arm: the simulated WAM + BH8 with the object at a hidden true pose. Publishes the vision
stand-in /wrt/initial_estimate, runs each /wrt/trajectory_command as guarded moves, streams
/wam/joint_states, /bhand/joint_states and /wam/pose, answers on /wrt/contact_observation;
services /wam/go_home and /sim_arm/reset (std_srvs/Trigger).

usage: sim_arm [--ros-args [-r from:=to] [-r __ns:=/ns] [-r __node:=name]
               [-p name:=value] [--params-file file.yaml] [--log-level level]]

parameters:
";

fn main() -> anyhow::Result<()> {
    let line = args::parse(std::env::args().skip(1)).context("command line")?;
    if line.user.iter().any(|a| a == "--help" || a == "-h") {
        print!("{USAGE}{}", sim_arm::node::params_table().help());
        return Ok(());
    }
    let setup = NodeSetup::new(
        sim_arm::node::NODE_NAME,
        sim_arm::node::params_table(),
        &line,
    )
    .context("sim_arm set-up")?;
    if let Some(extra) = setup.user_args.first() {
        anyhow::bail!("unexpected argument {extra:?} (ROS arguments go after --ros-args)");
    }
    let world = wrt_nodes::arm::load(&setup.params)?;
    let settings = sim_arm::node::settings(&setup.params, &world)?;
    let arm = SimArm::new(world, settings).map_err(|r| anyhow::anyhow!("sim_arm: {r}"))?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .context("tokio runtime")?;
    runtime.block_on(async {
        let ctx = participant::context_from_env()?;
        let node = setup.create(&ctx)?;
        sim_arm::node::run(node, arm).await
    })?;
    Ok(())
}
