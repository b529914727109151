//! Automatic information grasps: the whole box generation and its inner loops.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use wrt::robot::{Robot, home};
use wrt::world::{Object, Pose2, Scene, Table};
use wrt::wrt::generate::{Clearance, GenerateConfig, face_pairs, generate, preshape};

fn table() -> Table {
    Table::new(-0.35, [0.6, 0.0], [0.8, 1.2], 0.04).unwrap()
}

fn generation(c: &mut Criterion) {
    let robot = Robot::wam_bh8();
    let object = Object::load("box").unwrap();
    let pitcher = Object::load("pitcher").unwrap();
    c.bench_function("face_pairs_pitcher", |b| {
        b.iter(|| face_pairs(black_box(&pitcher), 0.13, 0.1).unwrap())
    });
    let world = Scene::new(table(), object.clone(), Pose2::new(0.55, 0.0, 0.0))
        .unwrap()
        .bodies();
    let check = Clearance::new(&robot, preshape(1.0), &world, 0.005).unwrap();
    c.bench_function("clearance_distance_home", |b| {
        b.iter(|| check.distance(black_box(&home())))
    });
    let mut q = home();
    q[0] += 0.8;
    q[3] -= 0.5;
    c.bench_function("clearance_motion_free_home_0.8rad", |b| {
        b.iter(|| check.motion_free(black_box(&home()), black_box(&q)))
    });
    // The shipped parameters: 15 grasp points, 75 frames, a 343-pose robustness region.
    let config = GenerateConfig::default();
    let mut group = c.benchmark_group("generate");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    group.bench_function("box_shipped_config", |b| {
        b.iter(|| generate(black_box(&object), &robot, &table(), &config).unwrap())
    });
    group.finish();
}

criterion_group!(benches, generation);
criterion_main!(benches);
