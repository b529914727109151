//! Automatic information grasps: the whole box generation and its inner loops.

#![warn(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use wrt::generate::{Clearance, GenerateConfig, face_pairs, generate, preshape};
use wrt::robot::{Robot, home};
use wrt::world::{Object, Scene};

fn generation(c: &mut Criterion) {
    let robot = Robot::wam_bh8();
    let pitcher = Object::load("pitcher").unwrap();
    c.bench_function("face_pairs_pitcher", |b| {
        b.iter(|| face_pairs(black_box(&pitcher), 0.13, 0.1).unwrap())
    });
    let scene = Scene::shipped("box").unwrap();
    let world = scene.bodies();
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
        b.iter(|| generate(black_box(&scene), &robot, &config).unwrap())
    });
    group.finish();
}

criterion_group!(benches, generation);
criterion_main!(benches);
