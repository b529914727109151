//! The bag writer without DDS: how fast JointStates go into a chunked MCAP file.
//!
//! `cargo bench -p wrt_nodes --bench bag`. The recorder's sustained rate over DDS is measured by
//! tests/ros/bench_bag_recorder.py.

#![warn(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use wrt_msgs::sensor_msgs::JointState;
use wrt_msgs::{RosType, to_cdr};
use wrt_nodes::bag::{BagWriter, Definitions, TopicSpec, WriterOptions};

const MESSAGES: u64 = 5000;

fn joint_state() -> Vec<u8> {
    let m = JointState {
        name: (1..=7).map(|i| format!("wam_j{i}")).collect(),
        position: vec![0.25; 7],
        velocity: vec![0.5; 7],
        effort: vec![1.5; 7],
        ..JointState::default()
    };
    to_cdr(&m).expect("a JointState encodes")
}

fn write_bag(c: &mut Criterion) {
    let data = joint_state();
    let defs = Definitions::new();
    let mut g = c.benchmark_group("bag_writer");
    g.throughput(Throughput::Elements(MESSAGES));
    g.bench_function("joint_states_5000_and_finish", |b| {
        b.iter_with_setup(
            || tempfile::tempdir().expect("a temporary folder"),
            |dir| {
                let mut w = BagWriter::create(&dir.path().join("b"), WriterOptions::default())
                    .expect("bag created");
                let t = w
                    .add_topic(
                        &defs,
                        TopicSpec {
                            name: "/wam/joint_states".into(),
                            type_name: JointState::TYPE_NAME.into(),
                            qos: vec![],
                        },
                    )
                    .expect("topic added");
                for i in 0..MESSAGES {
                    w.write(t, 1_000 + i, black_box(&data)).expect("written");
                }
                black_box(w.finish().expect("finished"));
                dir
            },
        )
    });
    g.finish();
}

criterion_group!(benches, write_bag);
criterion_main!(benches);
