//! Prints, as one JSON object, a scripted input of the belief_estimator and what the library
//! computes for it: the numbers `tests/ros/test_belief_estimator.py` expects from the running node.
//!
//! The script: a prior at the demo's estimate; command 7 (`push_x_middle`) answered by a contact
//! after 0.24 m; command 8 (`push_y`) answered by a contact after 0.215 m. Run from the
//! repository root: `cargo run -p wrt_nodes --example estimator_expect`.

#![warn(missing_docs)]

use std::fmt::Write as _;
use std::path::Path;

use wrt_msgs::geometry_msgs::{Pose2D, PoseWithCovarianceStamped};
use wrt_msgs::msg::{ContactObservation, TrajectoryCommand};
use wrt_nodes::estimator::{
    Backend, Estimator, OutputSettings, PROBE_TIP_SENSOR, PROBE_TRAVEL_JOINT,
};

const PRIOR: (f64, f64, f64, [f64; 3]) = (0.6, 0.0, 0.0, [0.03, 0.03, 0.157]);
const STEPS: [(u64, &str, f64); 2] = [(7, "push_x_middle", 0.24), (8, "push_y", 0.215)];

fn state(out: &mut String, label: &str, est: &Estimator<wrt::probe::models::ProbeModels>) {
    let s = OutputSettings {
        frame_id: "wam/base_link".into(),
        max_markers: 500,
        marker_diameter: 0.01,
        marker_theta_height: 0.1,
    };
    let o = est
        .outputs(Default::default(), &s)
        .expect("a prior was set");
    let b = &o.belief;
    let p = o.pose.expect("mass on poses");
    let c = &p.pose.covariance;
    write!(
        out,
        r#""{label}": {{"entropy": {:?}, "support": {}, "most_likely": [{:?}, {:?}, {:?}], "most_likely_probability": {:?}, "goal_probability": {:?}, "mean": [{:?}, {:?}, {:?}], "variance": [{:?}, {:?}, {:?}], "markers": {}, "spheres": {}}}"#,
        b.entropy,
        b.cell_indices.len(),
        b.most_likely_pose.x,
        b.most_likely_pose.y,
        b.most_likely_pose.theta,
        b.most_likely_probability,
        b.goal_probability,
        p.pose.pose.position.x,
        p.pose.pose.position.y,
        2.0 * p.pose.pose.orientation.z.atan2(p.pose.pose.orientation.w),
        c[0],
        c[7],
        c[35],
        o.markers.markers.len(),
        o.markers.markers.iter().map(|m| m.points.len()).sum::<usize>()
    )
    .unwrap();
}

fn main() {
    let Backend::Probe {
        models,
        grid,
        prune_below,
    } = Backend::load("probe", Path::new("config/demo.toml"))
        .expect("run from the repository root")
    else {
        unreachable!("model probe loads the probe backend")
    };
    let mut est = Estimator::new(models, grid, prune_below, 1000);
    let (x, y, yaw, std) = PRIOR;
    let mut m = PoseWithCovarianceStamped::default();
    m.pose.pose.position.x = x;
    m.pose.pose.position.y = y;
    m.pose.pose.orientation.z = (yaw / 2.0).sin();
    m.pose.pose.orientation.w = (yaw / 2.0).cos();
    m.pose.covariance[0] = std[0] * std[0];
    m.pose.covariance[7] = std[1] * std[1];
    m.pose.covariance[35] = std[2] * std[2];
    est.on_initial_estimate(&m).expect("the prior is valid");
    let mut out = String::from("{");
    write!(
        out,
        r#""prior": {{"x": {x:?}, "y": {y:?}, "yaw": {yaw:?}, "std": [{:?}, {:?}, {:?}]}}, "joint": "{PROBE_TRAVEL_JOINT}", "sensor": "{PROBE_TIP_SENSOR}", "#,
        std[0], std[1], std[2]
    )
    .unwrap();
    state(&mut out, "after_prior", &est);
    let e = est.belief().unwrap().most_likely_pose().unwrap();
    for (id, wrt, distance) in STEPS {
        est.on_command(&TrajectoryCommand {
            command_id: id,
            wrt_name: wrt.into(),
            estimated_pose: Pose2D {
                x: e.x,
                y: e.y,
                theta: e.theta,
            },
            guarded: true,
            ..Default::default()
        })
        .expect("a known WRT");
        est.on_contact(&ContactObservation {
            command_id: id,
            outcome: ContactObservation::OUTCOME_CONTACT,
            joint_names: vec![PROBE_TRAVEL_JOINT.into()],
            joint_positions: vec![distance],
            sensor_names: vec![PROBE_TIP_SENSOR.into()],
            touched: vec![true],
            forces: vec![1.0],
            ..Default::default()
        })
        .expect("a possible reading");
        write!(
            out,
            r#", "command_{id}": {{"wrt": "{wrt}", "pose": [{:?}, {:?}, {:?}], "distance": {distance:?}}}, "#,
            e.x, e.y, e.theta
        )
        .unwrap();
        state(&mut out, &format!("after_{id}"), &est);
    }
    out.push('}');
    println!("{out}");
}
