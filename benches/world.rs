//! World model costs: building objects, extracting faces, casting against them, rendering.

#![warn(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Vector3};
use parry3d_f64::query::{self, ShapeCastOptions};
use parry3d_f64::shape::Ball;
use std::hint::black_box;
use wrt::render::{self, RenderOptions};
use wrt::world::{Object, Pose2, Scene, Table};

fn world(c: &mut Criterion) {
    c.bench_function("object_load_pitcher", |b| {
        b.iter(|| Object::load(black_box("pitcher")).unwrap())
    });
    let pitcher = Object::load("pitcher").unwrap();
    c.bench_function("mesh_faces_pitcher", |b| {
        b.iter(|| black_box(pitcher.mesh()).faces())
    });
    let ball = Ball::new(0.01);
    c.bench_function("cast_ball_onto_pitcher_handle", |b| {
        b.iter(|| {
            query::cast_shapes(
                &Isometry3::identity(),
                &Vector3::zeros(),
                pitcher.collision_shape().as_ref(),
                &Isometry3::translation(0.1325, 0.0, 0.5),
                &Vector3::new(0.0, 0.0, -1.0),
                &ball,
                ShapeCastOptions::with_max_time_of_impact(1.0),
            )
            .unwrap()
        })
    });
    let table = Table::new(-0.35, [0.6, 0.0], [0.8, 1.2], 0.04).unwrap();
    let scene = Scene::new(table, pitcher, Pose2::new(0.55, 0.0, 0.4)).unwrap();
    let bodies = scene.bodies();
    let items = render::world_items(&bodies);
    let options = RenderOptions::default();
    c.bench_function("render_rgb_pitcher_scene_1400x700", |b| {
        b.iter(|| render::render_rgb(black_box(&items), &options).unwrap())
    });
}

criterion_group!(benches, world);
criterion_main!(benches);
