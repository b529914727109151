//! The belief_estimator's work per message on the demo grid (41 x 41 x 21 cells): a prior from an
//! initial estimate, an update from a contact (its command, which came first, placed the
//! trajectory, as in the node), and the three output messages, once with the goal trajectory
//! already placed at the most likely pose (the probe models keep their latest placements) and once
//! at a pose not placed before, as after an update that moved the most likely pose.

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
    // The benches below read this prior, also when a filter leaves the first one out.
    est.on_initial_estimate(&estimate()).unwrap();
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
    // Priors centred one cell apart, more of them than the models keep placements: each one's
    // most likely pose is new to the models when its outputs are timed.
    let poses = 3 * wrt::probe::models::RECENT_PLACEMENTS;
    let mut next = 0;
    c.bench_function("estimator/outputs, goal placed at a new pose", |b| {
        b.iter_batched(
            || {
                next = (next + 1) % poses;
                let mut e = est.clone();
                let moved = wrt_nodes::replay::demo::pose_estimate(
                    wrt::world::Pose2::new(
                        0.58 + 0.01 * (next % 5) as f64,
                        -0.02 + 0.01 * (next / 5) as f64,
                        0.0,
                    ),
                    [0.03, 0.03, 0.157],
                );
                e.on_initial_estimate(&moved).unwrap();
                e
            },
            |e| e.outputs(Default::default(), black_box(&settings)).unwrap(),
            criterion::BatchSize::LargeInput,
        )
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
