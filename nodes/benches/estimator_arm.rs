//! The belief_estimator's path on the arm backend: the pitcher's tables (`config/wrts/pitcher.toml`)
//! on the experiment's widest prior (5 cm, 30 degrees), one contact of the handle grasp placed at
//! the prior's mean with the pitcher 2 cm aside and 17 degrees turned, as sim_arm reports it. Each
//! step of the node's path is timed apart, against the core's update in the same run:
//!
//! - `decode`: the contact's CDR bytes to the message (as the subscription does);
//! - `observation`: the message to the tables' observation (the joints' forward kinematics);
//! - `observe (core)`: the library's update with the trajectory placed (`policy::observe`; the
//!   node places it when the command arrives);
//! - `on_contact`: the node's whole handler (checks, observation, update);
//! - `belief message`, `pose and markers`: the outputs, `/wrt/belief` first;
//! - `encode belief`: `/wrt/belief` to CDR bytes (as the publisher does).
//!
//! `cargo bench -p wrt_nodes --bench estimator_arm`. The tables come from the cache of `wrt
//! tables`, built there first when missing (minutes); `WRT_CONFIG_DIR` points it at other files.

#![warn(missing_docs)]

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use wrt::experiment::ArmFiles;
use wrt::policy::observe;
use wrt::sim::{Environment, Trajectory};
use wrt::world::Pose2;
use wrt_msgs::msg::ContactObservation;
use wrt_msgs::{from_cdr, to_cdr};
use wrt_nodes::estimator::{ArmReader, ContactReader, Estimator, KEPT_PLACEMENTS, OutputSettings};
use wrt_nodes::sim_arm::{contact_observation, trajectory_command};

fn bench(c: &mut Criterion) {
    let parts = ArmFiles::shipped("pitcher").load().unwrap();
    let tables = parts
        .load_tables(&wrt::model::cache::default_dir(), &|_, _| {})
        .unwrap();
    let models = parts.models(tables).unwrap();
    let e = parts.nominal();
    let widest = parts.experiment.levels.last().unwrap();
    let estimate =
        wrt_nodes::replay::demo::pose_estimate(e, [widest.std_xy, widest.std_xy, widest.std_theta]);
    let wrt = models
        .wrts()
        .iter()
        .position(|w| w.name == "handle_grasp")
        .unwrap();
    let sim = models.simulator().clone();
    let height = models.table_height();
    let command = trajectory_command(&sim, &models.wrts()[wrt], &e, height, 1).unwrap();
    let truth = Pose2::new(e.x + 0.004, e.y + 0.022, e.theta - 0.305);
    let env = Environment::from_scene_at(&parts.scene, &truth).unwrap();
    let t = Trajectory::from_wrt(&models.wrts()[wrt], &e, height).unwrap();
    let exec = sim.execute(&t, &env).unwrap();
    let contact = contact_observation(sim.robot(), 1, &exec, Default::default());
    let bytes = to_cdr(&contact).unwrap();

    let reader = ArmReader::new(
        models.keeping_placements(KEPT_PLACEMENTS),
        parts.tables.observation,
    );
    let mut est = Estimator::new(
        reader,
        parts.grid.clone(),
        parts.experiment.prune_below,
        1000,
    );
    est.on_initial_estimate(&estimate).unwrap();
    est.on_command(&command).unwrap();
    let prior = est.belief().unwrap().clone();
    let cells = prior.cells().len();
    let settings = OutputSettings {
        frame_id: "wam/base_link".into(),
        max_markers: 500,
        marker_diameter: 0.01,
        marker_theta_height: 0.1,
    };

    let mut g = c.benchmark_group(format!("estimator_arm/{cells} cells"));
    g.sample_size(20);
    g.bench_function("decode", |b| {
        b.iter(|| from_cdr::<ContactObservation>(black_box(&bytes)).unwrap())
    });
    let models = est.models();
    let observation = models.observation(wrt, &e, &contact).unwrap();
    g.bench_function("observation", |b| {
        b.iter(|| models.observation(wrt, &e, black_box(&contact)).unwrap())
    });
    g.bench_function("observe (core)", |b| {
        b.iter_batched(
            || prior.clone(),
            |mut belief| {
                observe(models, wrt, &e, &observation, &mut belief).unwrap();
                belief
            },
            BatchSize::LargeInput,
        )
    });
    g.bench_function("on_contact", |b| {
        b.iter_custom(|iters| {
            let mut spent = Duration::ZERO;
            for _ in 0..iters {
                est.on_initial_estimate(&estimate).unwrap();
                est.on_command(&command).unwrap();
                let start = Instant::now();
                est.on_contact(black_box(&contact)).unwrap();
                spent += start.elapsed();
            }
            spent
        })
    });
    // The state after one contact (the benchmark above leaves it so, and a filter may skip it).
    est.on_initial_estimate(&estimate).unwrap();
    est.on_command(&command).unwrap();
    est.on_contact(&contact).unwrap();
    let after = &est;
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
