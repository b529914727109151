//! The belief_estimator's path on the arm backend ([`wrt_nodes::estimator::path::arm`]: the
//! pitcher's tables on the experiment's widest prior, one handle-grasp contact as sim_arm reports
//! it), each step timed apart against the core's update in the same run: `decode` (the contact's
//! CDR bytes), `observation` (the joints' forward kinematics), `observe (core)` (the library's
//! update, the trajectory placed as the node has it), `on_contact` (the node's whole handler),
//! `belief message` and `pose and markers` (the outputs, `/wrt/belief` first) and `encode belief`.
//! `wrt bench --json` times the same workloads (`estimator_path`).
//!
//! `cargo bench -p wrt_nodes --bench estimator_arm`. The tables come from the cache of `wrt
//! tables`, built there first when missing (minutes); `WRT_CONFIG_DIR` points it at other files.

#![warn(missing_docs)]

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use wrt::policy::observe;
use wrt_msgs::msg::ContactObservation;
use wrt_msgs::{from_cdr, to_cdr};
use wrt_nodes::estimator::ContactReader;
use wrt_nodes::estimator::path::{arm, default_output_settings};

fn bench(c: &mut Criterion) {
    let mut w = arm("pitcher", &wrt::model::cache::default_dir()).unwrap();
    let settings = default_output_settings();
    let mut g = c.benchmark_group(format!("estimator_arm/{} cells", w.prior.cells().len()));
    g.sample_size(20);
    g.bench_function("decode", |b| {
        b.iter(|| from_cdr::<ContactObservation>(black_box(&w.contact_cdr)).unwrap())
    });
    let models = w.estimator.models();
    g.bench_function("observation", |b| {
        b.iter(|| {
            models
                .observation(w.wrt, &w.placed_at, black_box(&w.contact))
                .unwrap()
        })
    });
    g.bench_function("observe (core)", |b| {
        b.iter_batched(
            || w.prior.clone(),
            |mut belief| {
                observe(models, w.wrt, &w.placed_at, &w.observation, &mut belief).unwrap();
                belief
            },
            BatchSize::LargeInput,
        )
    });
    g.bench_function("on_contact", |b| {
        b.iter_custom(|iters| {
            let mut spent = Duration::ZERO;
            for _ in 0..iters {
                w.reset();
                let start = Instant::now();
                w.estimator.on_contact(black_box(&w.contact)).unwrap();
                spent += start.elapsed();
            }
            spent
        })
    });
    // The state after one contact (the benchmark above leaves it so, and a filter may skip it).
    w.reset();
    w.estimator.on_contact(&w.contact).unwrap();
    let after = &w.estimator;
    g.bench_function("belief message", |b| {
        b.iter(|| after.belief_message(Default::default(), &settings.frame_id))
    });
    g.bench_function("pose and markers", |b| {
        b.iter(|| after.pose_and_markers(Default::default(), &settings))
    });
    let msg = after
        .belief_message(Default::default(), &settings.frame_id)
        .unwrap();
    g.bench_function("encode belief", |b| {
        b.iter(|| to_cdr(black_box(&msg)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
