//! `wrt_replay`'s work on the demo episode's bag (41 x 41 x 21 cells, 4 contacts): reading and
//! decoding the bag, and replaying it through the estimator with every belief compared.

#![warn(missing_docs)]

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use wrt_nodes::estimator::{output_settings, params_table};
use wrt_nodes::replay::{Recording, Replay, Topics, demo};

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("demo");
    demo::write_demo_bag(&bag, &root.join("config/demo.toml")).unwrap();
    let topics = Topics::default();
    c.bench_function("replay/read_demo_bag", |b| {
        b.iter(|| Recording::read(black_box(&bag), &topics).unwrap())
    });
    let recording = Recording::read(&bag, &topics).unwrap();
    let scenario = wrt::config::load_toml(&root.join("config/demo.toml")).unwrap();
    let est = demo::probe_estimator(&scenario, 1000).unwrap();
    let settings = output_settings(&params_table().resolve([]).unwrap()).unwrap();
    c.bench_function("replay/demo_bag", |b| {
        b.iter(|| {
            let mut r = Replay::new(est.clone(), settings.clone(), &recording);
            let mismatches = r.by_ref().filter(|s| s.verdict.is_mismatch()).count();
            assert_eq!(mismatches, 0);
            r.compared()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
