//! The guarded-move simulator: one execution of a typical 4-via-point grasp trajectory.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::shape::SharedShape;
use std::f64::consts::{FRAC_PI_4, PI};
use std::hint::black_box;
use wrt::robot::HandConfig;
use wrt::sim::{Environment, Obstacle, Outcome, Simulator, Trajectory};

const TABLE_TOP: f64 = -0.35;

fn palm_down(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI),
    )
}

/// The table and a handle-like bar 0.18 m tall at (0.55, 0).
fn scene() -> Environment {
    Environment::new(vec![
        Obstacle {
            name: "table".into(),
            isometry: Isometry3::translation(0.6, 0.0, TABLE_TOP - 0.02),
            shape: SharedShape::cuboid(0.4, 0.6, 0.02),
        },
        Obstacle {
            name: "handle".into(),
            isometry: Isometry3::translation(0.55, 0.0, TABLE_TOP + 0.09),
            shape: SharedShape::cuboid(0.0125, 0.035, 0.09),
        },
    ])
    .unwrap()
}

/// Home, above the bar, lower, a little lower still, then down to 1 cm over its top.
fn grasp(x: f64, top: f64, close: bool) -> Trajectory {
    Trajectory::new(
        vec![
            palm_down(x, 0.0, top + 0.2),
            palm_down(x, 0.0, top + 0.1),
            palm_down(x, 0.0, top + 0.05),
            palm_down(x, 0.0, top + 0.01),
        ],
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
    let env = scene();
    let top = TABLE_TOP + 0.18;
    let moving = grasp(0.55, top, false);
    let closing = grasp(0.55, top, true);
    // shifted by the fingertips' offset from the palm centre, F1 and F2 come down on the bar.
    let shifted = grasp(0.55 + 0.0885, top, false);
    assert_eq!(
        sim.execute(&moving, &env).unwrap().outcome,
        Outcome::Completed
    );
    assert!(matches!(
        sim.execute(&shifted, &env).unwrap().outcome,
        Outcome::Contact(_)
    ));
    c.bench_function("sim/grasp_4_via_moves", |b| {
        b.iter(|| sim.execute(black_box(&moving), black_box(&env)))
    });
    c.bench_function("sim/grasp_4_via_moves_and_close", |b| {
        b.iter(|| sim.execute(black_box(&closing), black_box(&env)))
    });
    c.bench_function("sim/grasp_4_via_contact", |b| {
        b.iter(|| sim.execute(black_box(&shifted), black_box(&env)))
    });
    let run = sim.execute(&shifted, &env).unwrap();
    c.bench_function("sim/trace_back", |b| {
        b.iter(|| sim.trace_back(black_box(&run), black_box(&env)))
    });
}

criterion_group!(benches, execution);
criterion_main!(benches);
