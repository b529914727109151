//! The belief_estimator's work per message on the demo grid (41 x 41 x 21 cells): a prior from an
//! initial estimate, an update from a contact, and the three output messages.

#![warn(missing_docs)]

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use wrt_msgs::geometry_msgs::{Pose2D, PoseWithCovarianceStamped};
use wrt_msgs::msg::{ContactObservation, TrajectoryCommand};
use wrt_nodes::estimator::{
    Backend, Estimator, OutputSettings, PROBE_TIP_SENSOR, PROBE_TRAVEL_JOINT,
};

fn estimate() -> PoseWithCovarianceStamped {
    wrt_nodes::replay::demo::pose_estimate(
        wrt::world::Pose2::new(0.6, 0.0, 0.0),
        [0.03, 0.03, 0.157],
    )
}

fn bench(c: &mut Criterion) {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../config/demo.toml"));
    let Backend::Probe {
        models,
        grid,
        prune_below,
    } = Backend::load("probe", path).unwrap()
    else {
        unreachable!("model probe loads the probe backend")
    };
    let mut est = Estimator::new(models, grid, prune_below, 1000);
    c.bench_function("estimator/initial_estimate", |b| {
        b.iter(|| est.on_initial_estimate(black_box(&estimate())).unwrap())
    });
    let command = TrajectoryCommand {
        command_id: 1,
        wrt_name: "push_x_middle".into(),
        estimated_pose: Pose2D {
            x: 0.6,
            y: 0.0,
            theta: 0.0,
        },
        ..Default::default()
    };
    let contact = ContactObservation {
        command_id: 1,
        joint_names: vec![PROBE_TRAVEL_JOINT.into()],
        joint_positions: vec![0.24],
        sensor_names: vec![PROBE_TIP_SENSOR.into()],
        touched: vec![true],
        forces: vec![1.0],
        ..Default::default()
    };
    c.bench_function("estimator/contact_update", |b| {
        b.iter_batched(
            || {
                let mut e = est.clone();
                e.on_command(&command).unwrap();
                e
            },
            |mut e| e.on_contact(black_box(&contact)).unwrap(),
            criterion::BatchSize::LargeInput,
        )
    });
    let settings = OutputSettings {
        frame_id: "wam/base_link".into(),
        max_markers: 500,
        marker_diameter: 0.01,
        marker_theta_height: 0.1,
    };
    c.bench_function("estimator/outputs", |b| {
        b.iter(|| {
            est.outputs(Default::default(), black_box(&settings))
                .unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
