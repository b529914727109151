//! The guarded-move simulator: one execution of a typical 4-via-point grasp trajectory against
//! the shipped pitcher on the default table.

#![warn(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::FRAC_PI_4;
use std::hint::black_box;
use wrt::robot::HandConfig;
use wrt::sim::{Environment, MotionEnd, Simulator, Trajectory};
use wrt::world::{Object, Pose2, Scene, Table};

const TABLE_TOP: f64 = -0.35;
/// The pitcher body's top, and the handle's bar centre line (pitcher at (0.55, 0, 0)).
const PITCHER_TOP: f64 = TABLE_TOP + 0.26;
const BAR_X: f64 = 0.6825;

/// Palm down, fingers closing along world y.
fn palm_down_across_y(x: f64, z: f64) -> Isometry3<f64> {
    let r = Matrix3::from_columns(&[Vector3::y(), Vector3::x(), -Vector3::z()]);
    Isometry3::from_parts(
        Translation3::new(x, 0.0, z),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
    )
}

/// Home, then four via-points down onto the handle: 20, 10, 5 and 1 cm above the body's top.
fn grasp(x: f64, close: bool) -> Trajectory {
    Trajectory::new(
        [0.2, 0.1, 0.05, 0.01]
            .iter()
            .map(|h| palm_down_across_y(x, PITCHER_TOP + h))
            .collect(),
        HandConfig {
            spread: 0.0,
            proximal: [FRAC_PI_4; 3],
        },
        close,
    )
    .unwrap()
}

fn execution(c: &mut Criterion) {
    let sim = Simulator::wam_bh8();
    let table = Table::new(TABLE_TOP, [0.6, 0.0], [0.8, 1.2], 0.04).unwrap();
    let scene = Scene::new(
        table,
        Object::load("pitcher").unwrap(),
        Pose2::new(0.55, 0.0, 0.0),
    )
    .unwrap();
    let env = Environment::from_scene(&scene).unwrap();
    let moving = grasp(BAR_X - 0.01, false);
    let closing = grasp(BAR_X - 0.01, true);
    // 8 cm short of the handle the fingertips come down on the body's top: a contact.
    let short = grasp(BAR_X - 0.09, false);
    assert_eq!(
        sim.execute(&moving, &env).unwrap().outcome,
        MotionEnd::Completed
    );
    let closed = sim.execute(&closing, &env).unwrap();
    assert_eq!(closed.outcome, MotionEnd::Completed);
    assert_eq!(closed.closing.unwrap().readings.len(), 3);
    assert!(matches!(
        sim.execute(&short, &env).unwrap().outcome,
        MotionEnd::Contact(_)
    ));
    c.bench_function("sim/pitcher_grasp_4_via_moves", |b| {
        b.iter(|| sim.execute(black_box(&moving), black_box(&env)))
    });
    c.bench_function("sim/pitcher_grasp_4_via_moves_and_close", |b| {
        b.iter(|| sim.execute(black_box(&closing), black_box(&env)))
    });
    c.bench_function("sim/pitcher_grasp_4_via_contact", |b| {
        b.iter(|| sim.execute(black_box(&short), black_box(&env)))
    });
    let run = sim.execute(&short, &env).unwrap();
    c.bench_function("sim/pitcher_trace_back", |b| {
        b.iter(|| sim.trace_back(black_box(&run), black_box(&env)))
    });
}

criterion_group!(benches, execution);
criterion_main!(benches);
