//! Prints, as one JSON object, a trajectory command for the sim_arm node and the answer the
//! library computes for it: what `tests/ros/test_sim_arm.py` sends and expects.
//!
//! Takes the sim_arm's own ROS arguments (the same parameters give the same hidden pose and
//! noise) and, before them, the WRT to run, placed at the vision estimate:
//!
//! ```text
//! cargo run -p wrt_nodes --example sim_arm_expect -- handle_grasp --ros-args -p sample_seed:=-1
//! ```
//!
//! Run from the repository root (the parameters' default paths are relative to it).

#![warn(missing_docs)]

use wrt_nodes::ros::{NodeSetup, args};
use wrt_nodes::sim_arm::{self, SimArm, trajectory_command};

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(", "))
}

fn strings(v: &[String]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(", "))
}

fn main() {
    let line = args::parse(std::env::args().skip(1)).expect("sim_arm's ROS arguments");
    let setup = NodeSetup::new("sim_arm", sim_arm::node::params_table(), &line)
        .expect("valid sim_arm parameters");
    let wrt_name = setup
        .user_args
        .first()
        .expect("the WRT to run, before --ros-args")
        .clone();
    let world = wrt_nodes::arm_config::load(&setup.params).expect("run from the repository root");
    let settings = sim_arm::node::settings(&setup.params, &world).expect("valid settings");
    let estimate = settings.estimate;
    let mut arm = SimArm::new(world, settings).expect("a valid true pose");
    let wrt = arm
        .library()
        .get(&wrt_name)
        .expect("a WRT of the library")
        .clone();
    let cmd = trajectory_command(arm.simulator(), &wrt, &estimate, arm.table_height(), 1)
        .expect("a reachable WRT");
    arm.on_command(&cmd, Default::default())
        .expect("a valid command");
    let answer = loop {
        let step = arm.next_step().expect("a motion plays");
        if step.last {
            break step.answer.expect("a command is answered");
        }
    };
    let points: Vec<String> = cmd
        .trajectory
        .points
        .iter()
        .map(|p| list(&p.positions))
        .collect();
    let e = &cmd.estimated_pose;
    let touched: Vec<String> = answer.touched.iter().map(|t| t.to_string()).collect();
    println!(
        r#"{{"wrt": {wrt_name:?}, "estimate": [{:?}, {:?}, {:?}], "close_hand": {}, "joint_names": {}, "points": [{}], "outcome": {}, "waypoint_index": {}, "joint_positions": {}, "sensor_names": {}, "touched": [{}], "forces": {}, "finger_angles": {}}}"#,
        e.x,
        e.y,
        e.theta,
        cmd.close_hand,
        strings(&cmd.trajectory.joint_names),
        points.join(", "),
        answer.outcome,
        answer.waypoint_index,
        list(&answer.joint_positions),
        strings(&answer.sensor_names),
        touched.join(", "),
        list(&answer.forces),
        list(&answer.finger_angles),
    );
}
