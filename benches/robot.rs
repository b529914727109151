//! Robot kinematics: one forward kinematics and one inverse-kinematics solve.

#![warn(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Isometry3;
use std::hint::black_box;
use wrt::robot::{ArmConfig, HandConfig, Robot, home};

fn kinematics(c: &mut Criterion) {
    let robot = Robot::wam_bh8();
    let q = ArmConfig::from([0.3, 0.8, -0.2, 1.7, 0.4, 0.5, -0.3]);
    c.bench_function("robot/fk_tool", |b| {
        b.iter(|| robot.tool_pose(black_box(&q)))
    });
    c.bench_function("robot/fk_all_links", |b| {
        b.iter(|| robot.link_poses(black_box(&q), black_box(&HandConfig::OPEN)))
    });
    // a grasp-like target 5 cm and a few degrees from the seed, as between via-points.
    let target = robot.tool_pose(&q);
    let seed = q + ArmConfig::from([0.05, -0.04, 0.06, -0.05, 0.04, -0.06, 0.05]);
    c.bench_function("robot/ik_near_seed", |b| {
        b.iter(|| robot.ik(black_box(&target), black_box(&seed)))
    });
    let from_home = robot.tool_pose(&home()) * Isometry3::translation(0.05, -0.1, 0.1);
    c.bench_function("robot/ik_from_home", |b| {
        b.iter(|| robot.ik(black_box(&from_home), black_box(&home())))
    });
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
