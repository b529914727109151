//! The sim_arm node's work per command on the shipped pitcher: the guarded execution of the
//! handle grasp's joint via-points with the reporting noise and the played-back timeline, and
//! the three messages of one streamed sample.

#![warn(missing_docs)]

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use wrt::experiment::ArmFiles;
use wrt::experiment::Level;
use wrt::world::Pose2;
use wrt_nodes::sim_arm::{Settings, SimArm, Truth, trajectory_command};

fn bench(c: &mut Criterion) {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let world = ArmFiles {
        scene: root.join("config/scene.toml"),
        tables: root.join("config/tables.toml"),
        experiment: root.join("config/experiment.toml"),
        wrts_dir: root.join("config/wrts"),
        ..ArmFiles::shipped("pitcher")
    }
    .load()
    .unwrap();
    let nominal = world.nominal();
    let settings = Settings {
        truth: Truth::Given(Pose2::new(0.56, 0.01, 0.05)),
        estimate: nominal,
        level: Level::paper()[1],
        level_index: 2,
        noise: world.experiment.noise,
        joint_speed: 1.0,
        rate_hz: 50.0,
        frame_id: "wam/base_link".into(),
    };
    let mut arm = SimArm::new(world, settings).unwrap();
    let wrt = arm.library().get("handle_grasp").unwrap().clone();
    let cmd = trajectory_command(arm.simulator(), &wrt, &nominal, arm.table_height(), 1).unwrap();
    let mut samples = 0;
    c.bench_function("sim_arm/command_and_playback", |b| {
        b.iter(|| {
            arm.on_command(black_box(&cmd), Default::default()).unwrap();
            samples = 0;
            while let Some(step) = arm.next_step() {
                samples += 1;
                if step.last {
                    black_box(step.answer);
                    break;
                }
            }
            arm.go_home();
            while arm.next_step().is_some_and(|s| !s.last) {}
        })
    });
    println!("(one command is {samples} samples at 50 Hz and 1 rad/s)");
    let at = arm.at();
    c.bench_function("sim_arm/state_messages", |b| {
        b.iter(|| arm.state_messages(black_box(&at), Default::default()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
