//! Controller 3: one run of the shipped pitcher guarded script (approach from home, six moves,
//! closing) with the pitcher 2 cm and 2.5 cm off the estimate, and, for scale, one open-loop run
//! of the goal WRT in the same world.

#![warn(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::collections::BTreeMap;
use std::hint::black_box;
use std::path::Path;
use wrt::model::arm_script::run_script;
use wrt::policy::{GuardedScript, ScriptConfig, ScriptEnd};
use wrt::sim::{Environment, Simulator, Trajectory};
use wrt::world::{Object, Pose2, Scene, SceneConfig, Table};
use wrt::wrt::Library;

#[derive(serde::Deserialize)]
struct Scripts {
    guarded_script: BTreeMap<String, ScriptConfig>,
}

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("config/experiment.toml")).unwrap();
    let all: toml::Table = toml::from_str(&text).unwrap();
    let scripts: Scripts = toml::Value::Table(all).try_into().unwrap();
    let script = GuardedScript::new(&scripts.guarded_script["pitcher"], "pitcher").unwrap();
    let sc: SceneConfig = wrt::config::load_toml(&root.join("config/scene.toml")).unwrap();
    let estimate = Pose2::new(0.55, 0.0, 0.0);
    let scene = Scene::new(
        Table::try_from(sc.table).unwrap(),
        Object::load("pitcher").unwrap(),
        estimate,
    )
    .unwrap();
    let lib = Library::load(&root.join("config/wrts/pitcher.toml")).unwrap();
    let goal = lib.goals().next().unwrap();
    let sim = Simulator::wam_bh8();
    let h = scene.table().height();
    let truth = Pose2::new(0.57, -0.025, 0.0);
    let env = Environment::from_scene_at(&scene, &truth).unwrap();
    let run = || {
        run_script(
            &sim,
            &env,
            goal,
            &script,
            &estimate,
            h,
            &truth.to_isometry(h),
        )
    };
    assert_eq!(run().unwrap().end, ScriptEnd::Closed { goal: true });
    c.bench_function("guarded script, pitcher 2 cm / 2.5 cm off", |b| {
        b.iter(|| black_box(run().unwrap()))
    });
    let open_loop = Trajectory::from_wrt(goal, &estimate, h).unwrap();
    c.bench_function("goal WRT open loop, same world", |b| {
        b.iter(|| black_box(sim.execute(&open_loop, &env).unwrap()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
