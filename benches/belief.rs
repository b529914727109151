//! Criterion benchmarks of the belief update and the information gain (the workloads of
//! `wrt::bench`, shared with `wrt bench --json`).

#![warn(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use wrt::bench::{grid, workload};

fn update(c: &mut Criterion) {
    let n = grid().len();
    let dense = workload(n, 1);
    let sparse = workload(n / 10, 2);
    let mut g = c.benchmark_group("update_41x41x61");
    g.bench_function("dense", |b| b.iter(|| black_box(dense.update())));
    g.bench_function("support_10pct", |b| b.iter(|| black_box(sparse.update())));
    g.finish();
}

fn info_gain(c: &mut Criterion) {
    let fifty = workload(50_000, 3);
    let two = workload(2_000, 4);
    let mut g = c.benchmark_group("info_gain");
    g.bench_function("fast_50k", |b| b.iter(|| black_box(fifty.info_gain())));
    g.bench_function("fast_2k", |b| b.iter(|| black_box(two.info_gain())));
    g.sample_size(10);
    g.bench_function("naive_2k", |b| b.iter(|| black_box(two.info_gain_naive())));
    g.finish();
}

criterion_group!(benches, update, info_gain);
criterion_main!(benches);
