//! The belief_estimator's work per message on the demo grid (41 x 41 x 21 cells), the probe
//! backend's workload of [`wrt_nodes::estimator::path::probe`]: a prior from an initial estimate,
//! an update from a contact (its command, which came first, placed the trajectory, as in the
//! node), and the three output messages, once with the goal trajectory already placed at the most
//! likely pose (the probe models keep their latest placements) and once at a pose not placed
//! before, as after an update that moved the most likely pose.

#![warn(missing_docs)]

use std::hint::black_box;
use std::path::Path;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use wrt_nodes::estimator::path::{default_output_settings, probe};

fn bench(c: &mut Criterion) {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../config/demo.toml"));
    let w = probe(path).unwrap();
    let mut est = w.estimator.clone();
    c.bench_function("estimator/initial_estimate", |b| {
        b.iter(|| est.on_initial_estimate(black_box(&w.estimate)).unwrap())
    });
    c.bench_function("estimator/contact_update", |b| {
        b.iter_batched(
            || {
                let mut e = w.estimator.clone();
                e.on_command(&w.command).unwrap();
                e
            },
            |mut e| e.on_contact(black_box(&w.contact)).unwrap(),
            BatchSize::LargeInput,
        )
    });
    let settings = default_output_settings();
    let est = &w.estimator;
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
            BatchSize::LargeInput,
        )
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
